"""Cycles and phases: a ramp-hold drive is split back into its known cycles and phases."""

import numpy as np

from analysis.measure.cycles import (
    cycle_spans,
    cycles_from_period,
    phases_from_drive,
    phases_from_period,
    strobe_frames,
)
from analysis.measure.displacement import ramp_hold


def test_period_labels():
    t = np.arange(0, 96, 2.0)  # 3 cycles of 32 s, 16 frames each
    c = cycles_from_period(t, 32.0)
    assert c.tolist() == [0] * 16 + [1] * 16 + [2] * 16
    p = phases_from_period(t, 32.0)
    assert p[:16].tolist() == [0] * 4 + [1] * 4 + [2] * 4 + [3] * 4


def test_drive_labels_match_protocol():
    t = np.arange(-8, 96, 1.0)
    area = np.where(t < 0, 1.0, ramp_hold(t, 32.0, 1.0, 2.0))
    cyc, ph = phases_from_drive(area)
    assert np.all(cyc[t < 0] == -1)
    for k in range(3):
        sel = (t >= 32 * k) & (t < 32 * (k + 1))
        assert np.all(cyc[sel] == k)
        # frame i is labelled by the change from i to i+1: [0, 8) up, [8, 16) hold, [16, 24) down, [24, 32) hold
        u = t[sel] - 32 * k
        np.testing.assert_array_equal(ph[sel], np.select([u < 8, u < 16, u < 24], [0, 1, 2], 3))
    spans = cycle_spans(cyc)
    assert [(s.cycle, s.stop - s.start) for s in spans] == [(0, 32), (1, 32), (2, 32)]
    assert strobe_frames(cyc).tolist() == [8, 40, 72, 103]


def test_partial_final_cycle_is_dropped():
    from analysis.measure.cycles import complete_spans

    t = np.arange(0, 96 + 2, 2.0)  # the recorder's last frame at t = 96 s opens a cycle 3 of one frame
    spans = cycle_spans(cycles_from_period(t, 32.0))
    assert [s.cycle for s in spans] == [0, 1, 2, 3]
    assert [s.cycle for s in complete_spans(spans)] == [0, 1, 2]
