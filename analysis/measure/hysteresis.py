"""Hysteresis of vertex paths in a cycle: signed enclosed area, 1/aspect ratio, path classes.

Conventions (positions y up, see :func:`analysis.measure.displacement.to_y_up`): the signed area of a
path is the shoelace area of the polygon through its samples, closed by the chord from its last
point back to its first; it is positive for a counter-clockwise loop. The aspect ratio comes from
the covariance of the path's points about their mean: 1/AR = sqrt(lambda_min / lambda_max), which
is b/a for an ellipse of semi-axes a >= b sampled uniformly in its parameter, and 0 for a straight
back-and-forth path. Areas in units², 1/AR dimensionless.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.measure.cycles import CycleSpan, trajectory_spans
from analysis.measure.displacement import to_y_up

STRAIGHT, LOOP, NON_CLOSING = 0, 1, 2
PATH_CLASSES = {STRAIGHT: "straight", LOOP: "loop", NON_CLOSING: "non-closing"}


def signed_area(path: np.ndarray) -> np.ndarray:
    """Shoelace area of ``path`` (n, ..., 2) closed back to its first point; CCW > 0.

    Leading axis is time; any middle axes (e.g. vertices) are kept: returns shape ``path.shape[1:-1]``."""
    p = np.asarray(path, dtype=float)
    x, y = p[..., 0], p[..., 1]
    x1, y1 = np.roll(x, -1, axis=0), np.roll(y, -1, axis=0)
    return 0.5 * np.sum(x * y1 - x1 * y, axis=0)


def inverse_aspect_ratio(path: np.ndarray) -> np.ndarray:
    """1/AR = sqrt(lambda_min/lambda_max) of the covariance of the path's points (n, ..., 2);
    0 for a straight path, 1 for a circle, NaN for a path that does not move."""
    p = np.asarray(path, dtype=float)
    d = p - p.mean(axis=0)
    sxx = np.mean(d[..., 0] ** 2, axis=0)
    syy = np.mean(d[..., 1] ** 2, axis=0)
    sxy = np.mean(d[..., 0] * d[..., 1], axis=0)
    tr, det = sxx + syy, sxx * syy - sxy**2
    disc = np.sqrt(np.clip(tr**2 / 4 - det, 0.0, None))
    lmax, lmin = tr / 2 + disc, np.clip(tr / 2 - disc, 0.0, None)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(lmax > 0, np.sqrt(lmin / lmax), np.nan)


def path_extent(path: np.ndarray) -> np.ndarray:
    """Largest distance of a path's points (n, ..., 2) from its first point."""
    p = np.asarray(path, dtype=float)
    return np.max(np.linalg.norm(p - p[0], axis=-1), axis=0)


def classify_paths(
    path: np.ndarray, *, close_tol: float = 0.3, loop_tol: float = 0.15, min_extent: float = 0.0
) -> np.ndarray:
    """Path class of each path (n, ..., 2): NON_CLOSING (2) if the end is farther than
    ``close_tol`` x extent from the start, else LOOP (1) if 1/AR > ``loop_tol``, else STRAIGHT (0).
    Paths with extent <= ``min_extent`` (not moving) are -1."""
    ext = path_extent(path)
    p = np.asarray(path, dtype=float)
    gap = np.linalg.norm(p[-1] - p[0], axis=-1)
    iar = inverse_aspect_ratio(path)
    cls = np.where(gap > close_tol * ext, NON_CLOSING, np.where(iar > loop_tol, LOOP, STRAIGHT))
    return np.where((ext > min_extent) & np.isfinite(iar), cls, -1).astype(np.int8)


def cycle_hysteresis(vertex_xy: np.ndarray, spans: list[CycleSpan], **class_kw: float) -> dict[str, np.ndarray]:
    """Signed area, 1/AR and path class of every vertex (columns) in every cycle (rows).

    ``vertex_xy`` (nt, nv, 2), y up. Returns ``cycles (nc,)``, ``area``, ``inv_ar`` (float, NaN
    where the vertex is missing in the cycle) and ``path_class`` (int8, -1 missing) of shape (nc, nv).
    """
    xy = np.asarray(vertex_xy, dtype=float)
    nc, nv = len(spans), xy.shape[1]
    area, iar = np.full((nc, nv), np.nan), np.full((nc, nv), np.nan)
    cls = np.full((nc, nv), -1, dtype=np.int8)
    for i, s in enumerate(spans):
        p = xy[s.start : s.stop]
        ok = np.all(np.isfinite(p), axis=(0, 2))
        if not ok.any() or len(p) < 3:
            continue
        q = p[:, ok]
        area[i, ok] = signed_area(q)
        iar[i, ok] = inverse_aspect_ratio(q)
        cls[i, ok] = classify_paths(q, **class_kw)
    return {"cycles": np.array([s.cycle for s in spans]), "area": area, "inv_ar": iar, "path_class": cls}


def trajectory_hysteresis(traj: Any, **class_kw: float) -> dict[str, np.ndarray]:
    """:func:`cycle_hysteresis` of a :class:`~foammesh.trajectory.Trajectory` (converted to y up)."""
    return cycle_hysteresis(to_y_up(traj.vertex_xy, traj.meta.get("y_axis", "up")), trajectory_spans(traj), **class_kw)
