"""``foam bench cycles``: the paper's protocol (32 s ramp-hold, one bubble volume) on a relaxed free cluster."""

from __future__ import annotations

import argparse
import json
import time

import foammesh as fm
from solvers.dynamics.drive import RampHold
from solvers.dynamics.params import Params
from solvers.dynamics.relax import relax
from solvers.dynamics.simulation import Simulation, passive_volume_change


def add_cycles(subparsers: argparse._SubParsersAction) -> None:
    """Add ``cycles`` to ``foam bench``."""
    p = subparsers.add_parser("cycles", help="overdamped cycles of the paper's protocol: wall time, steps, T1s")
    p.add_argument("--bubbles", type=int, default=1000, help="bubbles of the free Voronoi disk")
    p.add_argument("--cycles", type=int, default=10, help="cycles of 32 s")
    p.add_argument("--fraction", type=float, default=1.0, help="amplitude as a fraction of the active bubble's volume")
    p.add_argument("--seed", type=int, default=0, help="foam seed")
    p.set_defaults(func=run_cycles)


def run_cycles(args: argparse.Namespace) -> int:
    """Relax a foam (untimed), then time the cycles; the last line printed is one JSON object."""
    mesh = fm.voronoi_foam(args.bubbles, seed=args.seed, shape="disk", boundary="free", lloyd=2)
    t0 = time.perf_counter()
    rep = relax(mesh, method="continuation")
    relax_s = time.perf_counter() - t0
    params = Params()
    sim = Simulation(mesh, params, RampHold(period=32.0, ramp_fraction=0.25), fraction=args.fraction,
                     record_every=4.0, progress=True)  # fmt: skip
    t0 = time.perf_counter()
    traj = sim.run(args.cycles)
    wall = time.perf_counter() - t0
    st = sim.evolver.stats
    out = {
        "bubbles": mesh.n_bubbles,
        "cycles": args.cycles,
        "wall_s": wall,
        "steps": st.steps,
        "rate_evals": st.rate_evals,
        "restarts": st.restarts,
        "jacobians": st.jacobians,
        "factorisations": st.factorisations,
        "t1_count": len(sim.t1_log),
        "t1_per_cycle": len(sim.t1_log) / max(1, args.cycles),
        "passive_dV_over_V": passive_volume_change(traj, sim.active),
        "rtol": params.rtol,
        "atol_m": params.atol,
        "relax_s": relax_s,
        "relax_t1": rep.t1_count,
    }
    print(f"{args.cycles} cycles on {mesh.n_bubbles} bubbles: {wall:.1f} s wall, {st.steps} BDF steps "
          f"(rtol {params.rtol:g}, atol {params.atol:g} m), {len(sim.t1_log)} T1s")  # fmt: skip
    print(json.dumps(out))
    return 0
