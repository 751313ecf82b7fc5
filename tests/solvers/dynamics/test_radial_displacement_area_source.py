"""Inflating the central bubble of a free cluster moves vertices as an area-conserving source.

A 250-bubble disk (radius ~8 bubble diameters; smaller than the issue's 2000
bubbles to keep the test fast) relaxed before and after the central bubble's gas
is raised by one bubble volume: beyond 5 diameters the mean radial displacement
in each shell follows r1 = sqrt(r0^2 + dA / pi) within 10%.
"""

import numpy as np

import foammesh as fm
from solvers import relax
from solvers.dynamics.drive import Drive, RampHold
from solvers.dynamics.simulation import central_bubble


def test_radial_displacement_follows_area_conserving_source():
    m = fm.voronoi_foam(250, seed=3, shape="disk", boundary="free", lloyd=3)
    assert relax(m).converged
    b = central_bubble(m)
    a0 = m.bubble_areas()[b]
    c0 = m.bubble_centroids()[b]
    xy0 = m.xy.copy()
    Drive(m, RampHold(), [b], fraction=1.0).gas_at(8.0, m.gas)  # full amplitude: one bubble volume more
    assert relax(m).converged
    da = m.bubble_areas()[b] - a0
    assert da > 0.9 * a0
    r0 = np.hypot(*(xy0 - c0).T)
    r1 = np.hypot(*(m.xy - c0).T)
    alive = m.v_halfedge >= 0
    diameter = 5e-3
    checked = 0
    for k in range(5, 9):
        shell = alive & (r0 > k * diameter) & (r0 < (k + 1) * diameter)
        if shell.sum() < 10:
            continue
        predicted = np.mean(np.sqrt(r0[shell] ** 2 + da / np.pi) - r0[shell])
        assert abs(np.mean(r1[shell] - r0[shell]) / predicted - 1) < 0.1, k
        checked += 1
    assert checked >= 3
