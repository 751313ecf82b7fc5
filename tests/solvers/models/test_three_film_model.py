"""Three-film single-vertex model: Laplace and Plateau at the held step, straight path by symmetry, loops from disorder."""

import numpy as np
import pytest

from foammesh import arcs
from solvers import Params
from solvers.models.three_film import three_film, three_film_monte_carlo


def _state_at(path, t):
    return path[int(np.argmin(abs(path[:, 0] - t)))]


def test_held_step_reaches_laplace_and_plateau():
    lengths = np.array([2e-3, 3e-3, 4.5e-3])
    dp = 5.0
    r = three_film(tuple(lengths), dp=dp, hold=4.0, return_path=True)
    s = _state_at(r["path"], 3.99)
    phi = np.radians([90.0, 210.0, 330.0])
    distal = np.column_stack([lengths * np.cos(phi), lengths * np.sin(phi)])
    xy = np.vstack([s[1:3], distal])
    origin = np.array([0, 1, 0, 2, 0, 3])
    chord, theta, _, kappa = arcs.film_arcs(xy, origin, s[3:6])
    lam = Params().tension
    # Bubble 0 (left of film 0, right of film 1) is at +dp: Laplace on every film.
    assert kappa[0] == pytest.approx(dp / lam, rel=1e-3)
    assert kappa[1] == pytest.approx(-dp / lam, rel=1e-3)
    assert abs(kappa[2]) < 1e-3 * dp / lam
    t = arcs.halfedge_tangents(xy, origin, s[3:6])[0::2]
    ang = np.sort(np.degrees(np.arctan2(t[:, 1], t[:, 0])) % 360)
    gaps = np.diff(np.r_[ang, ang[0] + 360])
    assert np.allclose(gaps, 120.0, atol=0.05)


def test_equal_films_go_straight_back_and_forth():
    r = three_film((3e-3, 3e-3, 3e-3))
    assert abs(r["enclosed_area"]) < 1e-6 * r["max_displacement"] ** 2
    assert r["aspect"] < 1e-6


def test_disorder_gives_a_loop_and_early_reversal_does_not_close():
    r = three_film((2e-3, 3e-3, 4.5e-3), hold=3.0)
    assert abs(r["enclosed_area"]) > 1e-2 * r["max_displacement"] ** 2
    assert r["non_closure"] < 1e-2 * r["max_displacement"]
    early = three_film((2e-3, 3e-3, 4.5e-3), hold=0.05)
    assert early["non_closure"] > 0.5 * early["max_displacement"]


def test_monte_carlo_area_grows_with_disorder():
    mc = three_film_monte_carlo(disorders=(0.0, 0.05, 0.3), n=15, seed=1)
    a = mc["mean_abs_area"]
    assert a[0] < 1e-20 and a[0] < a[1] < a[2]
