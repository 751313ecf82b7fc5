"""A driven foam at three mean diameters (100 bubbles, seed 1: on deflation two films of the active
bubble, 3.9 and 5.2 mm long, are pressed into each other next to a 0.6 mm film between them): the
step that brings two films of a face through each other is followed by their contact (the middle
film's T1, then the two films zipped to their crossing; :mod:`solvers.dynamics.contact`), so no
accepted state has crossing films. Checked at every accepted step by the exact per-face test (films
meeting closer than the T1 length to a vertex they share excepted, as relax does) and, at every
contact, the five steps after it and every 40th step, by the check of every pair of films
(``check(geometry=True, near=t1_length)``: two films of a vertex exactly, with the same
Plateau-border margin, the others by shapely's sampled test). The same check at 4000 points a film
and a round-off margin (at the default 24 points the just-begun crossing is thinner than the
polyline's chord error) sees the crossing in every state before a contact. The passive gas is conserved to 1e-12 through the contacts."""

import numpy as np
import pytest

from foammesh.check import check_geometry
from foammesh.crossings import first_crossing
from foammesh.errors import TopologyError
from solvers import Params, Simulation
from solvers.dynamics.drive import RampHold
from solvers.dynamics.initial import initial_foam


@pytest.fixture(scope="module")
def run():
    m = initial_foam(100, "lloyd", seed=1)
    p = Params()
    sim = Simulation(m, p, RampHold(period=32.0), radius_change=3.0, record_every=8.0, vtk=False, progress=False)
    ev = sim.evolver
    nv = ev.system.nv
    t1s = ev._t1s
    log = {"steps": 0, "before": [], "after": [], "checked": 0}
    since = [10**9]

    def state(y):
        return y[: 2 * nv].reshape(nv, 2), y[2 * nv :]

    def watched(y, t):
        log["steps"] += 1
        xy, h = state(y)
        pre = first_crossing(m, xy=xy, height=h, near=p.t1_length)
        if pre is not None:
            c = m.copy()
            c.xy[c.v_halfedge >= 0], c.height[:] = xy[c.v_halfedge >= 0], h
            try:
                check_geometry(c, points_per_film=4000)
                log["before"].append((t, pre, "passes"))
            except TopologyError:
                log["before"].append((t, pre, "cross"))
        changed = t1s(y, t)
        if not changed:
            ev.system.load(y)
        post = first_crossing(m, near=p.t1_length)
        if post is not None:
            log["after"].append((t, post))
        since[0] = 0 if pre is not None else since[0] + 1
        if since[0] <= 5 or log["steps"] % 40 == 0:
            m.check(geometry=True, near=p.t1_length)
            log["checked"] += 1
        return changed

    ev._t1s = watched
    gas0 = m.gas.copy()
    sim.run(1)
    return m, sim, log, gas0


def test_the_drive_presses_films_into_each_other(run):
    m, sim, log, _ = run
    assert log["before"], "some step brings two films of a face through each other"
    assert all(k == "cross" for *_, k in log["before"])  # seen by the sampled test too
    st = sim.evolver.stats
    assert st.contact_t1s + st.zips >= len({pair for _, pair, _ in log["before"]})


def test_no_accepted_state_has_crossing_films(run):
    m, sim, log, _ = run
    assert log["after"] == []
    assert sim.evolver.stats.crossings_left == 0
    assert log["checked"] >= log["steps"] // 40 + 5
    m.check(geometry=True, near=sim.params.t1_length)


def test_gas_is_conserved_through_the_contacts(run):
    m, sim, _, gas0 = run
    passive = (gas0 > 0) & ~np.isin(np.arange(gas0.size), sim.active)
    assert not sim.t2_log
    assert np.abs(m.gas[passive] / gas0[passive] - 1).max() < 1e-12
