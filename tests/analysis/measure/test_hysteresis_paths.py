"""Hysteresis of paths: shoelace area of known shapes, ellipse aspect ratio, path classes."""

import numpy as np
import pytest

from analysis.measure.cycles import cycle_spans
from analysis.measure.hysteresis import (
    LOOP,
    NON_CLOSING,
    STRAIGHT,
    classify_paths,
    cycle_hysteresis,
    inverse_aspect_ratio,
    signed_area,
)


def _ellipse(a, b, n=200, rot=0.0, sense=1):
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    x, y = a * np.cos(th), sense * b * np.sin(th)
    return np.stack([x * np.cos(rot) - y * np.sin(rot) + 1.0, x * np.sin(rot) + y * np.cos(rot) - 2.0], axis=1)


@pytest.mark.parametrize("a,b,rot", [(3.0, 1.0, 0.0), (2.0, 1.5, 1.1), (5.0, 0.5, -0.3)])
def test_ellipse_inverse_aspect_ratio_and_area(a, b, rot):
    p = _ellipse(a, b, rot=rot)
    assert inverse_aspect_ratio(p) == pytest.approx(b / a, rel=1e-9)
    # polygon inscribed in the ellipse: area -> pi a b as n grows (n = 200: relative error ~ 5e-4)
    assert signed_area(p) == pytest.approx(np.pi * a * b, rel=1e-3)
    assert signed_area(_ellipse(a, b, rot=rot, sense=-1)) == pytest.approx(-np.pi * a * b, rel=1e-3)


def test_square_area_exact():
    sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    assert signed_area(sq) == 4.0
    assert signed_area(sq[::-1]) == -4.0


def test_straight_back_and_forth_has_zero_area():
    s = np.interp(np.arange(33), [0, 8, 16, 24, 32], [0, 1, 1, 0, 0])
    p = np.stack([2 + 3 * s, 1 - 1.5 * s], axis=1)
    assert abs(signed_area(p)) < 1e-12
    assert inverse_aspect_ratio(p) < 1e-6
    assert classify_paths(p) == STRAIGHT


def test_classes_loop_and_non_closing():
    assert classify_paths(_ellipse(3.0, 1.0)) == LOOP
    s = np.linspace(0, 1, 30)
    l_path = np.stack([np.minimum(s, 0.5), np.maximum(s - 0.5, 0)], axis=1)  # an open L
    assert classify_paths(l_path) == NON_CLOSING


def test_cycle_hysteresis_per_vertex():
    p0 = _ellipse(3.0, 1.0, n=20)
    p1 = np.zeros((20, 2))
    p1[:, 0] = np.r_[np.linspace(0, 1, 10), np.linspace(1, 0, 10)]
    xy = np.concatenate([np.stack([p0, p1], 1)] * 2)
    xy[25, 1] = np.nan  # vertex 1 missing in cycle 1
    out = cycle_hysteresis(xy, cycle_spans(np.repeat([0, 1], 20)))
    assert out["area"][0, 0] == pytest.approx(signed_area(p0))
    assert abs(out["area"][0, 1]) < 1e-12
    assert np.isnan(out["area"][1, 1]) and out["path_class"][1, 1] == -1
    assert out["path_class"][0].tolist() == [LOOP, STRAIGHT]
