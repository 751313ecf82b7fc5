"""Structure measures on foams with known answers: a honeycomb's sides and areas, normalised
distributions, short-film fractions."""

import numpy as np
import pytest

import foammesh as fm
from analysis.measure.structure import pdf_cdf, polydispersity, short_film_fraction, side_distribution, side_numbers
from foammesh.trajectory import frame_record


def test_honeycomb_interior_bubbles_are_hexagons_of_equal_area():
    mesh = fm.honeycomb(6, 6)
    rec = frame_record(mesh)
    sides = side_numbers(rec["film_bubbles"], mesh.n_bubble_slots)
    np.testing.assert_array_equal(sides[mesh.bubble_ids()], mesh.bubble_sides()[mesh.bubble_ids()])
    interior = [
        b for b in mesh.bubble_ids() if not np.any(rec["film_bubbles"][np.any(rec["film_bubbles"] == b, 1)] == -1)
    ]
    assert len(interior) > 0 and np.all(sides[interior] == 6)
    assert polydispersity(mesh.bubble_areas()[interior]) < 1e-9


def test_voronoi_mean_sides_near_six():
    mesh = fm.voronoi_foam(300, seed=4)
    rec = frame_record(mesh)
    sides = side_numbers(rec["film_bubbles"], mesh.n_bubble_slots)
    fb = rec["film_bubbles"]
    inner = np.ones(mesh.n_bubble_slots, bool)
    inner[np.unique(fb[np.any(fb == -1, 1)])] = False
    ids = [b for b in mesh.bubble_ids() if inner[b]]
    # Euler: the mean number of sides of the interior cells of a large trivalent foam tends to 6
    assert np.mean(sides[ids]) == pytest.approx(6.0, abs=0.25)
    n, p = side_distribution(sides[ids])
    assert p.sum() == pytest.approx(1.0)


def test_pdf_integrates_to_one_and_cdf_ends_at_one():
    v = np.random.default_rng(0).exponential(1.0, 5000)
    pc = pdf_cdf(v, bins=50)
    assert np.sum(pc["pdf"] * np.diff(pc["edges"])) == pytest.approx(1.0)
    assert pc["cdf"][-1] == 1.0
    # the exponential's CDF 1 - exp(-x) at its median ln 2
    k = np.searchsorted(pc["sorted"], np.log(2))
    assert pc["cdf"][k] == pytest.approx(0.5, abs=0.02)


def test_short_film_fraction():
    assert short_film_fraction(np.array([0.1, 0.2, 1.0, 2.0, np.nan]), 0.5) == 0.5
    with pytest.raises(ValueError, match="bubble 9"):
        side_numbers(np.array([[0, 9]]), 5)
