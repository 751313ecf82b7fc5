"""Measurements of a coarsening foam from its trajectory: the scaling-state laws of 2D foams.

Per frame (from the recorded films, so they run on simulations and reconstructions alike):
the number of bubbles and their mean area, the side-number distribution ``p(n)`` and its
second moment ``mu2 = <(n - <n>)^2>``, Lewis' law (the mean area of n-sided bubbles,
``A_n / <A>``, linear in ``n``), and Aboav-Weaire's law (the mean side number ``m(n)`` of
the neighbours of n-sided bubbles: ``n m(n) = (6 - a) n + 6 a + mu2``). Side statistics
use the interior bubbles (none of whose films faces the outside); their neighbours may be
any bubble. Over the run: the growth of the mean area (linear in the scaling state,
``d<A>/dt`` in units of von Neumann's ``kappa``) and the T2s per unit time.

Published 2D values for the scaling state (Glazier, Gross, Stavans 1987; Stavans 1993;
Weaire and Rivier 1984): ``mu2`` about 1.2-1.5, Aboav's ``a`` about 1.2, Lewis' law with
a slope near 1/4 to 1/3 of ``<A>`` per side.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from foammesh.trajectory import Trajectory


def frame_sides(traj: Trajectory, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(sides, interior, pairs)`` of frame ``k``: sides per bubble id (0 if absent), a bool mask of the
    bubbles with no film on the outside, and the ``(n, 2)`` bubble pairs of the films between two bubbles."""
    fb, _ = traj.films(k)
    nb = traj.bubble_ids.size
    sides = np.bincount(fb[fb >= 0], minlength=nb)[:nb]
    edge = np.zeros(nb, dtype=bool)
    edge[fb[:, 0][fb[:, 1] < 0]] = True
    edge[fb[:, 1][fb[:, 0] < 0]] = True
    interior = (sides > 0) & ~edge
    pairs = fb[(fb[:, 0] >= 0) & (fb[:, 1] >= 0)]
    return sides, interior, pairs


def side_distribution(sides: np.ndarray) -> dict[str, Any]:
    """``p(n)`` (a dict n -> fraction), ``mean`` and ``mu2`` of a set of side numbers."""
    s = np.asarray(sides, dtype=np.int64)
    if s.size == 0:
        return {"p": {}, "mean": float("nan"), "mu2": float("nan"), "count": 0}
    ns, counts = np.unique(s, return_counts=True)
    return {"p": {int(n): float(c / s.size) for n, c in zip(ns, counts, strict=True)}, "mean": float(s.mean()),
            "mu2": float(np.mean((s - s.mean()) ** 2)), "count": int(s.size)}  # fmt: skip


def lewis(traj: Trajectory, k: int) -> dict[str, Any]:
    """Lewis' law in frame ``k``: ``A_n / <A>`` per side number of the interior bubbles and its linear fit.

    Returns ``n``, ``ratio`` (lists), ``slope`` and ``intercept`` of ``A_n / <A> = intercept + slope n``
    (least squares weighted by the number of bubbles of each n), ``n0 = -intercept / slope``.
    """
    sides, inner, _ = frame_sides(traj, k)
    a = traj.bubble_area[k]
    ok = inner & np.isfinite(a)
    mean = float(a[ok].mean()) if ok.any() else float("nan")
    ns = np.unique(sides[ok])
    ratio = np.array([a[ok & (sides == n)].mean() / mean for n in ns])
    w = np.array([np.sum(ok & (sides == n)) for n in ns], dtype=float)
    fit = _line(ns, ratio, w)
    return {"n": ns.tolist(), "ratio": ratio.tolist(), "count": w.astype(int).tolist(), **fit,
            "n0": -fit["intercept"] / fit["slope"] if fit["slope"] else float("nan")}  # fmt: skip


def aboav_weaire(traj: Trajectory, k: int) -> dict[str, Any]:
    """Aboav-Weaire in frame ``k``: ``m(n)`` of the interior bubbles, and ``a`` from ``n m(n) = (6 - a) n + b``.

    Returns ``n``, ``m`` (lists), ``a``, ``b`` (the fitted intercept; the law predicts
    ``6 a + mu2``) and ``mu2`` of the same bubbles.
    """
    sides, inner, pairs = frame_sides(traj, k)
    tot = np.zeros(sides.size)
    np.add.at(tot, pairs[:, 0], sides[pairs[:, 1]])
    np.add.at(tot, pairs[:, 1], sides[pairs[:, 0]])
    deg = np.zeros(sides.size)
    np.add.at(deg, pairs.ravel(), 1.0)
    ns = np.unique(sides[inner])
    m = np.array([tot[inner & (sides == n)].sum() / deg[inner & (sides == n)].sum() for n in ns])
    w = np.array([np.sum(inner & (sides == n)) for n in ns], dtype=float)
    fit = _line(ns, ns * m, w)
    return {"n": ns.tolist(), "m": m.tolist(), "a": 6.0 - fit["slope"], "b": fit["intercept"],
            "mu2": side_distribution(sides[inner])["mu2"]}  # fmt: skip


def _line(x: np.ndarray, y: np.ndarray, w: np.ndarray) -> dict[str, float]:
    """Weighted least-squares line ``y = intercept + slope x`` (NaN with fewer than two points)."""
    if len(x) < 2:
        return {"slope": float("nan"), "intercept": float("nan")}
    slope, intercept = np.polyfit(np.asarray(x, float), np.asarray(y, float), 1, w=np.sqrt(w))
    return {"slope": float(slope), "intercept": float(intercept)}


def coarsening_series(traj: Trajectory) -> dict[str, np.ndarray]:
    """Per frame: ``time`` (s), ``bubbles`` (live), ``mean_area`` (m^2), ``mu2`` and ``mean_sides`` (interior)."""
    nt = traj.n_frames
    out = {k: np.zeros(nt) for k in ("bubbles", "mean_area", "mu2", "mean_sides")}
    for k in range(nt):
        a = traj.bubble_area[k]
        ok = np.isfinite(a)
        out["bubbles"][k] = ok.sum()
        out["mean_area"][k] = a[ok].mean() if ok.any() else np.nan
        sides, inner, _ = frame_sides(traj, k)
        d = side_distribution(sides[inner])
        out["mu2"][k], out["mean_sides"][k] = d["mu2"], d["mean"]
    return {"time": np.asarray(traj.time, dtype=float), **out}


def growth(series: dict[str, np.ndarray], kappa: float, tail: float = 0.5) -> dict[str, float]:
    """Linear fit of the mean area over the last ``tail`` of the run's time: ``d<A>/dt`` (m^2/s) and over kappa.

    Also ``r2`` of the fit (1 for an exactly linear growth) and the exponent ``beta`` of a
    power law ``<A> ~ t'^beta`` over the same frames, ``t'`` counted from the fit's zero.
    """
    t, a = series["time"], series["mean_area"]
    sel = t >= t[0] + (1 - tail) * (t[-1] - t[0])
    if sel.sum() < 3:
        return {"rate": float("nan"), "rate_over_kappa": float("nan"), "r2": float("nan"), "beta": float("nan")}
    slope, icpt = np.polyfit(t[sel], a[sel], 1)
    resid = a[sel] - (icpt + slope * t[sel])
    r2 = 1 - float(np.sum(resid**2) / np.sum((a[sel] - a[sel].mean()) ** 2))
    t0 = -icpt / slope if slope > 0 else t[0] - 1.0
    tt = t[sel] - t0
    beta = float(np.polyfit(np.log(tt[tt > 0]), np.log(a[sel][tt > 0]), 1)[0]) if np.all(tt > 0) else float("nan")
    return {"rate": float(slope), "rate_over_kappa": float(slope / kappa) if kappa > 0 else float("nan"),
            "r2": r2, "beta": beta}  # fmt: skip


def t2_rate(times: np.ndarray, t_end: float, bins: int = 10) -> dict[str, list[float]]:
    """T2s per unit time (1/s) in ``bins`` equal intervals of ``[0, t_end]``: ``centre``, ``rate``."""
    edges = np.linspace(0.0, t_end, bins + 1)
    counts, _ = np.histogram(np.asarray(times, dtype=float), edges)
    return {"centre": (0.5 * (edges[1:] + edges[:-1])).tolist(), "rate": (counts / np.diff(edges)).tolist()}


def measure_coarsening(traj: Trajectory, t2: dict[str, np.ndarray], kappa: float) -> dict[str, Any]:
    """Every coarsening measurement of a run, JSON-ready (see the module docstring)."""
    series = coarsening_series(traj)
    last = traj.n_frames - 1
    first = side_distribution(frame_sides(traj, 0)[0][frame_sides(traj, 0)[1]])
    final = side_distribution(frame_sides(traj, last)[0][frame_sides(traj, last)[1]])
    times = np.asarray(t2.get("time", []), dtype=float)
    sides = np.asarray(t2.get("sides", []), dtype=np.int64)
    return {
        "kappa": kappa,
        "series": {k: v.tolist() for k, v in series.items()},
        "growth": growth(series, kappa),
        "sides_first": first,
        "sides_last": final,
        "lewis": lewis(traj, last),
        "aboav_weaire": aboav_weaire(traj, last),
        "t2_count": int(times.size),
        "t2_by_sides": {int(n): int(np.sum(sides == n)) for n in np.unique(sides)},
        "t2_rate": t2_rate(times, float(series["time"][-1])),
    }
