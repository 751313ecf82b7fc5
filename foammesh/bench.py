"""``foam bench mesh``: build, check, T1 rate and memory of the mesh, as JSON figures."""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from .builders import voronoi_foam
from .mesh import FoamMesh
from .topology import t1_many


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``mesh`` to ``foam bench``."""
    p = subparsers.add_parser("mesh", help="build / check / T1 rate / memory of the half-edge mesh")
    p.add_argument("--bubbles", type=int, default=100_000, help="bubbles of the foam to build and check")
    p.add_argument("--t1-bubbles", type=int, default=10_000, help="bubbles of the foam for the T1 rate")
    p.add_argument("--t1s", type=int, default=200_000, help="T1 attempts (random films)")
    p.add_argument("--repeat", type=int, default=3, help="repetitions; medians are reported")
    p.set_defaults(func=run)


def mesh_bytes(mesh: FoamMesh) -> int:
    """Bytes held by the mesh's arrays."""
    return int(sum(getattr(mesh, name).nbytes for name in FoamMesh.ARRAYS))


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print the figures; the last line is one JSON object."""
    # Compile and warm the numba kernels outside the timings.
    warm = voronoi_foam(200, seed=0)
    warm.check()
    t1_many(warm.copy(), np.arange(warm.height.size))
    build, check, rates, single = [], [], [], []
    mesh = None
    for r in range(args.repeat):
        t0 = time.perf_counter()
        mesh = voronoi_foam(args.bubbles, seed=r)
        build.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        mesh.check()
        check.append(time.perf_counter() - t0)
        small = voronoi_foam(args.t1_bubbles, seed=r)
        films = np.random.default_rng(r).integers(0, small.height.size, args.t1s)
        t0 = time.perf_counter()
        done, _ = t1_many(small, films)
        dt = time.perf_counter() - t0
        rates.append(done.sum() / dt)
        small.check()
        films = films[:20_000]
        t0 = time.perf_counter()
        n = 0
        for f in films:
            if small.can_t1(int(f)):
                small.t1(int(f))
                n += 1
        single.append(n / (time.perf_counter() - t0))
        print(
            f"repeat {r}: build {build[-1]:.2f} s, check {check[-1]:.3f} s ({args.bubbles} bubbles); "
            f"batched T1 {rates[-1]:.3g}/s, single-call T1 {single[-1]:.3g}/s ({args.t1_bubbles} bubbles)"
        )
    assert mesh is not None
    out = {
        "bubbles": args.bubbles,
        "build_s": float(np.median(build)),
        "check_s": float(np.median(check)),
        "t1_per_s": float(np.median(rates)),
        "t1_single_per_s": float(np.median(single)),
        "t1_bubbles": args.t1_bubbles,
        "bytes_per_bubble": mesh_bytes(mesh) / mesh.n_bubbles,
    }
    print(json.dumps(out))
    return 0
