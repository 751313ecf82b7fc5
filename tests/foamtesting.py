"""Helpers shared by the test files (on the test path through ``[tool.pytest.ini_options] pythonpath``)."""

from __future__ import annotations

import numpy as np

import foammesh as fm


def snapshot(m: fm.FoamMesh) -> dict[str, np.ndarray]:
    """Copies of every array of the mesh, to compare after an operation that must change nothing."""
    return {name: getattr(m, name).copy() for name in fm.FoamMesh.ARRAYS}


def assert_unchanged(m: fm.FoamMesh, snap: dict[str, np.ndarray]) -> None:
    """Every array of ``m`` equals its copy in ``snap`` bit for bit (NaN equal to NaN)."""
    for name, arr in snap.items():
        assert np.array_equal(getattr(m, name), arr, equal_nan=True), name


def bidisperse_targets(m: fm.FoamMesh, ratio: float = 10.0, seed: int = 0) -> np.ndarray:
    """Target areas (m², by bubble slot, NaN elsewhere): half the bubbles at random ``ratio`` times the
    other half's area, the total area kept."""
    bub = m.bubble_ids()
    a = m.bubble_areas()
    w = np.ones(bub.size)
    w[np.random.default_rng(seed).permutation(bub.size)[: bub.size // 2]] = ratio
    target = np.full(m.n_bubble_slots, np.nan)
    target[bub] = w * a[bub].sum() / w.sum()
    return target


def three_sided(m: fm.FoamMesh, b: int) -> fm.FoamMesh:
    """A copy of ``m`` in which one T1 of a film of bubble ``b`` (areas restored around it) leaves ``b``
    three-sided, about to vanish in a T2; ``check(geometry=True)`` holds on it."""
    from solvers.dynamics.conserve import restore_areas  # only the dynamics tests call this

    nb = m.n_bubble_slots
    for h in list(m.bubble(b).halfedges()):
        f = int(h) >> 1
        if m.he_bubble[h ^ 1] < nb and m.can_t1(f):
            trial = m.copy()
            ev = trial.t1(f, length=3e-4)
            faces = [k for k in (*ev.lost, *ev.gained) if k < nb]
            restore_areas(trial, faces, m.bubble_areas()[faces], within=(*ev.lost, *ev.gained))
            if trial.bubble(b).n_sides == 3:
                trial.check(geometry=True)
                return trial
    raise AssertionError("no T1 makes the bubble three-sided")
