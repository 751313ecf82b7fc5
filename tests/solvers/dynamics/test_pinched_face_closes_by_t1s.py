"""A bubble pinched by two of its own films closes the pocket between them by T1s, moving no gas and no area.

The state (``data/pinched_active_bubble.h5``) is the one step of a driven run that the evolver's contacts
left crossed before: 600 hand-made bubbles (``initial_foam(600, "polydisperse", seed=0)``) whose active
bubble's radius grows by 4 mean diameters, at t = 55.84 s, the end of the second deflation: the active
bubble's films of 5.8 and 8.6 mm bulge into it and cross across it, with two films of 0.27 and 0.92 mm
between them along it (the pocket). Checked: the pair found, the contact's first T1 the pocket's shorter
film, and after the contacts no films crossed outside the Plateau borders (``check(geometry=True)`` with
the T1 length), the combinatorial invariants, every bubble's area to 1e-12 and its gas exactly, and the
two bubbles behind the crossing films neighbours."""

from pathlib import Path

import numpy as np

from foammesh import io
from foammesh.crossings import first_crossing
from solvers import Params
from solvers.dynamics.contact import pressed_film
from solvers.dynamics.evolve import Evolver

STATE = Path(__file__).parent / "data" / "pinched_active_bubble.h5"


def _neighbours(m, b):
    return {int(m.he_bubble[int(h) ^ 1]) for h in m.bubble(b).halfedges()}


def test_the_pocket_between_two_crossing_films_closes_by_t1s():
    m = io.load(STATE)
    p = Params()
    f, g = first_crossing(m, near=p.t1_length)
    active = 403
    cycle = [int(h) >> 1 for h in m.bubble(active).halfedges()]
    i, j = sorted((cycle.index(f), cycle.index(g)))
    pocket = min(cycle[i + 1 : j], cycle[j + 1 :] + cycle[:i], key=len)
    assert len(pocket) == 2  # no single film between the two: no T1 of one film resolves it
    chords = {e: float(np.hypot(*np.subtract(*m.xy[m.he_origin[[2 * e, 2 * e + 1]]]))) for e in pocket}
    assert pressed_film(m, (f, g), 3 * p.t1_length) == min(chords, key=chords.get)
    behind = {int(m.he_bubble[h]) for e in (f, g) for h in (2 * e, 2 * e + 1)} - {active}
    assert len(behind) == 2 and not behind & {b for x in behind for b in _neighbours(m, x)}
    areas, gas = m.bubble_areas(), m.gas.copy()
    ev = Evolver(m, p)
    assert ev._contact_t1s(ev.system.state(), 55.84, loaded=True)
    assert ev.stats.crossings_left == 0 and ev.stats.contact_t1s >= 2
    m.check(geometry=True, near=p.t1_length)
    live = np.isfinite(areas)
    assert np.abs(m.bubble_areas()[live] / areas[live] - 1).max() < 1e-12
    assert np.array_equal(m.gas, gas)
    a, b = sorted(behind)
    assert b in _neighbours(m, a)
