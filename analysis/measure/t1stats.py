"""T1 statistics: per cycle, inflation vs deflation, reversible vs irreversible, vs distance.

A T1 is identified by the two bubbles that lose contact (``lost``) and the two that gain it
(``gained``), so the measure works on simulated and on reconstructed events alike. Within one
cycle, an event that swaps back what an earlier event of the same cycle swapped (its lost pair is
the earlier one's gained pair and vice versa) *undoes* it: both events are **reversible**. Every
other event is **irreversible**: it changes the topology between the cycle's start and end. The
inflation half of a cycle is phases 0-1 (ramp up, hold), the deflation half phases 2-3.
Distances are in mean bubble diameters D = mean sqrt(4 A / pi) of the passive bubbles.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.measure.displacement import active_center, to_y_up


def _key(pair: np.ndarray) -> tuple[int, int]:
    a, b = int(pair[0]), int(pair[1])
    return (a, b) if a <= b else (b, a)


def reversible_mask(t1: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """``(reversible (n,) bool, partner (n,) int)`` for the events in ``t1`` (dict with
    ``time, cycle, lost, gained``): an event undone later in the same cycle and the event that
    undoes it are reversible and each other's partner (-1 for none). Events are matched in time
    order, each undo taking the latest open event it reverses."""
    n = len(t1["time"])
    rev = np.zeros(n, dtype=bool)
    partner = np.full(n, -1, dtype=np.int64)
    order = np.lexsort((np.arange(n), np.asarray(t1["time"]), np.asarray(t1["cycle"])))
    open_: dict[tuple[int, tuple[int, int], tuple[int, int]], list[int]] = {}
    for e in order:
        c = int(t1["cycle"][e])
        lost, gained = _key(t1["lost"][e]), _key(t1["gained"][e])
        stack = open_.get((c, gained, lost))
        if stack:
            o = stack.pop()
            rev[e] = rev[o] = True
            partner[e], partner[o] = o, e
        else:
            open_.setdefault((c, lost, gained), []).append(int(e))
    return rev, partner


def t1_counts_per_cycle(t1: dict[str, np.ndarray], cycles: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """T1 counts per cycle: ``cycles``, ``total``, ``inflation`` (phases 0-1), ``deflation``
    (phases 2-3), ``reversible``, ``irreversible``, ``irreversible_inflation``,
    ``irreversible_deflation`` (events, not pairs); ``cycles`` defaults to those with events."""
    cyc = np.asarray(t1["cycle"], dtype=np.int64)
    ph = np.asarray(t1["phase"])
    rev, _ = reversible_mask(t1)
    if cycles is None:
        cycles = np.unique(cyc[cyc >= 0])
    cycles = np.asarray(cycles, dtype=np.int64)
    infl = (ph == 0) | (ph == 1)
    defl = (ph == 2) | (ph == 3)
    out: dict[str, np.ndarray] = {"cycles": cycles}
    for name, m in (
        ("total", np.ones_like(rev)),
        ("inflation", infl),
        ("deflation", defl),
        ("reversible", rev),
        ("irreversible", ~rev),
        ("irreversible_inflation", ~rev & infl),
        ("irreversible_deflation", ~rev & defl),
    ):
        out[name] = np.array([int(np.sum(m & (cyc == c))) for c in cycles], dtype=np.int64)
    return out


def mean_bubble_diameter(area: np.ndarray, exclude: np.ndarray | None = None) -> float:
    """Mean equivalent diameter sqrt(4 A / pi) of the bubbles with finite positive ``area``
    (nb,), leaving out the indices in ``exclude`` (the active bubbles)."""
    a = np.array(area, dtype=float, copy=True)
    if exclude is not None and len(exclude):
        a[np.asarray(exclude)] = np.nan
    a = a[np.isfinite(a) & (a > 0)]
    if len(a) == 0:
        raise ValueError("no bubble with a finite positive area: cannot compute a mean diameter")
    return float(np.mean(np.sqrt(4 * a / np.pi)))


def t1_distance(xy: np.ndarray, center: np.ndarray, diameter: float) -> np.ndarray:
    """Distance of each event (n, 2) from ``center`` in units of ``diameter``."""
    d = np.asarray(xy, dtype=float).reshape(-1, 2) - center
    return np.hypot(d[:, 0], d[:, 1]) / diameter


def distance_histogram(dist: np.ndarray, bins: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(counts, density)`` of events per distance bin; density = counts / annulus area
    (per diameter², distances in diameters)."""
    counts, _ = np.histogram(dist, bins=bins)
    ann = np.pi * (bins[1:] ** 2 - bins[:-1] ** 2)
    return counts, counts / ann


def region_of_influence(dist: np.ndarray, fraction: float = 0.8) -> float:
    """Radius (same units as ``dist``) within which ``fraction`` of the T1 events lie; NaN if none."""
    if not 0 < fraction <= 1:
        raise ValueError(f"fraction must be in (0, 1], got {fraction}")
    d = np.asarray(dist, dtype=float)
    d = d[np.isfinite(d)]
    return float(np.quantile(d, fraction)) if len(d) else float("nan")


def trajectory_t1_stats(traj: Any, n_cycles: int | None = None, fraction: float = 0.8) -> dict[str, Any]:
    """T1 statistics of a :class:`~foammesh.trajectory.Trajectory`: the per-cycle counts, each
    event's distance in mean diameters (``distance``), its ``reversible`` flag, the mean diameter
    ``diameter`` (trajectory units, first frame) and ``region_of_influence`` (diameters)."""
    from analysis.measure.cycles import label_trajectory

    cyc, _ = label_trajectory(traj)
    cycles = np.unique(cyc[cyc >= 0]) if n_cycles is None else np.arange(n_cycles)
    act = np.searchsorted(traj.bubble_ids, list(traj.meta.get("active_bubbles", [])))
    diam = mean_bubble_diameter(traj.bubble_area[0], act)
    t1 = traj.t1
    xy = to_y_up(np.asarray(t1["xy"], dtype=float).reshape(-1, 2), traj.meta.get("y_axis", "up"))
    dist = t1_distance(xy, active_center(traj), diam)
    rev, _ = reversible_mask(t1)
    return {
        "counts": t1_counts_per_cycle(t1, cycles),
        "distance": dist,
        "reversible": rev,
        "diameter": diam,
        "region_of_influence": region_of_influence(dist, fraction) if len(dist) else float("nan"),
    }
