"""A wet foam is refused, never half-reconstructed; a dry foam with thick films is reconstructed.

The sparkling-wine frames (../shared/data, skipped where absent) are bubbles separated by liquid,
not by a network of thin films (their README): each must raise ``NoFilmNetworkError`` with a
message that names the file and the measured share of liquid off the films, above the limit.
A dry foam keeps its liquid on the films whatever their width: the development foam's frame and
photographs rendered from a relaxed dry foam with films of 1 and 6 px are reconstructed, their
share under the limit (a 6 px film on 34 px bubbles fills as much of a cell as a wine frame does).
"""

import re
from pathlib import Path

import pytest

import foammesh as fm
from analysis import NoFilmNetworkError, reconstruct_frame
from analysis.reconstruction.segment import MAX_OFF_FILM_LIQUID
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data"
FOAMS = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


def _files(name, pattern):
    files = sorted((DATA / name).glob(pattern))
    if not files:
        pytest.skip(f"real data {name} not available")
    return files


def test_every_sparkling_wine_frame_is_refused_naming_the_file_and_its_liquid():
    files = _files("sparkling-wine-surface", "*.jpg")
    assert len(files) == 3  # 041, 060 (which gave 3547 "bubbles" before), 077
    for f in files:
        with pytest.raises(NoFilmNetworkError) as err:
            reconstruct_frame(f)
        msg = str(err.value)
        assert msg.startswith(str(f))
        share = re.search(r"no connected film network: ([0-9.]+)% of the bubbles' cells is liquid", msg)
        assert share is not None, msg
        assert float(share.group(1)) > 100 * MAX_OFF_FILM_LIQUID


def test_the_dry_development_foam_is_reconstructed():
    f = _files("trackpy-foam", "*.tif")[0]
    res = reconstruct_frame(f)
    assert res.mesh.n_bubbles > 400
    assert res.stats["off_film_liquid"] < MAX_OFF_FILM_LIQUID
    assert res.stats["quality"]["off_film_liquid"] == pytest.approx(res.stats["off_film_liquid"], abs=1e-5)


@pytest.mark.parametrize("width", [1.0, 6.0])
def test_a_dry_foam_with_thin_or_thick_films_is_reconstructed(width):
    mesh, size = to_pixels(fm.io.load(FOAMS / "poly120_pinned.foam.npz"), 34.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=1)
    res = reconstruct_frame(img)  # no NoFilmNetworkError
    assert res.stats["off_film_liquid"] < 0.5 * MAX_OFF_FILM_LIQUID
    assert res.mesh.n_bubbles >= 0.6 * mesh.n_bubbles
