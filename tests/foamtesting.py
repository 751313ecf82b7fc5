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
