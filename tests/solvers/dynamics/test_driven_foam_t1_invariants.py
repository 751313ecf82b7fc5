"""A driven foam that rearranges, in two free clusters: 200 bubbles of Poisson-Voronoi polydispersity
whose active bubble's radius grows by two mean bubble diameters (the demo's amplitude; at one
diameter that foam has a few T1s, none undone), one cycle; and a fresh hand-made foam (log-normal
areas of CV 0.8 relaxed through T1s, :func:`solvers.dynamics.initial.initial_foam`) driven at the
paper's amplitude, one mean diameter, two cycles: a dozen irreversible T1s in the first cycle and
a pair flipped on inflation and back on deflation in the second. T1s happen; after every one the
mesh passes ``check(geometry=True, near=t1_length)`` (no films crossed beyond the Plateau
borders), the four faces kept their areas and no other bubble's area moved; the gas is conserved
to round-off through the cycles; vertex, film and bubble ids persist; and the run's
own events are classified by :func:`foammesh.t1pairs.reversible_mask` exactly as the contacts say:
the contacts that differ between the run's start and end are those the irreversible events
swapped, and a reversible pair leaves its four bubbles' contacts as they were."""

import numpy as np
import pytest

import foammesh as fm
from foammesh.t1pairs import reversible_mask
from solvers import Params, Simulation, relax
from solvers.dynamics.drive import RampHold
from solvers.dynamics.initial import initial_foam

#: (kind, bubbles, seed, radius change in mean diameters, cycles). Voronoi: a seed whose first cycle has
#: T1s undone within the cycle (seeds 0-3 all have 4-8 of 13-24 T1s at 2 D). Polydisperse at 1 D:
#: of seeds 0-7 of 100 bubbles, seeds 0 and 7 have a reversible pair in cycle 2, none in cycle 1.
CASES = [("voronoi", 200, 2, 2.0, 1), ("polydisperse", 100, 0, 1.0, 2)]


def _contacts(m):
    """Bubble pairs (incl. the outside's face ids) that share a live film."""
    f = np.flatnonzero(m.he_origin[0::2] >= 0)
    return {frozenset((int(a), int(b))) for a, b in zip(m.he_bubble[2 * f], m.he_bubble[2 * f + 1], strict=True)}


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"{c[0]}-{c[1]}-{c[3]:g}D")
def run(request):
    kind, n, seed, radius_change, cycles = request.param
    if kind == "voronoi":
        m = fm.voronoi_foam(n, seed=seed, shape="disk", boundary="free", lloyd=0)
        m.set_gas_from_pressure()
        relax(m, method="continuation")
    else:
        m = initial_foam(n, kind, seed=seed)
    start = {"gas": m.gas.copy(), "contacts": _contacts(m), "v": set(m.vertex_ids().tolist()),
             "f": set(m.film_ids().tolist()), "b": set(m.bubble_ids().tolist())}  # fmt: skip
    sim = Simulation(m, Params(), RampHold(period=32.0), radius_change=radius_change, record_every=8.0, vtk=False,
                     progress=False)  # fmt: skip
    seen = []
    t1 = m.t1

    def flip(f, **kw):
        ends = set(m.he_origin[[2 * f, 2 * f + 1]].tolist())
        before = (m.bubble_areas(), m.gas.copy(), _contacts(m))
        ev = t1(f, **kw)
        seen.append({"ends": (ends, set(m.he_origin[[2 * f, 2 * f + 1]].tolist())), "before": before, "ev": ev})
        return ev

    m.t1 = flip  # the evolver's T1s go through here; the areas are restored right after
    log_t1 = sim.evolver.on_t1

    def on_t1(ev, t):
        m.check(geometry=True, near=sim.params.t1_length)
        seen[-1]["after"] = (m.bubble_areas(), m.gas.copy(), _contacts(m))
        log_t1(ev, t)

    sim.evolver.on_t1 = on_t1
    sim.run(cycles)
    return m, sim, start, seen


def test_t1s_happen_and_each_keeps_check_areas_gas_and_ids(run):
    m, sim, start, seen = run
    assert len(sim.t1_log) >= 3 and len(seen) == len(sim.t1_log)
    nb = m.n_bubble_slots
    for s in seen:
        ev = s["ev"]
        four = [b for b in (*ev.lost, *ev.gained) if b < nb]
        a0, g0, _ = s["before"]
        a1, g1, _ = s["after"]
        assert np.abs(a1[four] / a0[four] - 1).max() < 1e-12
        others = np.setdiff1d(np.flatnonzero(np.isfinite(a0)), four)
        assert np.abs(a1[others] / a0[others] - 1).max() < 1e-14
        assert np.array_equal(g1, g0)
        assert s["ends"][0] == s["ends"][1]  # the flipped film keeps its two vertices' ids


def test_gas_and_ids_survive_the_cycles(run):
    m, sim, start, _ = run
    gone = {r.event.bubble for r in sim.t2_log}  # a three-sided bubble whose film fell short vanishes (T2)
    g0 = start["gas"]
    live = (g0 > 0) & ~np.isin(np.arange(g0.size), list(gone))
    # the drive's profile is back to 0: the active bubble's gas is p0 V0 again, the others never changed
    assert np.abs(m.gas[live] / g0[live] - 1).max() < 1e-12
    rv = {v for r in sim.t2_log for v in r.event.removed_vertices}
    rf = {f for r in sim.t2_log for f in r.event.removed_films}
    assert set(m.vertex_ids().tolist()) == start["v"] - rv
    assert set(m.film_ids().tolist()) == start["f"] - rf
    assert set(m.bubble_ids().tolist()) == start["b"] - gone


def test_reversible_classification_agrees_with_the_contacts(run):
    m, sim, start, seen = run
    log = sim.t1_log
    rev, partner = reversible_mask({"time": [r.time for r in log], "cycle": [r.cycle for r in log],
                                    "lost": [r.event.lost for r in log], "gained": [r.event.gained for r in log]})  # fmt: skip
    assert rev.any(), "the chosen seed has a T1 undone on deflation"
    assert not rev[np.array([r.cycle for r in log]) == 0].all()  # and irreversible ones in the first cycle
    changed = start["contacts"] ^ _contacts(m)
    swapped: set = {frozenset((r.event.bubble, n)) for r in sim.t2_log for n in r.event.neighbors}
    for r, k in zip(log, rev, strict=True):
        if not k:
            swapped ^= {frozenset(r.event.lost), frozenset(r.event.gained)}
    assert changed == swapped
    for e in np.flatnonzero(rev & (partner > np.arange(len(log)))):
        first, undo = seen[e], seen[partner[e]]
        assert log[e].time < log[partner[e]].time and log[e].event.film == log[partner[e]].event.film
        four = set(log[e].event.lost) | set(log[e].event.gained)
        assert {p for p in undo["after"][2] if p <= four} == {p for p in first["before"][2] if p <= four}
