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
from skimage.transform import rescale

import foammesh as fm
from analysis import NoFilmNetworkError, reconstruct_frame
from analysis.reconstruction.film_network import MAX_OFF_FILM_LIQUID
from analysis.reconstruction.frames import read_frame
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


def _wine(stem):
    f = [p for p in _files("sparkling-wine-surface", "*.jpg") if stem in p.name]
    return read_frame(f[0])


def _half_of_041():
    im = _wine("041")
    h, w = im.shape[:2]
    return im[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4]


def test_the_centre_of_a_wine_frame_is_refused_for_its_wide_films():
    # segmented with the wrong polarity (tiles of the liquid's texture): its liquid off the "films" is
    # under the limit (0.0064), its "films" 6.1 px wide on 16 px "bubbles" (0.38 of a diameter) are not thin
    with pytest.raises(NoFilmNetworkError, match="more than 0.25 of a bubble diameter"):
        reconstruct_frame(_half_of_041())


def _quarter_size(im):
    return rescale(im, 0.25, order=1, anti_aliasing=True)


def _top_left_quarter(im):
    return im[: im.shape[0] // 2, : im.shape[1] // 2]


@pytest.mark.parametrize(
    "variant",
    [
        # x0.25 (~10 px bubbles, markers on the doubled image): 0.0268 of the cells liquid off the films; it
        # passed as dry (0.0049, 1617 'bubbles') while the doubled image's noise was read as nearly none
        pytest.param(_quarter_size, id="x0.25"),
        # its top-left quarter (the glass rim and the bubbles inside it) passed as dry (988, then 787 'bubbles',
        # 0.0047 of their cells liquid off the films): 16.7% of its cells hold no gas (liquid pools between
        # round bubbles), the dry frames at most 2.4% (the grey band inside a wall)
        pytest.param(_top_left_quarter, id="top-left-quarter"),
    ],
)
def test_a_resized_or_cropped_wine_frame_is_refused(variant):
    with pytest.raises(NoFilmNetworkError, match="no connected film network"):
        reconstruct_frame(variant(_wine("060")))


def _bidisperse(diameter, width):
    mesh, size = to_pixels(fm.io.load(FOAMS / "bidisperse120_free.foam.npz"), diameter, diameter * 10.0 / 34.0)
    return mesh, render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=1)


def test_a_dry_bidisperse_foam_of_large_bubbles_and_thin_films_is_reconstructed():
    # 68 px bubbles (segmented on a 3x reduced image): the dark mask is known to 3 px, so the distance
    # to the films allows for it; before, 2.1% of the cells read as liquid off the films and it was refused
    mesh, img = _bidisperse(68.0, 1.0)
    res = reconstruct_frame(img)
    assert res.stats["off_film_liquid"] < 0.5 * MAX_OFF_FILM_LIQUID
    assert res.mesh.n_bubbles >= 0.95 * mesh.n_bubbles


def test_a_dry_bidisperse_foam_resized_twice_is_reconstructed(synthetic_scores):
    # 4 px films on 34 px bubbles, resized x2 (8 px films, segmented on a 3x reduced image): the small
    # bubbles' interiors are 3-11 px^2 of the working image; under a floor of 12 working px^2 only the 60
    # large bubbles had markers and 1.5% of their cells was the small bubbles' films: refused
    mesh, img = _bidisperse(34.0, 4.0)
    big = mesh.copy()
    big.xy[:] = 2.0 * mesh.xy + 0.5  # the resized frame's pixel centres
    big.height[:] = 2.0 * mesh.height
    res = reconstruct_frame(rescale(img, 2.0, order=1))
    assert res.stats["off_film_liquid"] < 0.5 * MAX_OFF_FILM_LIQUID
    assert synthetic_scores(big, res).found >= 0.95 * mesh.n_bubbles
