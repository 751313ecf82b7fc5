"""``foam bench forces|cycles|step|relax|coarsen``: the solver's figures, last line one JSON object."""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import foammesh as fm
from solvers.dynamics.bench_coarsen import add_coarsen
from solvers.dynamics.bench_cycles import add_cycles
from solvers.dynamics.bench_relax import add_relax
from solvers.dynamics.bench_soak import add_soak
from solvers.dynamics.bench_step import add_step
from solvers.dynamics.params import Params
from solvers.dynamics.system import FoamSystem


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``forces``, ``cycles``, ``step``, ``relax`` and ``coarsen`` to ``foam bench``."""
    p = subparsers.add_parser("forces", help="one evaluation of all forces, areas and pressures: ns per film")
    p.add_argument("--bubbles", type=int, default=10_000, help="bubbles of the Voronoi foam")
    p.add_argument("--model", choices=("paper", "variational"), default="paper", help="force model")
    p.add_argument("--repeat", type=int, default=0, help="evaluations to time (default: about 1 s worth)")
    p.set_defaults(func=run_forces)
    add_cycles(subparsers)
    add_step(subparsers)
    add_soak(subparsers)
    add_relax(subparsers)
    add_coarsen(subparsers)


def run_forces(args: argparse.Namespace) -> int:
    """Time the force kernel on one core; print the figures, the last line one JSON object."""
    mesh = fm.voronoi_foam(args.bubbles, seed=0, boundary="free")
    sys_ = FoamSystem(mesh, Params(model=args.model))
    y = sys_.state()
    nv = sys_.nv
    xy, h = y[: 2 * nv].reshape(nv, 2), y[2 * nv :]
    sys_.eval_forces(xy, h)  # compile / warm
    n_films = mesh.n_films
    reps = args.repeat or max(5, int(1e9 / (60.0 * n_films)))
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(reps):
            sys_.eval_forces(xy, h)
        best = min(best, (time.perf_counter() - t0) / reps)
    t0 = time.perf_counter()
    for _ in range(max(1, reps // 4)):
        sys_.rate(0.0, y)
    rate_s = (time.perf_counter() - t0) / max(1, reps // 4)
    out = {
        "bubbles": mesh.n_bubbles,
        "films": n_films,
        "model": args.model,
        "evaluations": reps,
        "seconds_per_eval": best,
        "ns_per_film": best / n_films * 1e9,
        "ns_per_film_rate": rate_s / n_films * 1e9,
    }
    print(f"forces+areas+pressures, {n_films} films: {out['ns_per_film']:.1f} ns/film "
          f"(with the overdamped rate and Python call: {out['ns_per_film_rate']:.1f} ns/film)")  # fmt: skip
    print(json.dumps(out))
    return 0
