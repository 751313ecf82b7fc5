"""The wet T1 threshold: Plateau borders of a Hele-Shaw honeycomb holding a given liquid fraction.

Independent truth: the liquid of a hexagonal cell built numerically (shapely: the cell's films, the
menisci as a square minus a polygonal quarter disk) and the border's reach along a film found by
intersecting the two films' lines offset by r (a 2x2 solve), against the closed forms.
"""

import numpy as np
import pytest
from shapely.geometry import Point, Polygon, box

from solvers.dynamics.params import plateau_border_radius, wet_t1_length


def honeycomb_liquid_fraction(r, diameter, gap):
    area = np.pi * diameter**2 / 4
    side = np.sqrt(2 * area / (3 * np.sqrt(3)))
    cell = Polygon([(side * np.cos(a), side * np.sin(a)) for a in np.arange(6) * np.pi / 3])
    assert cell.area == pytest.approx(area, rel=1e-12)
    meniscus = box(0, 0, r, r).difference(Point(r, r).buffer(r, quad_segs=4096)).area  # one side of one film
    films = cell.length / 2  # each film is shared by two cells
    return 2 * 2 * meniscus * films / (area * gap)  # two plates, two sides


@pytest.mark.parametrize("r", [1e-4, 3e-4, 4.5e-4])
def test_border_radius_holds_the_liquid(r):
    phi = honeycomb_liquid_fraction(r, 5e-3, 1e-3)
    assert plateau_border_radius(phi, 5e-3, 1e-3) == pytest.approx(r, rel=1e-6)


def test_t1_length_is_where_two_borders_touch():
    r = 4e-4
    phi = honeycomb_liquid_fraction(r, 5e-3, 1e-3)
    film = np.array([1.0, 0.0])  # a vertex at the origin, films at 0 and 120 degrees
    other = np.array([np.cos(2 * np.pi / 3), np.sin(2 * np.pi / 3)])
    normals = np.array([[-film[1], film[0]], [other[1], -other[0]]])  # both pointing into the sector
    centre = np.linalg.solve(normals, [r, r])  # the meniscus circle, tangent to both films
    reach = centre @ film  # its tangent point on the film, from the vertex
    assert wet_t1_length(phi, 5e-3, 1e-3) == pytest.approx(2 * reach, rel=1e-6)


def test_dry_range_and_bad_input():
    assert wet_t1_length(0.068) == pytest.approx(5.0e-4, rel=0.01)  # the study's wet threshold: 6.8 % liquid
    for phi in (0.0, 1.0, -0.1, float("nan")):
        with pytest.raises(ValueError, match="liquid_fraction"):
            plateau_border_radius(phi)
    with pytest.raises(ValueError, match="half gap"):
        plateau_border_radius(0.2)  # borders wider than the half gap: not a dry Hele-Shaw foam
