"""Many T1s at large amplitude (``docs/active_t1_study.rst``): do the dynamics survive them?

Run from the repository root (tens of CPU minutes on 10^3 bubbles)::

    python docs/figures/active_t1_many.py OUT.json --bubbles 1000 --initial polydisperse --radius-change 4 --cycles 2

Builds the foam with :func:`solvers.dynamics.initial.initial_foam`, drives its central bubble
through the paper's ramp-hold protocol (32 s cycles, 8 s ramps) and writes one JSON object: the T1
counts of ``foam bench cycles`` (:func:`solvers.dynamics.bench_cycles.t1_figures`), the solver's
counters (steps, rejected attempts, cold fallbacks, contacts), the accepted step sizes (s; the
smallest, its time, quantiles, the steps shorter than 1e-6 s, the smallest more than 1 ms after a
corner of the drive), the checks: ``check()`` after every T1 and ``check(geometry=True)`` (with the
margin of the dynamics, the T1 length, around a vertex two films share: no films crossed outside the
Plateau borders, :func:`foammesh.check.check_geometry`) after every step's T1s, T2s and contacts and
at every cycle's end (the T1s right after which two films
crossed, before the contacts resolved them, are counted; a crossing left after the contacts is
listed with its time and the pair the evolver's exact test finds, None if it sees none), and the gas: the largest
relative change of a passive bubble's gas (bubbles removed by a T2 left out), the relative change of
the passive bubbles' total (a T2's gas goes to its neighbours) and the active bubble's gas at the
cycles' end against its start (the drive's profile is back to 0 there). The JSON file is rewritten
at the end of every cycle, and with ``failed`` if the run stops.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import time
from pathlib import Path

import numpy as np


def main() -> None:
    """Parse the arguments, run, write the JSON object to the output file and print it."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path, help="output JSON file")
    ap.add_argument("--bubbles", type=int, default=1000)
    ap.add_argument("--initial", default="polydisperse")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--radius-change", type=float, default=4.0, help="mean bubble diameters")
    ap.add_argument("--cycles", type=int, default=2)
    a = ap.parse_args()

    from foammesh.crossings import first_crossing
    from foammesh.errors import TopologyError
    from solvers.dynamics.drive import RampHold
    from solvers.dynamics.initial import initial_foam
    from solvers.dynamics.params import Params
    from solvers.dynamics.simulation import Simulation

    t = time.perf_counter()
    mesh = initial_foam(a.bubbles, a.initial, seed=a.seed)
    build_s = time.perf_counter() - t
    sim = Simulation(mesh, Params(), RampHold(period=32.0, ramp_fraction=0.25), radius_change=a.radius_change,
                     record_every=4.0, vtk=False, progress=True)  # fmt: skip
    gas0 = mesh.gas.copy()
    center = mesh.bubble_centroids()[sim.active[0]].copy()
    checks: dict = {"after_t1": 0, "crossed_at_t1": 0, "after_batch": 0, "crossed_after_batch": []}
    log_t1 = sim.evolver.on_t1

    def on_t1(ev, t):  # type: ignore[no-untyped-def]
        mesh.check()  # the combinatorial invariants: raises on a broken mesh
        checks["after_t1"] += 1
        try:  # a T1 may leave two films of its vertex crossed, which the contacts resolve next
            mesh.check(geometry=True, near=sim.params.t1_length)
        except TopologyError:
            checks["crossed_at_t1"] += 1
        log_t1(ev, t)

    sim.evolver.on_t1 = on_t1
    t1s = sim.evolver._t1s

    def t1s_checked(y, t):  # type: ignore[no-untyped-def]
        done = t1s(y, t)
        if done:  # the state the solver goes on from: the step's T1s, T2s and contacts done
            checks["after_batch"] += 1
            try:
                mesh.check(geometry=True, near=sim.params.t1_length)
            except TopologyError as e:  # recorded with what the evolver's own exact test says
                pair = first_crossing(mesh, np.nan_to_num(mesh.xy), mesh.height, sim.params.t1_length)
                sees = None if pair is None else [int(x) for x in pair]
                checks["crossed_after_batch"].append({"t_s": float(t), "error": str(e), "evolver_sees": sees})
        return done

    sim.evolver._t1s = t1s_checked  # type: ignore[method-assign]
    steps: list[float] = []
    sim.evolver.on_step = steps.append
    t, c = time.perf_counter(), time.process_time()
    out: dict = {}

    def on_cycle(sim: Simulation) -> None:  # the figures written after every cycle
        try:
            mesh.check(geometry=True, near=sim.params.t1_length)
            checks["at_end"] = "passed"
        except TopologyError as e:
            checks["at_end"] = str(e)
        out.clear()
        out.update(_figures(a, sim, mesh, gas0, center, checks, np.array(steps)))
        out.update(build_s=build_s, wall_s=time.perf_counter() - t, cpu_s=time.process_time() - c,
                   load_1min=os.getloadavg()[0])  # fmt: skip
        a.out.write_text(json.dumps(out, indent=1) + "\n")

    def stop(signum, frame):  # type: ignore[no-untyped-def]
        raise RuntimeError(f"stopped by signal {signum} after the step to t = {steps[-1] if steps else 0.0:.6g} s")

    signal.signal(signal.SIGTERM, stop)
    try:
        sim.run(a.cycles, on_cycle=on_cycle)
    except Exception as e:  # the figures so far, with the failure
        on_cycle(sim)
        out["failed"] = f"{type(e).__name__}: {e}"
        a.out.write_text(json.dumps(out, indent=1) + "\n")
        raise
    print(json.dumps(out))


def _figures(a, sim, mesh, gas0, center, checks, ts):  # type: ignore[no-untyped-def]
    """The JSON figures after the cycles done so far (see the module docstring)."""
    done = max(sim.cycles_done, 1 + max((r.cycle for r in sim.t1_log), default=-1))  # a cycle cut short counts
    from solvers.dynamics.bench_cycles import t1_figures

    st = sim.evolver.stats
    nb = mesh.n_bubble_slots
    dt = np.diff(ts)
    # away from the drive's corners (every quarter period), where the solver restarts cold
    quarter = sim.period / 4
    since = ts[:-1] - np.floor(ts[:-1] / quarter + 1e-9) * quarter
    away = dt[since > 1e-3]
    act = np.zeros(gas0.size, dtype=bool)
    act[sim.active] = True
    gone = np.isin(np.arange(gas0.size), [r.event.bubble for r in sim.t2_log])
    keep = ~act & (gas0 > 0) & ~gone
    live = mesh.b_halfedge[:nb] >= 0
    passive0 = gas0[:nb][~act[:nb] & (gas0[:nb] > 0)].sum()
    k = int(np.argmin(dt)) if dt.size else 0
    out = {
        "bubbles": mesh.n_bubbles,
        "initial": a.initial,
        "seed": a.seed,
        "radius_change": a.radius_change,
        "cycles": sim.cycles_done,
        "last_step_t_s": float(ts[-1]) if ts.size else 0.0,
        **t1_figures(sim, done, center, sim.drive.diameter),
        "checks_after_t1": checks["after_t1"],
        "t1s_leaving_films_crossed": checks["crossed_at_t1"],
        "geometry_checks_after_t1_batches": checks["after_batch"],
        "crossed_after_t1_batches": checks["crossed_after_batch"],
        "check_geometry_at_end": checks["at_end"],
        "steps": st.steps,
        "rejected_steps": st.rejected,
        "fallbacks": st.fallbacks,
        "carries": st.carries,
        "restarts": st.restarts,
        "factorisations": st.factorisations,
        "contact_t1s": st.contact_t1s,
        "zips": st.zips,
        "crossings_left": st.crossings_left,
        "step_min_s": float(dt[k]) if dt.size else None,
        "step_min_at_s": float(ts[k + 1]) if dt.size else None,
        "step_quantiles_s": {q: float(np.quantile(dt, float(q))) for q in ("0.01", "0.1", "0.5", "0.9")},
        "steps_below_1us": int(np.sum(dt < 1e-6)),
        "step_min_away_from_corners_s": float(away.min()) if away.size else None,
        "passive_gas_max_rel_change": float(np.max(np.abs(mesh.gas[keep] / gas0[keep] - 1))),
        "passive_gas_total_rel_change": float(mesh.gas[:nb][live & ~act[:nb]].sum() / passive0 - 1),
        "active_gas_rel_change": float(np.max(np.abs(mesh.gas[act] / gas0[act] - 1))),
    }
    return out


if __name__ == "__main__":
    main()
