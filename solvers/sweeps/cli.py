"""``foam sweep SPEC.toml``: a parameter sweep described by a TOML file; ``foam bench sweep``.

The spec (every key but ``model`` and one of ``grid``/``sample`` is optional)::

    model = "edge_model"          # a name in MODELS, or "package.module:function"
    out = "edge_model.csv"        # the table (relative to the working directory);
                                  # default: the spec's name with .csv; --out overrides
    retry_failed = true           # run again points that failed in an earlier sweep

    [fixed]                       # parameters shared by every point
    n_bubbles = 200

    [grid]                        # a grid: the Cartesian product of these lists ...
    amplitude = [1.0, 2.0, 4.0]   # a list, or {linspace = [first, last, count]}
    seed = { range = [0, 3] }     # or {range = [start, stop(, step)]} of integers

    [sample]                      # ... or a seeded random sample (not both)
    n = 20
    seed = 0
    space = { amplitude = { uniform = [1.0, 6.0] }, seed = { randint = [0, 99] } }

    [cluster]                     # the LocalCluster (ignored with --scheduler)
    n_workers = 2
    threads_per_worker = 1
    processes = true

    [figure]                      # a figure of the table (solvers.sweeps.runner.plot_sweep);
                                  # several: [[figure]] tables
    kind = "line"                 # "line" (y against x, one line per hue) or "map"
    x = "amplitude"
    y = "irreversible_first"
    hue = "coupling"              # optional for "line"; the coloured column for "map"
    path = "edge_model.png"       # default: the table's name with .png (_2.png, ... after)
    vmin = 0.0                    # optional colour range of a "map"
    vmax = 1.0

A key that is not allowed, or a parameter the model does not take, stops the sweep
before anything runs, with one line naming it and the allowed values.
"""

from __future__ import annotations

import argparse
import inspect
import json
import logging
import os
import tempfile
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from solvers.sweeps.runner import DISTRIBUTIONS, plot_sweep, read_results, resolve_model, sweep

#: Short names of the sweepable models.
MODELS = {
    "edge_model": "solvers.models.edge_model:simulate",
    "four_bubble": "solvers.models.four_bubble:four_bubble",
    "three_film_mc": "solvers.sweeps.cli:three_film_sample",
    "dynamics": "solvers.sweeps.cli:dynamic_run",
    "coarsening": "solvers.sweeps.coarsening:coarsening_run",
}


def dynamic_run(
    n_bubbles: int = 30,
    disorder: float = 0.2,
    seed: int = 0,
    fraction: float = 0.5,
    period: float = 32.0,
    ramp_fraction: float = 0.25,
    n_cycles: int = 3,
) -> dict[str, float]:
    """A full dynamic run as a sweep point: the central bubble of an Einstein foam pumped cyclically.

    Builds ``fm.voronoi_foam(n_bubbles, seeds="einstein", disorder=disorder, seed=seed)``,
    relaxes it (:func:`solvers.dynamics.relax.relax`, the paper's parameters) and runs
    :class:`solvers.dynamics.simulation.Simulation` for ``n_cycles`` of the ramp-and-hold protocol
    (``period`` s, ramps ``ramp_fraction`` of it) with an amplitude of ``fraction`` of the
    central bubble's volume.

    Returns
    -------
    dict with ``t1_total``, ``t1_first_cycle``, ``t1_last_cycle`` (T1 counts) and the total
    film length before and after (m) and its relative change.
    """
    import foammesh as fm
    from solvers.dynamics.drive import RampHold
    from solvers.dynamics.params import Params
    from solvers.dynamics.relax import relax
    from solvers.dynamics.simulation import Simulation

    mesh = fm.voronoi_foam(int(n_bubbles), seeds="einstein", disorder=float(disorder), seed=int(seed))
    params = Params()
    relax(mesh, params)
    before = mesh.total_film_length()
    sim = Simulation(mesh, params, RampHold(period=float(period), ramp_fraction=float(ramp_fraction)),
                     fraction=float(fraction), record_every=float(period) / 8, progress=False)  # fmt: skip
    sim.run(int(n_cycles))
    cycles = [r.cycle for r in sim.t1_log]
    after = mesh.total_film_length()
    return {
        "t1_total": len(cycles),
        "t1_first_cycle": sum(c == 0 for c in cycles),
        "t1_last_cycle": sum(c == int(n_cycles) - 1 for c in cycles),
        "length_before": before,
        "length_after": after,
        "length_change": (after - before) / before,
    }


def three_film_sample(
    disorder: float = 0.2,
    seed: int = 0,
    mean_length: float = 3e-3,
    dp: float = 5.0,
    hold: float = 3.0,
    dt: float = 5e-4,
) -> dict[str, float]:
    """One sample of the three-film Monte Carlo (the paper's Fig. 3e,f) as a sweep point.

    The three film lengths are ``mean_length * max(1 + disorder * z, 0.2)`` (m) with
    ``z`` three standard normals drawn from ``seed`` (the same ``z`` at every disorder, so a
    sweep over disorder compares the same structures), run by
    :func:`solvers.models.three_film.three_film` with the pressure step ``dp`` (Pa) held ``hold`` s.

    Returns
    -------
    dict with ``abs_area`` (m^2, the enclosed path area's magnitude), ``enclosed_area``,
    ``non_closure``, ``max_displacement`` (m), ``aspect`` and ``length_disorder`` (std/mean
    of the three lengths drawn).
    """
    import numpy as np

    from solvers.models.three_film import three_film

    z = np.random.default_rng(int(seed)).standard_normal(3)
    lengths = float(mean_length) * np.clip(1.0 + float(disorder) * z, 0.2, None)
    out = three_film((float(lengths[0]), float(lengths[1]), float(lengths[2])), dp=dp, hold=hold, dt=dt)
    return {
        "abs_area": abs(float(out["enclosed_area"])),
        "enclosed_area": float(out["enclosed_area"]),
        "non_closure": float(out["non_closure"]),
        "max_displacement": float(out["max_displacement"]),
        "aspect": float(out["aspect"]),
        "length_disorder": float(out["disorder"]),
    }


_TOP = ("cluster", "figure", "fixed", "grid", "model", "out", "retry_failed", "sample")
_SECTIONS = {
    "sample": ("n", "seed", "space"),
    "cluster": ("n_workers", "processes", "threads_per_worker"),
    "figure": ("hue", "kind", "path", "title", "vmax", "vmin", "x", "y"),
}


def _fail(msg: str) -> SystemExit:
    return SystemExit(f"foam sweep: {msg}")


def _check_keys(where: str, table: dict[str, Any], allowed: tuple[str, ...]) -> None:
    for key in table:
        if key not in allowed:
            raise _fail(f"unknown key {key!r} in {where}; allowed: {', '.join(allowed)}")


def _grid_values(path: Path, name: str, v: Any) -> list[Any]:
    """A grid entry: a list, ``{range = [start, stop]}`` / ``[start, stop, step]`` or ``{linspace = [a, b, n]}``."""
    if isinstance(v, list) and v:
        return v
    if isinstance(v, dict) and len(v) == 1:
        (kind, args), = v.items()  # fmt: skip
        if kind == "range" and isinstance(args, list) and len(args) in (2, 3) and all(isinstance(a, int) for a in args):
            out = list(range(*args))
            if out:
                return out
        if (
            kind == "linspace"
            and isinstance(args, list)
            and len(args) == 3
            and isinstance(args[2], int)
            and args[2] > 0
        ):
            import numpy as np

            return [float(x) for x in np.linspace(float(args[0]), float(args[1]), args[2])]
    raise _fail(
        f"grid parameter {name!r} in {path} must be a non-empty list, {{range = [start, stop(, step)]}} of integers"
        " or {linspace = [first, last, count]}"
    )


def load_spec(path: Path) -> dict[str, Any]:
    """Read and check a sweep spec; raise ``SystemExit`` with one line naming a bad key."""
    try:
        with open(path, "rb") as fh:
            spec = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise _fail(f"{path}: not valid TOML: {exc}") from None
    _check_keys(str(path), spec, _TOP)
    if isinstance(spec.get("figure"), dict):
        spec["figure"] = [spec["figure"]]
    for i, fig in enumerate(spec.get("figure", [])):
        if not isinstance(fig, dict):
            raise _fail(f"'figure' in {path} must be a table [figure] or tables [[figure]]")
        _check_keys(f"[figure] of {path}", fig, _SECTIONS["figure"])
        missing = [k for k in ("x", "y") if k not in fig]
        if missing:
            raise _fail(f"[figure] number {i + 1} of {path} needs {missing[0]!r}")
    for name, allowed in _SECTIONS.items():
        if name in spec and name != "figure":
            if not isinstance(spec[name], dict):
                raise _fail(f"{name!r} in {path} must be a table [{name}]")
            _check_keys(f"[{name}] of {path}", spec[name], allowed)
    if "model" not in spec:
        raise _fail(f"{path} names no model; give model = one of {', '.join(MODELS)} or 'package.module:function'")
    if ("grid" in spec) == ("sample" in spec):
        raise _fail(f"{path} must have exactly one of [grid] or [sample]")
    if "grid" in spec:
        for k, v in spec["grid"].items():
            spec["grid"][k] = _grid_values(path, k, v)
    if "sample" in spec:
        s = spec["sample"]
        if not isinstance(s.get("n"), int) or s["n"] < 1 or not isinstance(s.get("space"), dict):
            raise _fail(f"[sample] of {path} needs n = a positive integer and space = {{name = {{kind = args}}}}")
        for k, v in s["space"].items():
            if not isinstance(v, dict) or len(v) != 1 or next(iter(v)) not in DISTRIBUTIONS:
                raise _fail(f"sample parameter {k!r} in {path}: allowed distributions {', '.join(DISTRIBUTIONS)}")
    return spec


def model_of(spec: dict[str, Any]) -> Any:
    """The model function a spec names, with its parameters checked against the spec's."""
    name = spec["model"]
    target = MODELS.get(name, name)
    if ":" not in target:
        raise _fail(f"unknown model {name!r}; allowed: {', '.join(MODELS)} or 'package.module:function'")
    try:
        func = resolve_model(target)
    except ValueError as exc:
        raise _fail(str(exc)) from None
    sig = inspect.signature(func)
    if not any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values()):
        allowed = [p for p in sig.parameters]
        names = list(spec.get("fixed", {})) + list(spec.get("grid", {})) + list(spec.get("sample", {}).get("space", {}))
        for k in names:
            if k not in allowed:
                raise _fail(f"model {name!r} has no parameter {k!r}; allowed: {', '.join(allowed)}")
    return func


def run_spec(spec_path: Path, *, scheduler: str | None = None, out: Path | None = None, progress: bool = True) -> int:
    """Run the sweep of a spec file, then its figure; print a one-line summary. Returns the exit code."""
    spec = load_spec(spec_path)
    func = model_of(spec)
    table = Path(out or spec.get("out") or spec_path.with_suffix(".csv").name)
    cl = spec.get("cluster", {})
    kw: dict[str, Any] = dict(out=table, fixed=spec.get("fixed"), scheduler=scheduler, progress=progress)
    kw.update(retry_failed=bool(spec.get("retry_failed", True)))
    kw.update(n_workers=cl.get("n_workers"), threads_per_worker=int(cl.get("threads_per_worker", 1)))
    kw.update(processes=bool(cl.get("processes", True)))
    if "grid" in spec:
        res = sweep(func, grid=spec["grid"], **kw)
    else:
        s = spec["sample"]
        res = sweep(func, sample=s["space"], n_samples=s["n"], seed=int(s.get("seed", 0)), **kw)
    print(
        f"{table}: {res.n_points} points, {res.n_skipped} already done, {res.n_ok} ok, "
        f"{res.n_failed} failed, {res.seconds:.1f} s"
    )
    rows = read_results(table) if spec.get("figure") else []
    for i, fig in enumerate(spec.get("figure", [])):
        f = dict(fig)
        default = table.with_suffix(".png") if i == 0 else table.with_name(f"{table.stem}_{i + 1}.png")
        img = Path(f.pop("path", default))
        try:
            plot_sweep(rows, img, **f)
        except ValueError as exc:
            raise _fail(f"figure: {exc}") from None
        print(f"figure: {img}")
    return 1 if res.n_failed and not res.n_ok and not res.n_skipped else 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``foam sweep SPEC.toml [--scheduler ADDRESS] [--out FILE]``."""
    p = subparsers.add_parser("sweep", help="a parameter sweep of a model on Dask, described by a TOML file")
    p.add_argument("spec", type=Path, help="the sweep's TOML spec (see solvers.sweeps.cli)")
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (default: a LocalCluster)")
    p.add_argument("--out", type=Path, default=None, help="the results table (CSV); overrides the spec's out")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=lambda a: run_spec(a.spec, scheduler=a.scheduler, out=a.out, progress=not a.no_progress))


# --------------------------------------------------------------------- bench
def register_bench(subparsers: argparse._SubParsersAction) -> None:
    """Add ``foam bench sweep``: the speed-up of an edge-model sweep from 1 to 2 local workers."""
    p = subparsers.add_parser("sweep", help="speed-up of a Dask sweep of the edge model from 1 to 2 local workers")
    p.add_argument("--points", type=int, default=24, help="points of the sweep (seeds)")
    p.add_argument("--bubbles", type=int, default=2000, help="bubbles of each foam")
    p.add_argument("--repeat", type=int, default=3, help="timings per worker count, interleaved")
    p.set_defaults(func=run_bench)


def _warm() -> int:
    from solvers.models.edge_model import simulate

    simulate(n_bubbles=20, n_cycles=1)
    return os.getpid()


def run_bench(args: argparse.Namespace) -> int:
    """Time the same sweep on warm LocalClusters of 1 and 2 worker processes; last line JSON.

    The repeats alternate 1 and 2 workers so that load from other processes on the machine
    hits both; the speed-up is the ratio of the best times. The CPU time the workers got
    divided by wall time and workers (``cpu_share``, 1 on an idle machine) says how much of
    the cores the other processes left them; twice the ratio of the workers' CPU seconds
    (``speedup_free_cores``) estimates the speed-up two free cores would give (the
    scheduler's own CPU, in this process, not counted). The tables of the two clusters are checked to
    be identical (apart from the timings).
    """
    from dask.distributed import Client, LocalCluster

    from solvers.models.edge_model import simulate

    logging.getLogger("distributed").setLevel(logging.WARNING)
    times: dict[int, list[float]] = {1: [], 2: []}
    share: dict[int, list[float]] = {1: [], 2: []}
    cpus: dict[int, list[float]] = {1: [], 2: []}
    load0 = os.getloadavg()
    grid = {"seed": list(range(args.points))}
    fixed = {"n_bubbles": args.bubbles, "n_cycles": 10}
    clusters: dict[int, Any] = {}
    clients: dict[int, Any] = {}
    tables: dict[int, dict[str, Any]] = {}
    try:
        for w in (1, 2):
            clusters[w] = LocalCluster(
                n_workers=w, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.WARNING
            )
            clients[w] = Client(clusters[w])
            clients[w].run(_warm)  # imports and numba kernels loaded on every worker
        with tempfile.TemporaryDirectory() as tmp:
            for r in range(args.repeat):
                for w in (1, 2):
                    out = Path(tmp) / f"w{w}_{r}.csv"
                    cpu0 = sum(clients[w].run(time.process_time).values())
                    t0 = time.perf_counter()
                    res = sweep(simulate, grid=grid, fixed=fixed, out=out, scheduler=clusters[w].scheduler_address,
                                progress=False)  # fmt: skip
                    wall = time.perf_counter() - t0
                    cpu = sum(clients[w].run(time.process_time).values()) - cpu0
                    times[w].append(wall)
                    share[w].append(cpu / (wall * w))
                    cpus[w].append(cpu)
                    if res.n_failed:
                        raise RuntimeError(f"bench sweep had {res.n_failed} failed points")
                    print(f"repeat {r}: {w} worker(s) {wall:.2f} s, cpu share {share[w][-1]:.0%}")
                    tables[w] = {row["key"]: {k: v for k, v in row.items() if k != "seconds"} for row in res.rows()}
                if tables[1] != tables[2]:
                    raise RuntimeError("the sweep's results differ between 1 and 2 workers")
    finally:
        for c in clients.values():
            c.close()
        for cl in clusters.values():
            cl.close()
    t1, t2 = min(times[1]), min(times[2])
    pairs = [a / b for a, b in zip(times[1], times[2], strict=True)]
    spread = max(max(v) / min(v) for v in times.values()) - 1.0
    ideal = 2.0 * float(np.median(cpus[1])) / float(np.median(cpus[2]))
    load1 = os.getloadavg()
    print(f"best: 1 worker {t1:.2f} s, 2 workers {t2:.2f} s; speed-up {t1 / t2:.2f}; timing spread {spread:.0%}")
    print(f"speed-up of each interleaved pair: {', '.join(f'{p:.2f}' for p in pairs)}")
    print(f"worker CPU seconds per sweep: 1 worker {np.median(cpus[1]):.2f}, 2 workers {np.median(cpus[2]):.2f};"
          f" speed-up with two free cores about {ideal:.2f}")  # fmt: skip
    print(f"load average (1 min) before {load0[0]:.2f}, after {load1[0]:.2f}, on {os.cpu_count()} cores")
    figures = {
        "speedup": round(t1 / t2, 3),
        "seconds_1": [round(t, 3) for t in times[1]],
        "seconds_2": [round(t, 3) for t in times[2]],
        "pair_speedups": [round(p, 3) for p in pairs],
        "cpu_share_1": [round(x, 3) for x in share[1]],
        "cpu_share_2": [round(x, 3) for x in share[2]],
        "cpu_seconds_1": [round(x, 3) for x in cpus[1]],
        "cpu_seconds_2": [round(x, 3) for x in cpus[2]],
        "speedup_free_cores": round(ideal, 3),
        "spread": round(spread, 3),
        "points": args.points,
        "bubbles": args.bubbles,
        "load_before": round(load0[0], 2),
        "load_after": round(load1[0], 2),
        "cores": os.cpu_count(),
        "identical": True,
    }
    print(json.dumps(figures))
    return 0
