"""Parameter sweeps of any model ``f(**params) -> dict of numbers`` on dask.distributed.

A sweep is a list of points (parameter dicts): the Cartesian product of a grid, or a
seeded random sample of a parameter space, each merged with fixed parameters. Every
point runs once on a Dask cluster (a :class:`~dask.distributed.LocalCluster` by default,
or an existing scheduler given by its address); each finished run becomes one row of a
CSV table (``key, status, error, seconds``, the parameters, then the model's summary
figures), written as soon as it arrives. Re-running a sweep on the same table skips the
points already finished (``status == "ok"``; failed points are run again unless
``retry_failed=False``). A point whose model raises is recorded with ``status = "failed"``
and the error; the sweep goes on. ``key`` is the point's parameters as canonical JSON, so
a resumed or extended grid finds its finished points whatever their order.
"""

from __future__ import annotations

import csv
import inspect
import itertools
import json
import logging
import math
import os
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from importlib import import_module
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "RESERVED",
    "SweepResult",
    "grid_points",
    "plot_sweep",
    "random_points",
    "read_results",
    "resolve_model",
    "run_point",
    "sweep",
]

#: Columns every row has, before the parameters.
RESERVED = ("key", "status", "error", "seconds")

#: Distributions of :func:`random_points`, with the arguments each takes.
DISTRIBUTIONS = {"uniform": "[low, high]", "loguniform": "[low, high]", "randint": "[low, high]", "choice": "[values]"}


# -------------------------------------------------------------------- points
def grid_points(grid: Mapping[str, Iterable[Any]], fixed: Mapping[str, Any] | None = None) -> list[dict[str, Any]]:
    """The Cartesian product of a grid, in the order given (last name varies fastest).

    Parameters
    ----------
    grid : mapping name -> values
        The values of each swept parameter.
    fixed : mapping, optional
        Parameters added unchanged to every point.

    Returns
    -------
    list of parameter dicts.
    """
    names = list(grid)
    values = [list(grid[k]) for k in names]
    for k, v in zip(names, values, strict=True):
        if not v:
            raise ValueError(f"grid parameter {k!r} has no values")
    return [{**(fixed or {}), **dict(zip(names, combo, strict=True))} for combo in itertools.product(*values)]


def random_points(
    space: Mapping[str, Mapping[str, Any]], n: int, seed: int = 0, fixed: Mapping[str, Any] | None = None
) -> list[dict[str, Any]]:
    """A seeded random sample of ``n`` points from a parameter space.

    Parameters
    ----------
    space : mapping name -> {distribution: arguments}
        One distribution per parameter: ``{"uniform": [low, high]}``,
        ``{"loguniform": [low, high]}`` (low > 0), ``{"randint": [low, high]}`` (both
        included) or ``{"choice": [values...]}``.
    n : int
        Number of points.
    seed : int
        Seed; the same seed gives the same points (so a sampled sweep can resume).
    fixed : mapping, optional
        Parameters added unchanged to every point.

    Returns
    -------
    list of parameter dicts (values as plain Python numbers).
    """
    rng = np.random.default_rng(seed)
    draws: dict[str, list[Any]] = {}
    for name, spec in space.items():
        if not isinstance(spec, Mapping) or len(spec) != 1:
            raise ValueError(f"sample parameter {name!r}: give one of {', '.join(DISTRIBUTIONS)} as {{kind = args}}")
        (kind, args), = spec.items()  # fmt: skip
        if kind not in DISTRIBUTIONS:
            raise ValueError(
                f"sample parameter {name!r}: unknown distribution {kind!r}; allowed: {', '.join(DISTRIBUTIONS)}"
            )
        if kind == "choice":
            vals = list(args)
            draws[name] = [vals[i] for i in rng.integers(0, len(vals), n)]
            continue
        lo, hi = args
        if kind == "uniform":
            draws[name] = rng.uniform(lo, hi, n).tolist()
        elif kind == "loguniform":
            if lo <= 0:
                raise ValueError(f"sample parameter {name!r}: loguniform needs low > 0, got {lo}")
            draws[name] = np.exp(rng.uniform(math.log(lo), math.log(hi), n)).tolist()
        else:
            draws[name] = rng.integers(int(lo), int(hi) + 1, n).tolist()
    return [{**(fixed or {}), **{k: v[i] for k, v in draws.items()}} for i in range(n)]


def point_key(params: Mapping[str, Any]) -> str:
    """The identity of a point: its parameters as canonical JSON (sorted keys)."""
    return json.dumps(dict(params), sort_keys=True, default=float)


# --------------------------------------------------------------------- model
def resolve_model(model: str | Callable[..., Mapping[str, Any]]) -> Callable[..., Mapping[str, Any]]:
    """A model function from a callable or a ``"package.module:function"`` path."""
    if callable(model):
        return model
    mod, sep, name = str(model).partition(":")
    if not sep or not mod or not name:
        raise ValueError(f"model {model!r} must be a callable or 'package.module:function'")
    try:
        func = getattr(import_module(mod), name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"model {model!r} cannot be imported: {exc}") from None
    if not callable(func):
        raise ValueError(f"model {model!r} is not callable")
    return func


def _same(a: Any, b: Any) -> bool:
    try:
        return bool(a == b) or (isinstance(a, float) and isinstance(b, float) and math.isclose(a, b, rel_tol=1e-12))
    except (TypeError, ValueError):
        return False


def _defaults(func: Callable[..., Any]) -> dict[str, Any]:
    """The default values of ``func``'s keyword arguments (empty when it has no signature)."""
    try:
        sig = inspect.signature(func)
    except (TypeError, ValueError):
        return {}
    return {n: p.default for n, p in sig.parameters.items() if p.default is not inspect.Parameter.empty}


def run_point(func: Callable[..., Mapping[str, Any]], params: dict[str, Any]) -> dict[str, Any]:
    """Run one point and return its row; an exception becomes ``status = "failed"`` with the error.

    A summary figure named like a parameter is dropped when it equals the parameter (the
    model echoes its input) and is an error otherwise; one named like a keyword argument the
    point leaves at its default is dropped when it equals that default (an echoed option, such
    as a variant's name); other non-numbers are errors.
    """
    t0 = time.perf_counter()
    row: dict[str, Any] = {"key": point_key(params), "status": "ok", "error": ""}
    try:
        defaults = _defaults(func)
        out = func(**params)
        if not isinstance(out, Mapping):
            raise TypeError(f"the model returned {type(out).__name__}, not a dict of numbers")
        summary: dict[str, Any] = {}
        for k, v in out.items():
            if k in params and _same(v, params[k]):
                continue  # the model echoes a parameter: the column is there already
            if k not in params and k in defaults and _same(v, defaults[k]):
                continue  # the model echoes an option left at its default
            if k in RESERVED or k in params:
                raise ValueError(f"summary figure {k!r} clashes with a parameter or a reserved column")
            if isinstance(v, (bool, np.bool_)):
                v = int(v)
            if not isinstance(v, (int, float, np.integer, np.floating)):
                raise TypeError(f"summary figure {k!r} is {type(v).__name__}, not a number")
            summary[k] = v.item() if isinstance(v, np.generic) else v
    except Exception as exc:  # noqa: BLE001 - a failing point is recorded, the sweep goes on
        row.update(status="failed", error=f"{type(exc).__name__}: {exc}".replace("\n", " "))
        summary = {}
    row["seconds"] = round(time.perf_counter() - t0, 6)
    row.update(params)
    row.update(summary)
    return row


# --------------------------------------------------------------------- table
def _parse(value: str) -> Any:
    for conv in (int, float):
        try:
            return conv(value)
        except ValueError:
            pass
    return value


def read_results(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of a sweep table, numbers parsed, empty cells dropped, in file order."""
    with open(path, newline="") as fh:
        return [{k: _parse(v) for k, v in r.items() if v != ""} for r in csv.DictReader(fh)]


class _Table:
    """A CSV table appended row by row; a row with new columns (or replacing an earlier row
    of its point) rewrites the file, atomically."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.columns: list[str] = list(RESERVED)
        self.rows: list[dict[str, Any]] = []
        if path.exists() and path.stat().st_size:
            with open(path, newline="") as fh:
                reader = csv.DictReader(fh)
                header = reader.fieldnames or []
                if list(header[: len(RESERVED)]) != list(RESERVED):
                    raise ValueError(
                        f"{path} is not a sweep table: its header starts {header[:4]}, not {list(RESERVED)}"
                    )
                self.columns = list(header)
                self.rows = [dict(r) for r in reader]
            with open(path, "rb") as fh:
                fh.seek(-1, os.SEEK_END)
                cut = fh.read(1) != b"\n"
            if cut:  # a sweep killed while writing: drop the partial last row, its point runs again
                self.rows = self.rows[:-1]
                self._rewrite()
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            self._rewrite()

    def _rewrite(self) -> None:
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=self.columns, extrasaction="ignore")
            w.writeheader()
            w.writerows(self.rows)
        os.replace(tmp, self.path)

    def append(self, row: dict[str, Any]) -> None:
        old = [i for i, r in enumerate(self.rows) if r.get("key") == row["key"]]
        for i in reversed(old):  # a point run again replaces its earlier (failed) row
            del self.rows[i]
        self.rows.append(row)
        new = [k for k in row if k not in self.columns]
        if new or old:
            self.columns += new
            self._rewrite()
            return
        with open(self.path, "a", newline="") as fh:
            csv.DictWriter(fh, fieldnames=self.columns, extrasaction="ignore").writerow(row)


# --------------------------------------------------------------------- sweep
@dataclass
class SweepResult:
    """Outcome of :func:`sweep`.

    Attributes
    ----------
    path : Path
        The CSV table.
    n_points : int
        Points in the sweep.
    n_skipped : int
        Points already finished in the table and not run again.
    n_ok, n_failed : int
        Points run now that succeeded / failed.
    seconds : float
        Wall time of the runs (cluster start-up excluded).
    """

    path: Path
    n_points: int
    n_skipped: int
    n_ok: int
    n_failed: int
    seconds: float

    def rows(self) -> list[dict[str, Any]]:
        """The table's rows (:func:`read_results`)."""
        return read_results(self.path)


def sweep(
    model: str | Callable[..., Mapping[str, Any]],
    points: list[dict[str, Any]] | None = None,
    *,
    grid: Mapping[str, Iterable[Any]] | None = None,
    sample: Mapping[str, Mapping[str, Any]] | None = None,
    n_samples: int = 0,
    seed: int = 0,
    fixed: Mapping[str, Any] | None = None,
    out: str | os.PathLike[str] = "sweep.csv",
    scheduler: str | None = None,
    n_workers: int | None = None,
    threads_per_worker: int = 1,
    processes: bool = True,
    retry_failed: bool = True,
    progress: bool = True,
) -> SweepResult:
    """Run a model over a grid or a random sample of parameters on dask.distributed.

    Parameters
    ----------
    model : callable or "package.module:function"
        ``f(**params) -> dict`` of summary numbers; must be importable by the workers
        (a module-level function).
    points : list of dicts, optional
        The points themselves; otherwise ``grid`` (:func:`grid_points`) or ``sample`` with
        ``n_samples`` and ``seed`` (:func:`random_points`; a point drawn twice runs once).
    fixed : mapping, optional
        Parameters added to every point of a grid or sample.
    out : path
        The CSV table, created or resumed (see the module docstring).
    scheduler : str, optional
        Address of an existing Dask scheduler (e.g. ``"tcp://host:8786"``); by default a
        :class:`~dask.distributed.LocalCluster` of ``n_workers`` workers (Dask's default
        number if None), ``threads_per_worker`` threads each, in processes or threads.
    retry_failed : bool
        Run again the points that failed in an earlier sweep on the same table.
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    SweepResult
    """
    from dask.distributed import Client, LocalCluster, as_completed
    from tqdm.auto import tqdm

    func = resolve_model(model)
    given = sum(x is not None for x in (points, grid, sample))
    if given != 1:
        raise ValueError("give exactly one of points, grid or sample")
    if grid is not None:
        points = grid_points(grid, fixed)
    elif sample is not None:
        if n_samples < 1:
            raise ValueError(f"a random sample needs n_samples >= 1, got {n_samples}")
        drawn = random_points(sample, n_samples, seed, fixed)
        unique = {point_key(p): p for p in drawn}  # a discrete space may draw a point twice: run it once
        points = list(unique.values())
    assert points is not None
    for p in points:
        bad = [k for k in p if k in RESERVED]
        if bad:
            raise ValueError(f"parameter name {bad[0]!r} is reserved for the table ({', '.join(RESERVED)})")
    keys = [point_key(p) for p in points]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise ValueError(f"the sweep has the same point twice: {dup}")
    table = _Table(Path(out))
    finished = {r["key"] for r in table.rows if r.get("status") == "ok" or not retry_failed}
    todo = [p for p, k in zip(points, keys, strict=True) if k not in finished]
    n_ok = n_failed = 0
    t0 = time.perf_counter()
    if todo:
        cluster = None
        if scheduler is None:
            cluster = LocalCluster(
                n_workers=n_workers,
                threads_per_worker=threads_per_worker,
                processes=processes,
                dashboard_address=":0",
                silence_logs=logging.WARNING,
            )
        client = Client(scheduler if cluster is None else cluster)
        try:
            t0 = time.perf_counter()
            futures = client.map(run_point, [func] * len(todo), todo, pure=False)
            where = {f.key: p for f, p in zip(futures, todo, strict=True)}
            bar = tqdm(total=len(points), initial=len(points) - len(todo), desc="sweep", disable=not progress)
            for fut in as_completed(futures):
                if fut.status == "finished":
                    row = fut.result()
                else:  # the worker died or the task could not run: record it and go on
                    params = where[fut.key]
                    row = {"key": point_key(params), "status": "failed", "error": f"dask: {fut.exception()!r}"}
                    row.update(seconds="", **params)
                table.append(row)
                n_ok += row["status"] == "ok"
                n_failed += row["status"] != "ok"
                bar.update(1)
                bar.set_postfix(failed=n_failed)
                fut.release()
            bar.close()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    return SweepResult(Path(out), len(points), len(points) - len(todo), n_ok, n_failed, time.perf_counter() - t0)


# -------------------------------------------------------------------- figure
def plot_sweep(
    rows: list[dict[str, Any]],
    path: str | os.PathLike[str],
    *,
    x: str,
    y: str,
    kind: str = "line",
    hue: str | None = None,
    title: str | None = None,
    vmin: float | None = None,
    vmax: float | None = None,
) -> Path:
    """A figure of a sweep table: ``y`` against ``x`` (``kind="line"``), or a map.

    Parameters
    ----------
    rows : list of dicts
        The table (:func:`read_results`); failed rows are left out.
    path : path
        The image to write (PNG, or any format matplotlib knows by the suffix).
    x, y : str
        Columns: for ``"line"`` the abscissa and the plotted figure (mean over the other
        parameters, with their standard deviation as error bars); for ``"map"`` the two
        axes of the grid.
    kind : {"line", "map"}
        ``"map"`` colours the (x, y) grid by the mean of the column ``hue`` in each cell.
    hue : str, optional
        For ``"line"``: one line per value of this column; for ``"map"``: the coloured column.
    title : str, optional
        Figure title.
    vmin, vmax : float, optional
        Colour range of a map (default the data's).

    Returns
    -------
    The path written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if r.get("status") == "ok"]
    cols = [x, y] + ([hue] if hue else [])
    missing = [c for c in cols if not ok or c not in ok[0]]
    if missing:
        raise ValueError(f"figure column {missing[0]!r} is not in the table's successful rows")
    if kind not in ("line", "map"):
        raise ValueError(f"figure kind {kind!r}: allowed line, map")
    fig, ax = plt.subplots(figsize=(5.5, 4.2), constrained_layout=True)
    if kind == "line":
        groups = sorted({r[hue] for r in ok}) if hue else [None]
        for g in groups:
            sel = [r for r in ok if hue is None or r[hue] == g]
            xs = sorted({r[x] for r in sel})
            vals = [np.array([r[y] for r in sel if r[x] == v], dtype=float) for v in xs]
            ax.errorbar(xs, [np.nanmean(v) for v in vals], yerr=[np.nanstd(v) for v in vals], marker="o",
                        capsize=3, label=None if g is None else f"{hue} = {g}")  # fmt: skip
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        if hue:
            ax.legend(frameon=False)
    else:
        if not hue:
            raise ValueError("a map figure needs hue = the column to colour by")
        xs, ys = sorted({r[x] for r in ok}), sorted({r[y] for r in ok})
        grid = np.full((len(ys), len(xs)), np.nan)
        for i, yv in enumerate(ys):
            for j, xv in enumerate(xs):
                v = [float(r[hue]) for r in ok if r[x] == xv and r[y] == yv]
                grid[i, j] = np.nanmean(v) if v else np.nan
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="coolwarm", interpolation="nearest",
                       vmin=vmin, vmax=vmax)  # fmt: skip
        ax.set_xticks(range(len(xs)), [f"{v:.3g}" if isinstance(v, float) else str(v) for v in xs])
        ax.set_yticks(range(len(ys)), [f"{v:.3g}" if isinstance(v, float) else str(v) for v in ys])
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        fig.colorbar(im, ax=ax, label=hue)
    if title:
        ax.set_title(title)
    path = Path(path)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
