"""Cycles and phases of a driven run, from the recorded labels, the period or the drive itself.

A cycle of the paper's protocol is: ramp up (inflation, phase 0), hold inflated (1), symmetric
ramp down (deflation, 2), hold deflated (3). Frames are grouped into cycles by an integer label
per frame; the *first frame* of a cycle is the foam before that cycle's inflation, its *last frame*
the foam after the deflation hold (the paper's non-closing distance compares the two).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

INFLATION, HOLD_INFLATED, DEFLATION, HOLD_DEFLATED, UNKNOWN = 0, 1, 2, 3, -1


@dataclass(frozen=True)
class CycleSpan:
    """Frames ``start:stop`` (stop exclusive) of cycle number ``cycle``."""

    cycle: int
    start: int
    stop: int

    @property
    def frames(self) -> np.ndarray:
        """Frame indices of the cycle."""
        return np.arange(self.start, self.stop)


def cycles_from_period(time: np.ndarray, period: float, t0: float = 0.0) -> np.ndarray:
    """Cycle number ``floor((t - t0) / period)`` of every frame (int64, -1 before ``t0``).

    Parameters
    ----------
    time : (nt,) array, s.
    period : float, s, > 0.
    t0 : float, s, the start of cycle 0.
    """
    if not period > 0:
        raise ValueError(f"period must be > 0 s, got {period}")
    c = np.floor((np.asarray(time, dtype=float) - t0) / period + 1e-9).astype(np.int64)
    return np.where(c < 0, -1, c)


def phases_from_period(
    time: np.ndarray,
    period: float,
    fractions: tuple[float, float, float, float] = (0.25, 0.25, 0.25, 0.25),
    t0: float = 0.0,
) -> np.ndarray:
    """Phase (0 inflation, 1 hold, 2 deflation, 3 hold) of every frame for a ramp-hold protocol.

    ``fractions`` are the durations of the four phases as fractions of the period (they must sum
    to 1); frames before ``t0`` get -1.
    """
    fr = np.asarray(fractions, dtype=float)
    if fr.shape != (4,) or np.any(fr < 0) or abs(fr.sum() - 1) > 1e-9:
        raise ValueError(f"fractions must be four non-negative numbers summing to 1, got {fractions}")
    s = (np.asarray(time, dtype=float) - t0) / period
    u = s - np.floor(s + 1e-9)
    edges = np.cumsum(fr)[:-1]
    ph = np.searchsorted(edges, u + 1e-9, side="right").astype(np.int8)
    return np.where(s < -1e-9, np.int8(UNKNOWN), ph).astype(np.int8)


def phases_from_drive(signal: np.ndarray, rel_tol: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """Cycles and phases from the drive signal (e.g. the active bubble's area per frame).

    A frame is inflating (0) when the signal rises from it to the next frame by more than
    ``rel_tol`` times the signal's range, deflating (2) when it falls by as much, and holding
    otherwise: hold after inflation (1) if the last ramp was up, after deflation (3) if down.
    A new cycle starts at each frame where an inflation begins; frames before the first
    inflation are cycle -1 with phase 3 (the foam at rest). Returns ``(cycle, phase)``.
    """
    s = np.asarray(signal, dtype=float)
    if s.ndim != 1 or len(s) < 2:
        raise ValueError(f"drive signal must be 1-D with at least 2 frames, got shape {s.shape}")
    if not np.all(np.isfinite(s)):
        raise ValueError(f"drive signal has non-finite values at frames {np.flatnonzero(~np.isfinite(s))[:5]}")
    tol = rel_tol * max(float(np.ptp(s)), 1e-300)
    d = np.diff(s)
    step = np.where(d > tol, 1, np.where(d < -tol, -1, 0))
    step = np.r_[step, 0]
    phase = np.empty(len(s), dtype=np.int8)
    cycle = np.empty(len(s), dtype=np.int64)
    last, c = -1, -1
    for k in range(len(s)):
        if step[k] > 0:
            if last != 1:
                c += 1
            last, phase[k] = 1, INFLATION
        elif step[k] < 0:
            last, phase[k] = -1, DEFLATION
        else:
            phase[k] = HOLD_INFLATED if last == 1 else HOLD_DEFLATED
        cycle[k] = c
    return cycle, phase


def cycle_spans(cycle: np.ndarray, *, include_unknown: bool = False) -> list[CycleSpan]:
    """Contiguous runs of equal cycle label, in order (label -1 left out unless asked)."""
    c = np.asarray(cycle)
    if len(c) == 0:
        return []
    cut = np.flatnonzero(np.diff(c) != 0) + 1
    starts = np.r_[0, cut]
    stops = np.r_[cut, len(c)]
    return [
        CycleSpan(int(c[a]), int(a), int(b)) for a, b in zip(starts, stops, strict=True) if include_unknown or c[a] >= 0
    ]


def strobe_frames(cycle: np.ndarray, *, closing: bool = True) -> np.ndarray:
    """Stroboscopic frame indices: the first frame of each cycle (and, if ``closing``, the last
    frame of the last cycle, so the final state after the last deflation is included)."""
    spans = cycle_spans(cycle)
    idx = [s.start for s in spans]
    if closing and spans:
        idx.append(spans[-1].stop - 1)
    return np.asarray(sorted(set(idx)), dtype=np.int64)


def drive_signal(traj: Any) -> np.ndarray:
    """Total area of the active bubbles per frame (``meta["active_bubbles"]``), mesh units²."""
    ids = list(traj.meta.get("active_bubbles", []))
    if not ids:
        raise ValueError("trajectory meta has no active_bubbles: cannot read the drive")
    col = np.searchsorted(traj.bubble_ids, ids)
    if np.any(col >= len(traj.bubble_ids)) or np.any(traj.bubble_ids[np.minimum(col, len(traj.bubble_ids) - 1)] != ids):
        raise ValueError(f"active bubbles {ids} are not all in the trajectory's bubble ids")
    return np.nansum(traj.bubble_area[:, col], axis=1)


def label_trajectory(traj: Any) -> tuple[np.ndarray, np.ndarray]:
    """Cycle and phase per frame of a :class:`~foammesh.trajectory.Trajectory`.

    Uses the recorded labels when every frame has them; otherwise the drive signal (the
    active bubbles' area) if there are active bubbles, else the period in ``meta``.
    """
    cyc, ph = np.asarray(traj.cycle), np.asarray(traj.phase)
    if len(cyc) and np.all(cyc >= 0) and np.all(ph >= 0):
        return cyc.astype(np.int64), ph.astype(np.int8)
    if traj.meta.get("active_bubbles"):
        return phases_from_drive(drive_signal(traj))
    period = float(traj.meta.get("period") or 0.0)
    if period > 0:
        return cycles_from_period(traj.time, period, traj.time[0]), phases_from_period(
            traj.time, period, t0=traj.time[0]
        )
    raise ValueError("trajectory has no cycle labels, no active bubbles and no period: cannot split it into cycles")


def complete_spans(spans: list[CycleSpan], min_fraction: float = 0.5) -> list[CycleSpan]:
    """The spans with at least ``min_fraction`` of the median span's frames: drops a partial
    cycle, e.g. the single frame a recorder writes at the very end of the last cycle."""
    if not spans:
        return []
    n = np.median([s.stop - s.start for s in spans])
    return [s for s in spans if s.stop - s.start >= min_fraction * n]


def trajectory_spans(traj: Any) -> list[CycleSpan]:
    """The complete cycles of a :class:`~foammesh.trajectory.Trajectory` (see :func:`complete_spans`)."""
    cyc, _ = label_trajectory(traj)
    return complete_spans(cycle_spans(cyc))
