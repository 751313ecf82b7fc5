"""A hand-made polydisperse initial foam: log-normal bubble areas, relaxed to Plateau's and Laplace's laws.

Independent truths: the moments of the log-normal law the areas are drawn from
(``ln(A / <A>)`` has mean ``-s^2 / 2`` and standard deviation ``s`` with
``s^2 = ln(1 + cv^2)``, within three standard errors of a sample of the foam's size),
the foam's total area (kept), Plateau's 120 degrees and Laplace's law on the gas's pressures.
"""

import numpy as np
import pytest

from solvers import Params
from solvers.dynamics.initial import initial_foam, short_film_fraction
from solvers.dynamics.relax import laplace_residuals


def test_polydisperse_areas_follow_the_lognormal_law_at_equilibrium():
    cv = 0.8
    m = initial_foam(60, "polydisperse", seed=3, area_cv=cv)
    m.check(geometry=True)
    a = m.bubble_areas()[m.bubble_ids()]
    assert a.sum() == pytest.approx(60 * np.pi * 5e-3**2 / 4, rel=0.05)  # the disk's area (polygon: a few % more)
    s = np.sqrt(np.log1p(cv**2))
    x = np.log(a / a.mean())
    se = s / np.sqrt(a.size)
    assert abs(x.mean() - (-(s**2) / 2)) < 3 * se + 0.05  # + the mean's own sampling (A / <A>, not A / E[A])
    assert abs(x.std() - s) < 3 * s / np.sqrt(2 * a.size)
    ang = np.degrees(m.vertex_angles())[~m.pinned]
    assert np.nanmax(np.abs(ang - 120)) < 0.1
    r = np.sqrt(a.mean() / np.pi)
    assert np.nanmax(np.abs(laplace_residuals(m, Params()))) < 1e-6 * Params().tension / r
    f = short_film_fraction(m)
    assert f["area_cv"] == pytest.approx(cv, rel=0.35)


def test_bad_arguments_are_refused_by_name():
    for kw, word in (({"kind": "foam"}, "kind"), ({"boundary": "box"}, "boundary"), ({"area_cv": 0.0}, "area_cv"),
                     ({"coarsen_factor": 1.0}, "coarsen_factor"), ({"n_bubbles": 3}, "10 bubbles")):  # fmt: skip
        args = {"n_bubbles": 30, **kw}
        with pytest.raises(ValueError, match=word):
            initial_foam(**args)
