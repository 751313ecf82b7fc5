"""Displacement of vertices about the active site, per cycle, and the potential-flow prediction.

Conventions: positions are converted to y up (``to_y_up``) so that the tangential direction
e_theta is counter-clockwise; the radial and tangential parts of a vertex's displacement in a
cycle are measured from its position at the cycle's first frame, projected on the radial and
tangential unit vectors at that position about the active site. Lengths in the trajectory's
units (m or px).

The potential-flow comparison (SI "Comparison between Foam and an Ideal Potential Flow
Source/Sink"): an expanding circle of radius a(t) in an incompressible irrotational 2-D flow
gives u_r = a a' / r, so r dr/dt = a da/dt and a tracer's pathline is radial with
r(t)^2 = r0^2 + a(t)^2 - a(t0)^2 (exact, no integration needed); the peak displacement is
then ~ (a_max^2 - a_min^2) / (2 r0), the 1/r law.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from analysis.measure.cycles import CycleSpan, trajectory_spans


def to_y_up(xy: np.ndarray, y_axis: str = "up") -> np.ndarray:
    """``xy`` (..., 2) with y pointing up: image coordinates (``y_axis="down"``) get y -> -y.

    Mirroring y reverses the sense of rotation, so CW/CCW and signed areas measured after this
    conversion are those a viewer of the (unflipped) image sees.
    """
    if y_axis not in ("up", "down"):
        raise ValueError(f"y_axis must be 'up' or 'down', got {y_axis!r}")
    out = np.array(xy, dtype=float, copy=True)
    if y_axis == "down":
        out[..., 1] *= -1.0
    return out


def active_center(traj: Any) -> np.ndarray:
    """The active site (2,), y up: ``meta["active_xy"]`` if finite, else the first frame's
    centroid of the active bubbles."""
    y_axis = traj.meta.get("y_axis", "up")
    c = np.asarray(traj.meta.get("active_xy", [np.nan, np.nan]), dtype=float)
    if c.shape == (2,) and np.all(np.isfinite(c)):
        return to_y_up(c, y_axis)
    ids = list(traj.meta.get("active_bubbles", []))
    if not ids:
        raise ValueError("trajectory meta has neither a finite active_xy nor active_bubbles")
    col = np.searchsorted(traj.bubble_ids, ids)
    return to_y_up(np.nanmean(traj.bubble_xy[0, col], axis=0), y_axis)


def polar_parts(u: np.ndarray, ref: np.ndarray, center: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Radial and tangential (CCW positive) parts of displacements ``u`` (..., nv, 2) taken at
    reference positions ``ref`` (nv, 2) about ``center`` (2,)."""
    d = ref - center
    r = np.hypot(d[:, 0], d[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        er = d / r[:, None]
    et = np.stack([-er[:, 1], er[:, 0]], axis=1)
    return np.sum(u * er, axis=-1), np.sum(u * et, axis=-1)


@dataclass
class CycleDisplacement:
    """Per-cycle displacement measures, arrays (n_cycles, nv) unless noted.

    ``cycles (nc,)`` cycle numbers; ``r0`` distance of the vertex from the active site at the
    cycle's first frame; ``peak`` max ``|u|`` over the cycle; ``peak_radial`` max ``u_r``;
    ``peak_tangential`` max ``|u_t|``; ``non_closing`` ``|x_last - x_first|``.
    """

    cycles: np.ndarray
    r0: np.ndarray
    peak: np.ndarray
    peak_radial: np.ndarray
    peak_tangential: np.ndarray
    non_closing: np.ndarray


def cycle_displacements(vertex_xy: np.ndarray, spans: list[CycleSpan], center: np.ndarray) -> CycleDisplacement:
    """Displacement measures of every vertex in every cycle.

    Parameters
    ----------
    vertex_xy : (nt, nv, 2) positions, y up (NaN where absent; a vertex absent in any frame of
        a cycle gets NaN for that cycle).
    spans : cycles as frame ranges (:func:`analysis.measure.cycles.cycle_spans`).
    center : (2,) active site.
    """
    xy = np.asarray(vertex_xy, dtype=float)
    nc, nv = len(spans), xy.shape[1]
    out = {k: np.full((nc, nv), np.nan) for k in ("r0", "peak", "peak_radial", "peak_tangential", "non_closing")}
    for i, s in enumerate(spans):
        p = xy[s.start : s.stop]
        ref = p[0]
        u = p - ref
        ur, ut = polar_parts(u, ref, center)
        ok = np.all(np.isfinite(p), axis=(0, 2))
        out["r0"][i] = np.where(ok, np.hypot(*(ref - center).T), np.nan)
        with np.errstate(invalid="ignore"):
            out["peak"][i] = np.where(ok, np.max(np.hypot(u[..., 0], u[..., 1]), axis=0), np.nan)
            out["peak_radial"][i] = np.where(ok, np.max(ur, axis=0), np.nan)
            out["peak_tangential"][i] = np.where(ok, np.max(np.abs(ut), axis=0), np.nan)
        out["non_closing"][i] = np.where(ok, np.hypot(*(p[-1] - p[0]).T), np.nan)
    return CycleDisplacement(cycles=np.array([s.cycle for s in spans], dtype=np.int64), **out)


def power_law_fit(
    r: np.ndarray, y: np.ndarray, r_min: float | None = None, r_max: float | None = None
) -> tuple[float, float, float]:
    """Least-squares fit of log y = log k + p log r on the finite positive points in
    [r_min, r_max]; returns ``(p, k, stderr_p)``. Raises ``ValueError`` with fewer than 3 points."""
    r = np.ravel(np.asarray(r, dtype=float))
    y = np.ravel(np.asarray(y, dtype=float))
    m = np.isfinite(r) & np.isfinite(y) & (r > 0) & (y > 0)
    if r_min is not None:
        m &= r >= r_min
    if r_max is not None:
        m &= r <= r_max
    if m.sum() < 3:
        raise ValueError(f"power-law fit needs at least 3 positive points, got {int(m.sum())}")
    lx, ly = np.log(r[m]), np.log(y[m])
    a = np.vstack([lx, np.ones_like(lx)]).T
    (p, lk), res, *_ = np.linalg.lstsq(a, ly, rcond=None)
    n = len(lx)
    resid = ly - a @ np.array([p, lk])
    s2 = float(resid @ resid) / max(n - 2, 1)
    sxx = float(np.sum((lx - lx.mean()) ** 2))
    return float(p), float(np.exp(lk)), float(np.sqrt(s2 / sxx)) if sxx > 0 else float("nan")


def ramp_hold(
    t: np.ndarray,
    period: float,
    low: float,
    high: float,
    fractions: tuple[float, float, float, float] = (0.25, 0.25, 0.25, 0.25),
) -> np.ndarray:
    """The ramp-hold drive: linear ramp low -> high, hold, symmetric ramp down, hold; t in s."""
    fr = np.asarray(fractions, dtype=float)
    if fr.shape != (4,) or abs(fr.sum() - 1) > 1e-9 or np.any(fr < 0):
        raise ValueError(f"fractions must be four non-negative numbers summing to 1, got {fractions}")
    u = np.mod(np.asarray(t, dtype=float) / period, 1.0)
    knots = np.r_[0.0, np.cumsum(fr)]
    return np.interp(u, knots, [low, high, high, low, low])


def potential_flow_pathlines(xy0: np.ndarray, center: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Tracer pathlines (nt, n, 2) of points ``xy0`` (n, 2) around a circular source of radius
    ``a`` (nt,) centred at ``center``: radial, with r(t)^2 = r0^2 + a(t)^2 - a[0]^2.

    Points the source would swallow (r^2 < 0 during a contraction) stay at the centre."""
    d = np.asarray(xy0, dtype=float) - center
    r0 = np.hypot(d[:, 0], d[:, 1])
    a = np.asarray(a, dtype=float)
    r2 = r0[None, :] ** 2 + (a**2 - a[0] ** 2)[:, None]
    r = np.sqrt(np.clip(r2, 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(r0 > 0, r / r0, 0.0)
    return center + d[None, :, :] * scale[:, :, None]


def source_radius(traj: Any) -> np.ndarray:
    """Equivalent radius sqrt(A/pi) of the active bubbles' total area per frame."""
    from analysis.measure.cycles import drive_signal

    return np.sqrt(drive_signal(traj) / np.pi)


def trajectory_displacements(traj: Any) -> CycleDisplacement:
    """:func:`cycle_displacements` of a :class:`~foammesh.trajectory.Trajectory` (y up)."""
    xy = to_y_up(traj.vertex_xy, traj.meta.get("y_axis", "up"))
    return cycle_displacements(xy, trajectory_spans(traj), active_center(traj))


# The range of distances over which the displacement power laws are fitted: from two mean
# bubble diameters (inside it the active bubble's own shape dominates) to 70% of the farthest vertex.
FIT_R_MIN_D, FIT_R_MAX_FRACTION = 2.0, 0.7


def fit_range(res: dict[str, Any]) -> tuple[float, float]:
    """Distances (trajectory units) between which the displacement power laws are fitted."""
    r0 = res["disp"].r0
    return FIT_R_MIN_D * res["diameter"], FIT_R_MAX_FRACTION * float(np.nanmax(r0))
