"""Vertex paths next to a T1 (the paper's Fig. 4e-f): a square loop near the reversible event has
1/AR = 1 and closes; an L-shaped path of equal arms a near the irreversible one ends sqrt(2) a from
its start, its largest excursion: closure 1."""

import numpy as np
import pytest

from analysis.measure.cycles import CycleSpan
from analysis.measure.t1stats import event_paths


def _square(n, a, x0):
    s = np.linspace(0, 4, 4 * n, endpoint=False)
    side = np.floor(s).astype(int)
    u = s - side
    corners = np.array([[0, 0], [a, 0], [a, a], [0, a], [0, 0]], float)
    return x0 + corners[side] + (corners[side + 1] - corners[side]) * u[:, None]


def _l_shape(n, a, x0):
    t = np.linspace(0, 1, 2 * n)
    return x0 + np.where(t[:, None] < 0.5, np.c_[2 * t * a, 0 * t], np.c_[a + 0 * t, (2 * t - 1) * a])


def test_square_loop_and_l_path():
    n, a = 10, 1.0
    far = np.array([100.0, 0.0])
    sq, ell = _square(n, a, np.zeros(2)), _l_shape(n, a, far)
    nt = len(sq)
    ell = np.concatenate([ell, np.repeat(ell[-1:], nt - len(ell), axis=0)])
    xy = np.stack([sq, ell], axis=1)  # (nt, 2 vertices, 2)
    spans = [CycleSpan(0, 0, nt)]
    t1 = {"time": np.array([1.0, 2.0]), "cycle": np.array([0, 0]), "xy": np.array([[0.5, 0.5], far + 0.5])}
    rev = np.array([True, False])
    r = event_paths(xy, spans, t1, rev, True, n_near=1)
    assert r["event"] == 0 and list(r["vertices"]) == [0]
    assert r["inverse_aspect_ratio"][0] == pytest.approx(1.0, abs=1e-9)  # isotropic covariance
    assert r["closure"][0] < 0.1
    i = event_paths(xy, spans, t1, rev, False, n_near=1)
    assert i["event"] == 1 and list(i["vertices"]) == [1]
    # end at (a, a) from the start: sqrt(2) a, and that is the largest excursion: closure 1
    assert i["closure"][0] == pytest.approx(1.0, rel=1e-12)
    assert event_paths(xy, spans, t1, np.array([False, False]), True) is None
    assert event_paths(xy, spans, t1, rev, True, n_near=1, last_cycle=True)["event"] == 0
