"""Mean squared displacement of bubble centroids, sampled stroboscopically, drift corrected.

Positions are taken at the first frame of each cycle (the stroboscopic samples), the mean
displacement of the tracked bubbles at each sample (the background drift, SI) is subtracted,
and ``MSD(k) = < |x_i(c + k) - x_i(c)|^2 >`` over bubbles i and time origins c; lag k in cycles,
MSD in length². Radial bins group bubbles by their initial distance from the active site.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.measure.cycles import label_trajectory, strobe_frames
from analysis.measure.displacement import active_center, to_y_up


def drift_correct(xy: np.ndarray, select: np.ndarray | None = None) -> np.ndarray:
    """Positions (ns, nb, 2) minus the cumulative mean displacement of the bubbles in ``select``
    (bool (nb,), default all finite), so their mean displacement from sample 0 is zero."""
    p = np.asarray(xy, dtype=float)
    sel = np.ones(p.shape[1], dtype=bool) if select is None else np.asarray(select, dtype=bool)
    sel = sel & np.all(np.isfinite(p), axis=(0, 2))
    if not sel.any():
        raise ValueError("drift correction: no bubble is tracked in every sample")
    drift = np.mean(p[:, sel] - p[0, sel], axis=1)
    return p - drift[:, None, :]


def msd(xy: np.ndarray, max_lag: int | None = None) -> np.ndarray:
    """MSD(k) for k = 0..max_lag of positions (ns, nb, 2), averaged over bubbles and all time
    origins (NaN-aware: a bubble missing at either end of a pair is skipped)."""
    p = np.asarray(xy, dtype=float)
    ns = p.shape[0]
    max_lag = ns - 1 if max_lag is None else min(max_lag, ns - 1)
    out = np.zeros(max_lag + 1)
    for k in range(1, max_lag + 1):
        d2 = np.sum((p[k:] - p[:-k]) ** 2, axis=-1)
        out[k] = np.nanmean(d2) if np.isfinite(d2).any() else np.nan
    return out


def radial_msd(
    xy: np.ndarray, center: np.ndarray, bins: np.ndarray, max_lag: int | None = None, select: np.ndarray | None = None
) -> np.ndarray:
    """Drift-corrected MSD per radial bin: (n_bins, max_lag + 1); bubbles binned by their distance
    from ``center`` at sample 0; NaN rows for empty bins."""
    p = drift_correct(xy, select)
    keep = np.ones(p.shape[1], dtype=bool) if select is None else np.asarray(select, dtype=bool)
    r = np.hypot(*(p[0] - center).T)
    idx = np.digitize(r, bins) - 1
    ml = p.shape[0] - 1 if max_lag is None else min(max_lag, p.shape[0] - 1)
    out = np.full((len(bins) - 1, ml + 1), np.nan)
    for j in range(len(bins) - 1):
        sel = (idx == j) & keep
        if sel.any():
            out[j] = msd(p[:, sel], ml)
    return out


def trajectory_msd(traj: Any, bins: np.ndarray | None = None, n_bins: int = 4) -> dict[str, np.ndarray]:
    """Stroboscopic drift-corrected MSD of a :class:`~foammesh.trajectory.Trajectory`'s bubble
    centroids (active bubbles excluded): ``lag`` (cycles), ``msd`` (all), ``bins`` (distance edges,
    trajectory units) and ``radial`` (n_bins, n_lags)."""
    cyc, _ = label_trajectory(traj)
    idx = strobe_frames(cyc)
    xy = to_y_up(traj.bubble_xy[idx], traj.meta.get("y_axis", "up"))
    sel = np.all(np.isfinite(xy), axis=(0, 2))
    act = np.searchsorted(traj.bubble_ids, list(traj.meta.get("active_bubbles", [])))
    sel[act] = False
    c = active_center(traj)
    if bins is None:
        r = np.hypot(*(xy[0, sel] - c).T)
        bins = np.linspace(0.0, float(r.max()) * (1 + 1e-9), n_bins + 1)
    p = drift_correct(xy, sel)
    return {
        "lag": np.arange(len(idx)),
        "msd": msd(p[:, sel]),
        "bins": bins,
        "radial": radial_msd(xy, c, bins, select=sel),
    }
