"""A second image merged with the first on 1-2 px films is found by how the films' widths follow their direction.

Where every film shows twice, 2-2.5 px apart, and the films are 1-2 px wide, the two images are one band whose
lean the estimate's first search cannot tell from a single film's noise (taking the best second image out
leaves 0.87-0.92 of the profiles' asymmetry, single films 0.89-1.09), so none was found and the vertices lay
between the two images (0.77 and 0.84 px off on the frames below). But the band is wider across the shift
than along it, by ``d / (1 + d)^2 (s . n)^2`` in variance, where single films are as wide in every direction
(:mod:`analysis.reconstruction.filmanisotropy`); such a frame is searched by the films' shapes
(:func:`analysis.reconstruction.filmcentre._merged_by_shape`). Truth: the relaxed foam
``bidisperse120_free_seed4`` of ``tests/data/relaxed_foams`` rendered with the second image given to the
renderer; the construction of the profiles below.
"""

from functools import cache
from pathlib import Path

import numpy as np
import pytest

import foammesh as fm
from analysis.reconstruction.filmanisotropy import EXTRA, _variances, width_anisotropy
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


@cache
def _case(width, px, length, degrees, depth, seed):
    mesh, size = to_pixels(fm.io.load(DATA / "bidisperse120_free_seed4.foam.npz"), px, 10.0)
    shift = length * np.array([np.cos(np.deg2rad(degrees)), np.sin(np.deg2rad(degrees))])
    kw = {"second_image": tuple(shift), "second_depth": depth} if length else {}
    img = render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=seed, **kw)
    return mesh, reconstruct_frame(img), shift


@pytest.mark.parametrize(
    "case",
    [
        (2.0, 25.0, 2.25, 117.0, 0.6, 12),  # before: none found, 0.77 px; now 0.22 px, the shift 0.09 px off
        (1.0, 34.0, 2.25, -17.0, 0.7, 22),  # before: none found, 0.84 px; now 0.26 px, the shift 0.04 px off
    ],
)
def test_merged_thin_films_follow_the_strong_image(case, synthetic_scores):
    mesh, res, shift = _case(*case)
    si = res.network.second_image
    assert si is not None
    assert np.hypot(si.dx - shift[0], si.dy - shift[1]) <= 0.3
    s = synthetic_scores(mesh, res)
    assert s.found >= 118
    assert np.median(s.vertex_error) <= 0.3


def test_single_thin_films_show_once():
    # the same foam with single 1 px films: their widths do not follow their direction
    _, res, _ = _case(1.0, 34.0, 0.0, 0.0, 0.0, 22)
    assert res.network.second_image is None


def _profiles(variance, rng, n=120, noise=0.01):
    """Gaussian profiles across films of random normals, each of the given variance (px^2) for its normal."""
    theta = rng.uniform(0.0, 2.0 * np.pi, n)
    normal = np.column_stack([np.cos(theta), np.sin(theta)])
    u = (np.arange(81) - 40) * 0.25
    var = variance(theta)
    prof = np.exp(-0.5 * u[None, :] ** 2 / var[:, None]) + noise * rng.standard_normal((n, u.size))
    return prof, normal


def test_width_anisotropy_finds_the_widest_direction():
    rng = np.random.default_rng(5)
    # widest across 30 degrees (films whose normal lies along it), by 0.4 px^2 over 0.8 px^2
    prof, normal = _profiles(lambda t: 0.8 + 0.4 * np.cos(t - np.deg2rad(30.0)) ** 2, rng)
    a, phi = width_anisotropy(prof, normal, 0.25, 2.0)
    assert a > 1.5  # the profiles' noise scatters the variances about the fit (single films: at most 0.29)
    assert abs(np.rad2deg(phi) - 30.0) < 5.0
    # without noise each film's variance is the drawn one (the window +-4 px holds 4 standard deviations)
    prof, normal = _profiles(lambda t: 0.8 + 0.4 * np.cos(t - np.deg2rad(30.0)) ** 2, rng, noise=0.0)
    theta = np.arctan2(normal[:, 1], normal[:, 0])
    drawn = 0.8 + 0.4 * np.cos(theta - np.deg2rad(30.0)) ** 2
    assert np.allclose(_variances(prof, 0.25, 2.0, EXTRA), drawn, rtol=0.02)
    # the same widths in every direction (each film 0.8-1.2 px^2 at random)
    w = rng.uniform(0.8, 1.2, 120)
    prof, normal = _profiles(lambda t: w, rng)
    assert width_anisotropy(prof, normal, 0.25, 2.0)[0] < 0.4
