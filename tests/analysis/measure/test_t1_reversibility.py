"""T1 statistics on a scripted event sequence with known reversible/irreversible counts."""

import numpy as np
import pytest

from analysis.measure.t1stats import (
    distance_histogram,
    mean_bubble_diameter,
    region_of_influence,
    reversible_mask,
    t1_counts_per_cycle,
    t1_distance,
)


def _events(rows):
    # rows: (time, cycle, phase, lost, gained)
    return {
        "time": np.array([r[0] for r in rows], float),
        "cycle": np.array([r[1] for r in rows], int),
        "phase": np.array([r[2] for r in rows], np.int8),
        "film": np.arange(len(rows)),
        "lost": np.array([r[3] for r in rows], int).reshape(-1, 2),
        "gained": np.array([r[4] for r in rows], int).reshape(-1, 2),
        "xy": np.zeros((len(rows), 2)),
    }


def test_scripted_sequence():
    rows = [
        # cycle 0: A (1,2)->(3,4) on inflation, undone on deflation -> 2 reversible
        (1.0, 0, 0, (1, 2), (3, 4)),
        (20.0, 0, 2, (4, 3), (2, 1)),  # pairs in either order
        # cycle 0: B irreversible on inflation
        (3.0, 0, 0, (5, 6), (7, 8)),
        # cycle 1: C on inflation, D irreversible on deflation, C undone in the hold after deflation
        (33.0, 1, 0, (1, 2), (3, 4)),
        (50.0, 1, 2, (9, 10), (11, 12)),
        (60.0, 1, 3, (3, 4), (1, 2)),
        # cycle 2: B reversed, but B was in cycle 0: irreversible (a permanent change of cycle 2)
        (70.0, 2, 2, (7, 8), (5, 6)),
        # cycle 2: E done twice, undone once: one reversible pair + one irreversible
        (65.0, 2, 0, (20, 21), (22, 23)),
        (66.0, 2, 1, (22, 23), (20, 21)),
        (67.0, 2, 1, (20, 21), (22, 23)),
    ]
    t1 = _events(rows)
    rev, partner = reversible_mask(t1)
    assert rev.tolist() == [True, True, False, True, False, True, False, True, True, False]
    assert partner[0] == 1 and partner[1] == 0 and partner[3] == 5 and partner[7] == 8
    c = t1_counts_per_cycle(t1, np.arange(4))
    assert c["total"].tolist() == [3, 3, 4, 0]
    assert c["reversible"].tolist() == [2, 2, 2, 0]
    assert c["irreversible"].tolist() == [1, 1, 2, 0]
    assert c["inflation"].tolist() == [2, 1, 3, 0]
    assert c["deflation"].tolist() == [1, 2, 1, 0]
    assert c["irreversible_inflation"].tolist() == [1, 0, 1, 0]
    assert c["irreversible_deflation"].tolist() == [0, 1, 1, 0]
    # every cycle: inflation - deflation counts differ by at most the irreversible ones
    assert np.all(np.abs(c["inflation"] - c["deflation"]) <= c["irreversible"])


def test_distances_in_diameters_and_region():
    area = np.full(10, np.pi * 0.25)  # diameter 1
    area[0] = 100.0  # the active bubble, left out
    d = mean_bubble_diameter(area, exclude=np.array([0]))
    assert d == pytest.approx(1.0)
    xy = np.array([[3.0, 4.0], [0.0, -2.0], [10.0, 0.0], [1.0, 0.0], [0.0, 0.5]])
    dist = t1_distance(xy, np.zeros(2), 0.5)
    np.testing.assert_allclose(dist, [10.0, 4.0, 20.0, 2.0, 1.0])
    assert region_of_influence(dist, 0.6) == pytest.approx(np.quantile(dist, 0.6))
    counts, dens = distance_histogram(dist, np.array([0.0, 5.0, 25.0]))
    assert counts.tolist() == [3, 2]
    assert dens[0] == pytest.approx(3 / (np.pi * 25))
