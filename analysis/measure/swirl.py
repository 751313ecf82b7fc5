"""Swirl: clockwise / counter-clockwise sense of each vertex's path per cycle, by lock-in.

The SI's lock-in amplifier: write a vertex's position as z = x + i y (y UP; image data with
``meta["y_axis"] == "down"`` is mirrored first, since mirroring swaps CW and CCW), remove its
mean over the cycle and project it on the two references over one period T, omega = 2 pi / T:

    A = integral z e^{+i omega t} dt   (z / P_CW with P_CW = e^{-i omega t})
    B = integral z e^{-i omega t} dt   (z / P_CCW)

``|A|`` is the amplitude of the clockwise first harmonic, ``|B|`` of the counter-clockwise one. The
swirl is **+1 = CW when** ``|A| > |B|`` and **-1 = CCW when** ``|B| > |A|`` (the paper's
``|C| = |A/B| > 1``; the sign or phase of C itself carries no direction), 0 when undecided. The
first-harmonic path is an ellipse of signed area ``pi (|B|^2 - |A|^2) / T^2`` (CCW > 0, as
:func:`analysis.measure.hysteresis.signed_area`),
so swirl = -sign(area) for a loop. Sign convention of the maps: CW = +1, CCW = -1 (the paper's).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from analysis.measure.cycles import CycleSpan, trajectory_spans
from analysis.measure.displacement import to_y_up

CW, CCW, UNDECIDED = 1, -1, 0


def _weights(t: np.ndarray, period: float | None) -> tuple[np.ndarray, float]:
    t = np.asarray(t, dtype=float)
    if len(t) < 3:
        raise ValueError(f"lock-in needs at least 3 samples in a cycle, got {len(t)}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError("lock-in: times must increase strictly within a cycle")
    if period is None or not period > 0 or t[-1] - t[0] >= period:
        # no period, or frames at both ends of the cycle: the cycle is the span plus one step
        period = float(t[-1] - t[0] + np.median(dt))
    return np.r_[dt, period - (t[-1] - t[0])], float(period)


def lock_in(t: np.ndarray, xy: np.ndarray, period: float | None = None) -> tuple[np.ndarray, np.ndarray, float]:
    """Lock-in projections ``(A, B, T)`` of paths ``xy`` (n, ..., 2), y up, sampled at ``t`` (n,) s.

    The frames cover one cycle [t0, t0 + T) (rectangle rule, each sample weighted by the time to
    the next one); ``period`` T defaults to (and, if the frames span it or more, is replaced by)
    the span plus one median step. A and B are complex,
    units length x s; shapes ``xy.shape[1:-1]``.
    """
    w, period = _weights(t, period)
    p = np.asarray(xy, dtype=float)
    z = p[..., 0] + 1j * p[..., 1]
    wz = w.reshape((-1,) + (1,) * (z.ndim - 1))
    z = z - np.sum(wz * z, axis=0) / period
    tau = np.asarray(t, dtype=float) - t[0]
    ph = np.exp(1j * 2 * np.pi * tau / period).reshape(wz.shape)
    a = np.sum(wz * z * ph, axis=0)
    b = np.sum(wz * z * np.conj(ph), axis=0)
    return a, b, period


def swirl_sign(a: np.ndarray, b: np.ndarray, rel_tol: float = 0.0) -> np.ndarray:
    """+1 (CW) where ``|A| > |B|``, -1 (CCW) where ``|B| > |A|``, 0 where
    ``||A| - |B|| <= rel_tol (|A| + |B|)`` or not finite."""
    ma, mb = np.abs(a), np.abs(b)
    s = np.where(ma > mb, CW, CCW)
    with np.errstate(invalid="ignore"):
        und = ~(np.abs(ma - mb) > rel_tol * (ma + mb)) | ~np.isfinite(ma) | ~np.isfinite(mb)
    return np.where(und, UNDECIDED, s).astype(np.int8)


def harmonic_area(a: np.ndarray, b: np.ndarray, period: float) -> np.ndarray:
    """Signed area ``pi (|B|^2 - |A|^2) / T^2`` of the first-harmonic ellipse (CCW > 0), length²."""
    return np.pi * (np.abs(b) ** 2 - np.abs(a) ** 2) / period**2


def cycle_swirl(
    time: np.ndarray, vertex_xy: np.ndarray, spans: list[CycleSpan], period: float | None = None, rel_tol: float = 0.0
) -> dict[str, np.ndarray]:
    """Swirl (nc, nv) int8 and first-harmonic area (nc, nv) of every vertex in every cycle.

    ``vertex_xy`` (nt, nv, 2) y up; a vertex missing in a cycle gets swirl 0, area NaN."""
    xy = np.asarray(vertex_xy, dtype=float)
    nc, nv = len(spans), xy.shape[1]
    sw = np.zeros((nc, nv), dtype=np.int8)
    area = np.full((nc, nv), np.nan)
    for i, s in enumerate(spans):
        p = xy[s.start : s.stop]
        if len(p) < 3:
            continue
        ok = np.all(np.isfinite(p), axis=(0, 2))
        a, b, T = lock_in(time[s.start : s.stop], p[:, ok], period)
        sw[i, ok] = swirl_sign(a, b, rel_tol)
        area[i, ok] = harmonic_area(a, b, T)
    return {"cycles": np.array([s.cycle for s in spans]), "swirl": sw, "area": area}


def swirl_flips(swirl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flips between consecutive cycles: ``(counts (nc-1,), mask (nc-1, nv))``; a flip is a vertex
    decided in both cycles with opposite signs. ``counts[k]`` compares cycle k+1 with cycle k."""
    s = np.asarray(swirl)
    mask = (s[1:] * s[:-1]) < 0
    return mask.sum(axis=1), mask


def flips_by_distance(mask: np.ndarray, decided: np.ndarray, r: np.ndarray, bins: np.ndarray) -> np.ndarray:
    """Fraction of vertices that flipped, per cycle transition (rows) and distance bin (columns).

    ``mask`` (nc-1, nv) flips, ``decided`` (nc-1, nv) vertices decided in both cycles, ``r`` (nv,)
    distance to the active site, ``bins`` edges. NaN for empty bins."""
    idx = np.digitize(r, bins) - 1
    nb = len(bins) - 1
    out = np.full((mask.shape[0], nb), np.nan)
    for j in range(nb):
        sel = idx == j
        n = decided[:, sel].sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            out[:, j] = np.where(n > 0, mask[:, sel].sum(axis=1) / n, np.nan)
    return out


def sign_correlation(xy: np.ndarray, s: np.ndarray, bins: np.ndarray) -> np.ndarray:
    """Correlation of the swirl sign vs separation: C(d) = (<s_i s_j>_d - m^2) / (1 - m^2), m the mean
    sign, over pairs of decided vertices (s != 0) at positions ``xy`` (nv, 2) with separation in each
    bin of ``bins`` (edges, length units). 1 = same sign, 0 = uncorrelated; NaN for empty bins."""
    keep = (s != 0) & np.all(np.isfinite(xy), axis=1)
    p, v = np.asarray(xy, dtype=float)[keep], np.asarray(s, dtype=float)[keep]
    out = np.full(len(bins) - 1, np.nan)
    if len(v) < 2:
        return out
    m = v.mean()
    pairs = cKDTree(p).query_pairs(float(bins[-1]), output_type="ndarray")
    if len(pairs) == 0 or 1 - m * m <= 0:
        return out
    d = np.hypot(*(p[pairs[:, 0]] - p[pairs[:, 1]]).T)
    prod = v[pairs[:, 0]] * v[pairs[:, 1]]
    idx = np.digitize(d, bins) - 1
    ok = (idx >= 0) & (idx < len(out))
    cnt = np.bincount(idx[ok], minlength=len(out))
    tot = np.bincount(idx[ok], weights=prod[ok], minlength=len(out))
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(cnt > 0, (tot / cnt - m * m) / (1 - m * m), np.nan)
    return out


def correlation_length(centers: np.ndarray, c: np.ndarray, level: float = np.exp(-1)) -> float:
    """First separation at which the correlation ``c`` (at bin ``centers``) falls below ``level``
    (1/e by default), linearly interpolated; NaN if it never does (or starts below it)."""
    c = np.asarray(c, dtype=float)
    ok = np.isfinite(c)
    x, y = np.asarray(centers, dtype=float)[ok], c[ok]
    if len(y) == 0 or y[0] < level:
        return float("nan")
    below = np.flatnonzero(y < level)
    if len(below) == 0:
        return float("nan")
    k = below[0]
    return float(x[k - 1] + (level - y[k - 1]) * (x[k] - x[k - 1]) / (y[k] - y[k - 1]))


def trajectory_swirl(traj: Any, rel_tol: float = 0.0) -> dict[str, np.ndarray]:
    """:func:`cycle_swirl` of a :class:`~foammesh.trajectory.Trajectory`, y converted to up."""
    period = float(traj.meta.get("period") or 0.0) or None
    xy = to_y_up(traj.vertex_xy, traj.meta.get("y_axis", "up"))
    return cycle_swirl(np.asarray(traj.time, dtype=float), xy, trajectory_spans(traj), period, rel_tol)
