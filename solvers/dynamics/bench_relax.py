"""``foam bench relax``: Newton's relaxation of a free cluster, optionally side by side with Surface Evolver.

The input is Surface Evolver users' first exercise: a free cluster of ``N``
bubbles given as polygons, the Voronoi cells of a hexagonal lattice whose seeds
are moved by a quarter spacing in random directions (:func:`jittered_hex_polygons`),
5 mm bubbles, gas set so every bubble's target is the mean area (``--gas mean``,
default) or its polygon's own area (``--gas own``); ``--input voronoi`` takes a
Voronoi foam with two Lloyd steps instead. ``--input evolver-cluster`` relaxes the
hexagonal cluster at fixed areas (the targets) and also with Surface Evolver
(:func:`solvers.dynamics.surface_evolver.compare`): both times (foammesh's wall and
CPU time, Evolver's CPU clock refined twice), the relative energy difference to Evolver's
energy extrapolated to infinitely many segments, the films where the final
topologies differ, and Evolver started at foammesh's equilibrium (same topology)
for the energy difference there. Last line: one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np
from scipy.spatial import Voronoi

import foammesh as fm
from solvers.dynamics.params import Params
from solvers.dynamics.relax import relax


def jittered_hex_polygons(n: int, bubble_diameter: float = 5e-3, shift: float = 0.25, seed: int = 0) -> list:
    """The Voronoi cells of the ``n`` hexagonal-lattice sites nearest the origin, seeds moved by ``shift`` spacings.

    Every seed (the ``n`` kept and a margin of lattice sites around them, which
    close the outer cells) moves by ``shift`` lattice spacings in a uniformly random
    direction (``seed``). The spacing gives a hexagonal cell the area of a disk of
    diameter ``bubble_diameter`` (m). Returns ``n`` polygons ``(k, 2)`` (m) for
    :func:`foammesh.from_polygons`.
    """
    if n < 1:
        raise ValueError(f"jittered_hex_polygons: n must be at least 1, got {n}")
    area = np.pi * bubble_diameter**2 / 4
    s = np.sqrt(2 * area / np.sqrt(3))
    k = int(np.ceil(np.sqrt(n))) + 4
    i, j = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1))
    p = np.column_stack([(i + 0.5 * j).ravel(), (np.sqrt(3) / 2 * j).ravel()]) * s
    order = np.lexsort((np.arctan2(p[:, 1], p[:, 0]), np.round(np.hypot(*p.T) / s, 9)))
    p = p[order]
    ang = np.random.default_rng(seed).uniform(0, 2 * np.pi, len(p))
    p = p + shift * s * np.column_stack([np.cos(ang), np.sin(ang)])
    vor = Voronoi(p)
    return [vor.vertices[vor.regions[vor.point_region[q]]] for q in range(n)]


def hex_cluster(n: int, gas: str = "mean", seed: int = 0) -> fm.FoamMesh:
    """The free cluster of :func:`jittered_hex_polygons` at 1 atm, with every target the mean area (``gas="mean"``)
    or its polygon's area (``"own"``)."""
    m = fm.from_polygons(jittered_hex_polygons(n, seed=seed), boundary="free")
    if gas == "mean":
        a = m.bubble_areas()
        m.gas[: m.n_bubble_slots] *= np.nanmean(a) / a
    elif gas != "own":
        raise ValueError(f"hex_cluster: gas must be 'mean' or 'own', got {gas!r}")
    return m


def add_relax(subparsers: argparse._SubParsersAction) -> None:
    """Add ``relax`` to ``foam bench``."""
    p = subparsers.add_parser("relax", help="Newton relaxation of a free cluster")
    p.add_argument("--bubbles", type=int, default=1000, help="bubbles in the cluster")
    p.add_argument("--input", choices=("hex", "evolver-cluster", "voronoi"), default="hex",
                   help="hex: a jittered hexagonal cluster; evolver-cluster: the same at fixed areas, also relaxed "
                        "by Surface Evolver; voronoi: a free Voronoi foam, 2 Lloyd steps")  # fmt: skip
    p.add_argument("--refinements", type=int, default=3, help="Evolver: refinements after the first relaxation")
    p.add_argument("--gas", choices=("mean", "own"), default="mean", help="targets: the mean area, or each its own")
    p.add_argument("--fixed", choices=("gas", "area"), default="gas", help="what relax holds")
    p.add_argument("--seed", type=int, default=0, help="jitter / Voronoi seed")
    p.set_defaults(func=run_relax)


def run_relax(args: argparse.Namespace) -> int:
    """Relax the cluster, print the figures; the last line is one JSON object."""
    if args.input == "voronoi":
        mesh = fm.voronoi_foam(args.bubbles, seed=args.seed, boundary="free", lloyd=2)
    else:
        mesh = hex_cluster(args.bubbles, args.gas, args.seed)
    start = mesh.copy()
    evolver = args.input == "evolver-cluster"
    targets = None
    if evolver or args.fixed == "area":  # the targets the gas was set for: the mean area, or each its own
        a = mesh.bubble_areas()
        targets = np.full(a.size, np.nanmean(a)) if args.gas == "mean" and args.input != "voronoi" else a
    params = Params()
    relax(fm.voronoi_foam(9, seed=0, boundary="free"), params)  # compile the kernels outside the timing
    t0 = time.perf_counter()
    cpu0 = time.process_time()
    rep = relax(mesh, params, areas=targets, progress=True)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - cpu0
    out = {
        "bubbles": mesh.n_bubbles,
        "input": args.input,
        "fixed": "gas" if targets is None else "area",
        "wall_s": wall,
        "cpu_s": cpu,
        "converged": rep.converged,
        "t1_count": rep.t1_count,
        "boundary_t1_count": rep.boundary_t1_count,
        "newton_iterations": rep.newton_iterations,
        "factorisations": rep.factorisations,
        "max_angle_error_deg": rep.max_angle_error_deg,
        "max_laplace_error": rep.max_laplace_error,
        "energy": rep.energy,
        "film_length": mesh.total_film_length(),
        "load": os.getloadavg()[0],
    }
    print(f"relax {mesh.n_bubbles} bubbles: {wall:.3f} s, {rep.newton_iterations} Newton iterations, "
          f"{rep.t1_count} T1s, angles within {rep.max_angle_error_deg:.2g} deg, "
          f"Laplace {rep.max_laplace_error:.2g}")  # fmt: skip
    if evolver and targets is not None:
        from solvers.dynamics.surface_evolver import compare

        out.update(compare(start, mesh, targets, cpu, refinements=args.refinements))
        print(f"Surface Evolver: {out['evolver_refined_twice_s']:.3f} s CPU refined twice, energy difference "
              f"{out['energy_rel_diff']:.3g} (same topology: {out['energy_rel_diff_same_topology']:.3g})")  # fmt: skip
    print(json.dumps(out))
    return 0
