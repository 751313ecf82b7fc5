"""Stroboscopic MSD: a Gaussian random walk has MSD(k) = d sigma^2 k (d = 2 dimensions, sigma per coordinate), drift removed."""

import numpy as np
import pytest

from analysis.measure.msd import drift_correct, msd, radial_msd


def test_random_walk_with_drift():
    rng = np.random.default_rng(7)
    ns, nb, sigma = 30, 4000, 0.1
    steps = rng.normal(0, sigma, (ns - 1, nb, 2))
    xy0 = rng.uniform(-10, 10, (nb, 2))
    walk = np.concatenate([xy0[None], xy0[None] + np.cumsum(steps, axis=0)])
    drift = np.arange(ns)[:, None] * np.array([0.5, -0.3])  # a background drift 5x the step size
    raw = walk + drift[:, None, :]
    m_raw = msd(raw, 10)
    assert m_raw[5] > 10 * 2 * sigma**2 * 5  # the drift dominates if not corrected
    m = msd(drift_correct(raw), 10)
    k = np.arange(11)
    # removing the mean of nb walkers leaves a walk of variance sigma^2 (1 - 1/nb)
    np.testing.assert_allclose(m[1:], 2 * sigma**2 * k[1:] * (1 - 1 / nb), rtol=0.05)
    assert m[0] == 0.0


def test_radial_bins_different_diffusivities():
    rng = np.random.default_rng(3)
    ns, nb = 20, 3000
    r = np.where(np.arange(nb) < nb // 2, 1.0, 10.0)
    th = rng.uniform(0, 2 * np.pi, nb)
    xy0 = np.stack([r * np.cos(th), r * np.sin(th)], 1)
    sig = np.where(r < 5, 0.01, 0.05)  # caged near the site, mobile far away
    steps = rng.normal(0, 1, (ns - 1, nb, 2)) * sig[None, :, None]
    walk = np.concatenate([xy0[None], xy0[None] + np.cumsum(steps, axis=0)])
    out = radial_msd(walk, np.zeros(2), np.array([0, 5, 20]), max_lag=5)
    assert out[0, 5] == pytest.approx(2 * 0.01**2 * 5, rel=0.1)
    assert out[1, 5] == pytest.approx(2 * 0.05**2 * 5, rel=0.1)
