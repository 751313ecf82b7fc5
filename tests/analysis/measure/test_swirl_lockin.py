"""Lock-in swirl: the sense of a traversed circle/ellipse, its first-harmonic area, the y-down flip."""

import numpy as np
import pytest

from analysis.measure.cycles import cycle_spans
from analysis.measure.displacement import to_y_up
from analysis.measure.hysteresis import signed_area
from analysis.measure.swirl import (
    CCW,
    CW,
    correlation_length,
    cycle_swirl,
    harmonic_area,
    lock_in,
    sign_correlation,
    swirl_flips,
    swirl_sign,
)

T = 32.0


def _circle(n, sense, r=2.0, phase=0.7, center=(5.0, -3.0)):
    t = np.arange(n) * T / n
    ang = phase + sense * 2 * np.pi * t / T  # sense +1 = counter-clockwise (y up)
    return t, np.stack([center[0] + r * np.cos(ang), center[1] + r * np.sin(ang)], axis=1)


@pytest.mark.parametrize("phase", [0.0, 0.7, 2.5, -2.0])
def test_circle_cw_and_ccw_lockin_agrees_with_area_sign(phase):
    for sense, expect in ((-1, CW), (+1, CCW)):
        t, p = _circle(64, sense, phase=phase)
        a, b, period = lock_in(t, p, T)
        assert period == T
        assert swirl_sign(a, b) == expect
        # the shoelace area (CCW > 0) has the opposite sign to the swirl (CW = +1)
        assert np.sign(signed_area(p)) == -expect
        # first-harmonic ellipse of a circle is the circle: area pi r^2 with the CCW sign
        assert harmonic_area(a, b, period) == pytest.approx(-expect * np.pi * 4.0, rel=1e-9)


def test_sign_of_c_itself_is_not_the_direction():
    # A CW circle whose start phase makes Re(A/B) and arg(A/B) arbitrary: only |A/B| decides.
    t, p = _circle(50, -1, phase=1.9)
    p = p + 0.05 * np.stack([np.cos(3 * 2 * np.pi * t / T), np.sin(2 * 2 * np.pi * t / T)], axis=1)
    a, b, _ = lock_in(t, p, T)
    c = a / b
    assert abs(c) > 1
    assert swirl_sign(a, b) == CW


def test_ellipse_harmonic_area_is_pi_ab():
    t = np.arange(40) * T / 40
    a_, b_ = 3.0, 1.0
    rot = 0.4
    x, y = a_ * np.cos(2 * np.pi * t / T), -b_ * np.sin(2 * np.pi * t / T)  # clockwise
    p = np.stack([x * np.cos(rot) - y * np.sin(rot), x * np.sin(rot) + y * np.cos(rot)], axis=1)
    a, b, period = lock_in(t, p, T)
    assert harmonic_area(a, b, period) == pytest.approx(-np.pi * a_ * b_, rel=1e-9)
    assert swirl_sign(a, b) == CW


def test_image_coordinates_swap_cw_and_ccw():
    t, p = _circle(64, +1)  # CCW with y up
    img = p * np.array([1.0, -1.0])  # the same motion written in image coordinates (y down)
    a, b, _ = lock_in(t, img, T)
    assert swirl_sign(a, b) == CW  # read naively, the sense is wrong
    a, b, _ = lock_in(t, to_y_up(img, "down"), T)
    assert swirl_sign(a, b) == CCW


def test_straight_path_is_undecided_within_tolerance():
    t = np.arange(64) * T / 64
    s = np.interp(t, [0, 8, 16, 24, 32], [0, 1, 1, 0, 0])
    p = np.stack([s, 0.5 * s], axis=1)
    a, b, period = lock_in(t, p, T)
    assert abs(harmonic_area(a, b, period)) < 1e-12
    assert swirl_sign(a, b, rel_tol=1e-6) == 0


def test_cycle_swirl_and_flips():
    n = 32
    frames = []
    senses = [-1, -1, +1]  # vertex 0 flips between cycle 1 and 2; vertex 1 always CCW
    for s in senses:
        _, p0 = _circle(n, s)
        _, p1 = _circle(n, +1, center=(20.0, 0.0))
        frames.append(np.stack([p0, p1], axis=1))
    xy = np.concatenate(frames)
    time = np.arange(len(xy)) * T / n
    cyc = np.repeat(np.arange(3), n)
    out = cycle_swirl(time, xy, cycle_spans(cyc), T)
    assert out["swirl"].tolist() == [[CW, CCW], [CW, CCW], [CCW, CCW]]
    counts, mask = swirl_flips(out["swirl"])
    assert counts.tolist() == [0, 1]
    assert mask[1].tolist() == [True, False]


def test_sign_correlation_of_two_domains():
    # left half +1, right half -1 on a grid of spacing 1: same sign at short range, C(d) ~ 1 - d/L
    g = np.stack(np.meshgrid(np.arange(40.0), np.arange(40.0)), -1).reshape(-1, 2)
    s = np.where(g[:, 0] < 20, 1, -1)
    bins = np.arange(0.5, 30.5, 1.0)
    c = sign_correlation(g, s, bins)
    assert c[0] > 0.9
    assert np.nanmin(c) < 0
    ell = correlation_length(0.5 * (bins[1:] + bins[:-1]), c)
    assert 5 < ell < 20
    # random signs: no correlation at any distance
    rng = np.random.default_rng(1)
    c = sign_correlation(g, rng.choice([-1, 1], len(g)), bins)
    assert np.nanmax(np.abs(c)) < 0.1
