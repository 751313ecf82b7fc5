"""``foam bench step``: the cost of one implicit step's parts (Jacobian, LU, solve, rate) vs foam size.

A cycle of the paper's protocol takes about the same number of steps at any
size (~270-290 at rtol 1e-6, atol 1e-9 m, for 10^3 and for 10^4 bubbles), with
0.7-1.1 factorisations and ~4 solves per step, so these per-step figures give
the growth of a cycle's cost from 10^3 to 10^5 bubbles without running one.
``lu_backend`` says which sparse LU did the work (PARDISO or SuperLU); with PARDISO,
``reduce_cpu_ms`` is the part of ``lu_cpu_ms`` that eliminates the arc heights (their Schur
complement, :mod:`solvers.dynamics.height_schur`) and ``step_data_cpu_ms`` the part that forms the
matrix's values from the Jacobian's. ``reslope_cpu_ms`` is the Jacobian's cheap refresh for new drag slopes
(:meth:`solvers.dynamics.stiff.StructuredFoam.reslope`). ``crossing_cpu_ms`` is the films' crossing
check done after every step (:func:`foammesh.crossings.first_crossing`). ``--numbering``
builds the foam in the Hilbert order (default) or the seeds' order
(:func:`foammesh.voronoi_foam`), to measure what the memory order costs. With
``--solver reuse`` it also times the solve of ``(I - h J) x = b`` by GMRES on the
factors of ``I - 1.5 h J`` (:mod:`solvers.dynamics.reuse`: ``reuse_solve_ms``,
``reuse_gmres_iterations``, ``reuse_rel_error`` against the LU). With
``--solver iterative`` or ``both`` it also times the iterative solve
(:mod:`solvers.dynamics.krylov`): the incomplete LU (``ilu_ms``) and one GMRES
solve (``gmres_solve_ms``, ``gmres_iterations``, ``gmres_rel_error`` against the LU).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

import foammesh as fm
from foammesh.crossings import first_crossing
from solvers.dynamics import reuse
from solvers.dynamics.params import Params
from solvers.dynamics.pardiso import quiet_blas
from solvers.dynamics.stiff import StructuredFoam, _factor, _Identity, _lu, _solve, _step_data
from solvers.dynamics.system import FoamSystem


def add_step(subparsers: argparse._SubParsersAction) -> None:
    """Add ``step`` to ``foam bench``."""
    p = subparsers.add_parser("step", help="one implicit step's Jacobian, LU, solve and rate: ms each")
    p.add_argument("--bubbles", type=int, default=10_000, help="bubbles of the free Voronoi disk")
    p.add_argument("--h", type=float, default=0.05, help="step (s) in the matrix I - h J")
    p.add_argument("--numbering", choices=("hilbert", "seeds"), default="hilbert",
                   help="the foam's numbering: along a Hilbert curve (default) or its seeds' random order")  # fmt: skip
    p.add_argument("--solver", choices=("direct", "iterative", "both", "reuse"), default="direct",
                   help="linear solve(s) to time: the sparse LU, GMRES on an incomplete LU, both, or the LU "
                        "and GMRES on the LU of the step 1.5 h for the step h")  # fmt: skip
    p.set_defaults(func=run_step)


def _best(fn, repeat: int, clock=time.perf_counter) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = clock()
        fn()
        best = min(best, clock() - t0)
    return best


def run_step(args: argparse.Namespace) -> int:
    """Time the parts of an implicit step (best of a few, one core); the last line is one JSON object.

    OpenBLAS runs on one thread, as in the evolver (:func:`solvers.dynamics.pardiso.quiet_blas`).
    """
    with quiet_blas():
        return _run_step(args)


def _run_step(args: argparse.Namespace) -> int:
    mesh = fm.voronoi_foam(args.bubbles, seed=0, shape="disk", boundary="free", lloyd=1, numbering=args.numbering)
    system = FoamSystem(mesh, Params())
    foam = StructuredFoam(system)
    y = system.state()
    eye = _Identity(y.size)
    system.rate(0.0, y)  # compile / warm
    jac = foam.jacobian(0.0, y)
    repeat = 5 if args.bubbles <= 20_000 else 2
    t_rate = _best(lambda: system.rate(0.0, y), 3 * repeat)
    t_jac = _best(lambda: foam.jacobian(0.0, y), repeat)
    b = system.rate(0.0, y)
    t_jac_cpu = _best(lambda: foam.jacobian(0.0, y), repeat, time.process_time)
    t_cross = _best(lambda: first_crossing(mesh), 3 * repeat, time.process_time)
    t_reslope = _best(lambda: foam.reslope(0.0, y, jac), repeat, time.process_time)
    out: dict[str, object] = {"bubbles": mesh.n_bubbles, "unknowns": int(y.size + mesh.n_bubble_slots),
                              "rate_ms": 1e3 * t_rate, "jacobian_ms": 1e3 * t_jac, "jacobian_cpu_ms": 1e3 * t_jac_cpu,
                              "crossing_cpu_ms": 1e3 * t_cross, "reslope_cpu_ms": 1e3 * t_reslope,
                              "numbering": args.numbering, "load_1min": os.getloadavg()[0]}  # fmt: skip
    x_lu = None
    if args.solver in ("direct", "both", "reuse"):
        t_lu = _best(lambda: _lu(eye - args.h * jac), repeat)
        lu = _lu(eye - args.h * jac)
        t_solve = _best(lambda: _solve(lu, b), 3 * repeat)
        x_lu = _solve(lu, b)
        out.update(lu_fill=_fill(lu[0]), lu_backend="superlu" if hasattr(lu[0], "L") else "pardiso",
                   lu_ms=1e3 * t_lu, solve_ms=1e3 * t_solve,
                   lu_cpu_ms=1e3 * _best(lambda: _lu(eye - args.h * jac), repeat, time.process_time))  # fmt: skip
        lu = _lu(eye - args.h * jac)
        out["solve_cpu_ms"] = 1e3 * _best(lambda: _solve(lu, b), 3 * repeat, time.process_time)
        schur = foam.layout.schur
        data = _step_data(eye - args.h * jac)
        out["step_data_cpu_ms"] = 1e3 * _best(lambda: _step_data(eye - args.h * jac), 3 * repeat, time.process_time)
        if schur is not None:  # PARDISO factors the heights' Schur complement
            out["reduce_cpu_ms"] = 1e3 * _best(lambda: schur.reduce(data), 3 * repeat, time.process_time)
        print(f"{out['bubbles']} bubbles, {out['unknowns']} unknowns: rate {t_rate * 1e3:.2f} ms, "
              f"Jacobian {t_jac * 1e3:.1f} ms, LU {t_lu * 1e3:.1f} ms (fill {out['lu_fill']}), "
              f"solve {t_solve * 1e3:.2f} ms")  # fmt: skip
    if args.solver == "reuse":
        out.update(_reuse(foam, jac, b, args.h, repeat, x_lu))
    if args.solver in ("iterative", "both"):
        t_ilu = _best(lambda: _lu(eye - args.h * jac, "iterative"), 1)
        it = _lu(eye - args.h * jac, "iterative")
        t0 = time.perf_counter()
        x_it = _solve(it, b)
        t_gmres = time.perf_counter() - t0
        out.update(ilu_ms=1e3 * t_ilu, ilu_fill=it[0].nnz(), gmres_solve_ms=1e3 * t_gmres,
                   gmres_iterations=it[0].iterations)  # fmt: skip
        if x_lu is not None:
            out["gmres_rel_error"] = float(np.abs(x_it - x_lu).max() / np.abs(x_lu).max())
        print(f"iterative: incomplete LU {t_ilu * 1e3:.1f} ms (fill {out['ilu_fill']}), GMRES solve "
              f"{t_gmres * 1e3:.1f} ms in {it[0].iterations} iterations")  # fmt: skip
    print(json.dumps(out))
    return 0


def _reuse(foam: StructuredFoam, jac, b: np.ndarray, h: float, repeat: int, x_lu) -> dict[str, object]:
    """GMRES on the factors of ``I - 1.5 h J`` for ``(I - h J) x = b`` (a step shrunk by 1/1.5 on old factors)."""
    factors = reuse.Factors(lambda data: _factor(foam.layout, data))
    n = foam.layout.n

    def stale(c: float) -> reuse.StaleLU:
        data = _step_data(_Identity(n) - c * jac)
        return reuse.StaleLU(factors, data, foam.layout.matrix(data), n)

    stale(1.5 * h).solve(b)
    m = stale(h)
    t = _best(lambda: m.solve(b), repeat)
    t_cpu = _best(lambda: m.solve(b), repeat, time.process_time)
    x = m.solve(b)
    res: dict[str, object] = {"reuse_solve_ms": 1e3 * t, "reuse_solve_cpu_ms": 1e3 * t_cpu,
                              "reuse_gmres_iterations": m.last_iterations,
                              "reuse_factorisations": factors.factorisations}  # fmt: skip
    if x_lu is not None:
        res["reuse_rel_error"] = float(np.abs(x - x_lu).max() / np.abs(x_lu).max())
    print(f"reuse: GMRES on the factors of I - {1.5 * h:g} J: {t * 1e3:.1f} ms in {m.last_iterations} iterations")
    return res


def _fill(f) -> int:
    """Entries in the factors of a SuperLU or PARDISO factorisation."""
    if hasattr(f, "L"):
        return int(f.L.nnz + f.U.nnz)
    return getattr(f, "lu", f).owner.nnz_factors()  # a ReducedLU: its Schur complement's factors
