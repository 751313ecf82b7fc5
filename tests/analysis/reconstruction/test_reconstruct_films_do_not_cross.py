"""Films of a planar foam do not cross: crossing arcs are found as the geometric check finds them,
and flattening them towards their chords removes every crossing and changes nothing else."""

import numpy as np
import pytest

import foammesh as fm
from analysis.reconstruction.synth import curve_films, pixel_foam
from analysis.reconstruction.untangle import crossing_films, untangle


def _bulge_into_neighbour(mesh, f, fraction):
    """Give film f a height of ``fraction`` of its chord (a fraction near 1 is close to a half circle)."""
    a, b = mesh.film_ends()[f]
    mesh.height[f] = fraction * float(np.hypot(*(mesh.xy[b] - mesh.xy[a])))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_crossings_agree_with_the_geometric_check_and_are_removed(seed):
    mesh, _ = pixel_foam(60, bubble_diameter=30.0, margin=5.0, seed=seed)
    curve_films(mesh, 0.05, seed)
    mesh.check(geometry=True)  # gently curved films: a valid planar foam
    assert crossing_films(mesh).shape == (0, 2)
    rng = np.random.default_rng(seed)
    inner = [f for f in mesh.film_ids() if not mesh.exterior[mesh.he_bubble[2 * f : 2 * f + 2]].any()]
    bent = rng.choice(inner, 3, replace=False)
    for f in bent:
        _bulge_into_neighbour(mesh, f, rng.choice([-0.9, 0.9]))
    with pytest.raises(fm.TopologyError, match="cross|not positive"):
        mesh.check(geometry=True)
    found = crossing_films(mesh)
    assert found.size and set(np.unique(found).tolist()) & set(bent.tolist())
    before = mesh.height.copy()
    counts = untangle(mesh)
    mesh.check(geometry=True)
    assert counts["n_still_crossing"] == 0 and crossing_films(mesh).shape == (0, 2)
    changed = np.flatnonzero(mesh.height != before)
    assert set(changed.tolist()) <= set(np.unique(found).tolist()) | set(bent.tolist()) | _neighbours(mesh, bent)
    # flattening only ever moves a film towards its chord, keeping the side it bulges to
    assert (np.abs(mesh.height) <= np.abs(before) + 1e-12).all()
    assert (mesh.height * before >= 0).all()


def _neighbours(mesh, films):
    out = set()
    for f in films:
        for b in mesh.he_bubble[2 * f : 2 * f + 2]:
            out.update(np.flatnonzero((mesh.he_bubble.reshape(-1, 2) == b).any(axis=1)).tolist())
    return out


def test_films_meeting_at_a_vertex_do_not_count_as_crossing():
    mesh = fm.honeycomb(4, 4, bubble_diameter=20.0)
    assert crossing_films(mesh).shape == (0, 2)
    assert untangle(mesh) == {"n_flattened": 0, "n_still_crossing": 0}
