"""The drive's amplitude as the paper states it: the active bubble's equivalent radius grows by
``radius_change`` mean bubble diameters (checked on the relaxed foam at the peak of the drive)."""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics.drive import Drive, RampHold, passive_diameter
from solvers.dynamics.simulation import central_bubble as _central


@pytest.fixture(scope="module")
def foam():
    m = fm.voronoi_foam(40, seed=2, boundary="free", lloyd=1, numbering="seeds")
    m.set_gas_from_pressure()
    relax(m, method="continuation")
    return m


def test_passive_diameter_is_the_mean_equivalent_diameter(foam):
    b = _central(foam)
    a = foam.bubble_areas()
    live = [k for k in range(foam.n_bubble_slots) if foam.b_halfedge[k] >= 0 and k != b]
    assert passive_diameter(foam, [b]) == pytest.approx(np.mean(2 * np.sqrt(a[live] / np.pi)), rel=1e-14)


def test_radius_change_reached_at_the_peak_of_the_drive(foam):
    m = foam.copy()
    b = _central(m)
    r0 = np.sqrt(m.bubble_areas()[b] / np.pi)
    drive = Drive(m, RampHold(period=32.0), [b], radius_change=0.5)
    d = drive.diameter
    assert drive.dv[0] == pytest.approx(m.gap * np.pi * ((r0 + 0.5 * d) ** 2 - r0**2), rel=1e-14)
    drive.gas_at(12.0, m.gas)  # the hold after inflation: s = 1
    relax(m, Params(), method="continuation")
    r1 = np.sqrt(m.bubble_areas()[b] / np.pi)
    # The injected gas is at the initial pressure; the inflated bubble's Laplace pressure is
    # lower and the passive bubbles compress by ~dV / (n V): both ~1e-4 atm, so the radius is met
    # to ~1e-4 (a wrong definition, e.g. radius change in radii, would miss by ~50 %).
    assert (r1 - r0) / d == pytest.approx(0.5, rel=2e-3)


def test_exactly_one_amplitude_and_a_radius_that_stays_positive(foam):
    b = _central(foam)
    with pytest.raises(ValueError, match="exactly one of"):
        Drive(foam, RampHold(), [b], fraction=1.0, radius_change=1.0)
    with pytest.raises(ValueError, match="exactly one of"):
        Drive(foam, RampHold(), [b])
    with pytest.raises(ValueError, match=f"active bubble {b}"):
        Drive(foam, RampHold(), [b], radius_change=-5.0)
    with pytest.raises(ValueError, match="radius_change must be finite"):
        Drive(foam, RampHold(), [b], radius_change=float("nan"))
