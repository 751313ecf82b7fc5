"""T1 statistics: per cycle, inflation vs deflation, reversible vs irreversible, vs distance.

Reversible (undone within the cycle) and irreversible events are told apart by
:func:`foammesh.t1pairs.reversible_mask` (re-exported here), on the bubbles that lose and gain
contact, so the measure works on simulated and on reconstructed events alike. The inflation
half of a cycle is phases 0-1 (ramp up, hold), the deflation half phases 2-3.
Distances are in mean bubble diameters D = mean sqrt(4 A / pi) of the passive bubbles.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.measure.displacement import active_center, to_y_up
from foammesh.t1pairs import reversible_mask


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


def event_paths(
    xy: np.ndarray,
    spans: list[Any],
    t1: dict[str, Any],
    reversible: np.ndarray,
    kind: bool,
    n_near: int = 6,
    last_cycle: bool = False,
) -> dict[str, Any] | None:
    """Vertex paths around the first reversible (``kind`` True) or irreversible T1 of a trajectory.

    The paths of the ``n_near`` vertices nearest the event at the start of its cycle (the paper's
    Fig. 4e-f: square-like loops next to a reversible T1, open L-shaped paths next to an
    irreversible one), over that cycle.

    Parameters
    ----------
    xy : numpy.ndarray
        Vertex positions (nt, nv, 2), y up, in the events' units.
    spans : list of CycleSpan
        The complete cycles (frames of each).
    t1 : dict
        The events (``time, cycle, xy`` with ``xy`` y up).
    reversible : numpy.ndarray
        Each event's flag, from :func:`reversible_mask`.
    kind : bool
        Which class of event.
    n_near : int
        Vertices to follow.
    last_cycle : bool
        Take the first such event of the last cycle that has one (for reversible T1s: the
        steady state, after the first cycles' irreversible adaptation) instead of the first.

    Returns
    -------
    dict or None
        None without such an event in a complete cycle; else ``event`` (index), ``cycle``,
        ``vertices`` (n_near,), ``paths`` (frames, n_near, 2), ``inverse_aspect_ratio``
        (n_near,) of each path (1 for an isotropic loop such as a square, 0 for a straight
        back-and-forth path) and ``closure`` (n_near,): the distance from the path's end to its
        start over its largest excursion (0 for a closed loop, ~1 for an L that does not come back).
    """
    from analysis.measure.hysteresis import inverse_aspect_ratio, path_extent

    by_cycle = {s.cycle: s for s in spans}
    cyc = np.asarray(t1["cycle"], dtype=np.int64)
    cand = [int(e) for e in np.flatnonzero(np.asarray(reversible, dtype=bool) == kind) if int(cyc[e]) in by_cycle]
    if not cand:
        return None
    if last_cycle:
        last = max(int(cyc[k]) for k in cand)
        cand = [k for k in cand if int(cyc[k]) == last]
    e = min(cand, key=lambda k: float(t1["time"][k]))
    s = by_cycle[int(cyc[e])]
    p = np.asarray(xy[s.start : s.stop], dtype=float)
    at = np.asarray(t1["xy"][e], dtype=float)
    d = np.hypot(*(p[0] - at).T)
    d[~np.all(np.isfinite(p), axis=(0, 2))] = np.inf
    near = np.argsort(d)[: min(n_near, int(np.isfinite(d).sum()))]
    q = p[:, near]
    ext = path_extent(q)
    with np.errstate(invalid="ignore", divide="ignore"):
        closure = np.linalg.norm(q[-1] - q[0], axis=-1) / ext
    return {"event": e, "cycle": int(s.cycle), "vertices": near, "paths": q,
            "inverse_aspect_ratio": inverse_aspect_ratio(q), "closure": closure}  # fmt: skip
