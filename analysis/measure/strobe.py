"""Stroboscopic forward time-average of frames (the paper's Fig. 1d, in the manner of FlowTrace).

The stroboscopic samples are the first frame of each cycle; the forward average of window w at
sample k is the mean (or max / min) of samples k .. k + w - 1, so slow cycle-to-cycle drift
appears as streaks. Frames are images (ns, H, W) or (ns, H, W, C): experiment frames as loaded
(:func:`frames_strobe` reads only the photographs a window needs), or simulation frames rendered
by :func:`rasterize_points` (:func:`trajectory_strobe`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from analysis.measure.cycles import cycle_spans, label_trajectory, strobe_frames


def forward_average(frames: np.ndarray, window: int, mode: str = "mean") -> np.ndarray:
    """Forward time-average of ``frames`` (ns, ...) over ``window`` samples: (ns - window + 1, ...).

    ``mode`` is "mean", "max" (bright features on dark) or "min" (dark films on a bright
    background, as in the photographs)."""
    f = np.asarray(frames, dtype=float)
    if not 1 <= window <= f.shape[0]:
        raise ValueError(f"window must be between 1 and the {f.shape[0]} frames, got {window}")
    if mode == "mean":
        c = np.cumsum(np.concatenate([np.zeros((1,) + f.shape[1:]), f]), axis=0)
        return (c[window:] - c[:-window]) / window
    if mode not in ("max", "min"):
        raise ValueError(f"mode must be 'mean', 'max' or 'min', got {mode!r}")
    red = np.maximum if mode == "max" else np.minimum
    out = f[: f.shape[0] - window + 1].copy()
    for j in range(1, window):
        out = red(out, f[j : j + out.shape[0]])
    return out


def rasterize_points(
    xy: np.ndarray, extent: tuple[float, float, float, float], shape: tuple[int, int] = (256, 256)
) -> np.ndarray:
    """An image (H, W) counting the points ``xy`` (n, 2) in each pixel of ``extent``
    (xmin, xmax, ymin, ymax), row 0 at the top (ymax), so it displays the right way up."""
    p = np.asarray(xy, dtype=float)
    p = p[np.all(np.isfinite(p), axis=1)]
    h, _, _ = np.histogram2d(p[:, 1], p[:, 0], bins=shape, range=[[extent[2], extent[3]], [extent[0], extent[1]]])
    return h[::-1]


def trajectory_strobe(traj: Any, window: int = 3, shape: tuple[int, int] = (256, 256)) -> np.ndarray:
    """Forward "max" average of the stroboscopic vertex images of a trajectory (rendered frames):
    (n_samples - window + 1, H, W); the window is shortened to the number of samples if needed.
    Image rows follow ``meta["y_axis"]``: for y up, row 0 is the top."""
    cyc, _ = label_trajectory(traj)
    idx = strobe_frames(cyc)
    xy = traj.vertex_xy[idx]
    fin = xy[np.isfinite(xy[..., 0])]
    ext = (float(fin[:, 0].min()), float(fin[:, 0].max()), float(fin[:, 1].min()), float(fin[:, 1].max()))
    frames = np.stack([rasterize_points(p, ext, shape) for p in xy])
    if traj.meta.get("y_axis", "up") == "down":
        frames = frames[:, ::-1]
    return forward_average(np.minimum(frames, 1.0), min(window, len(idx)), mode="max")


#: The paper's Fig. 1d: a forward average of the first frame of 5 successive cycles.
FRAMES_WINDOW = 5


@dataclass(frozen=True)
class StrobeWindow:
    """One forward-average window of experiment frames: the trajectory frames averaged
    (``frames``, the first frame of successive cycles), the cycle each of them starts
    (``cycles``; the closing sample, the foam after the last cycle, counts as one past it) and the
    averaged image (H, W)."""

    frames: np.ndarray
    cycles: np.ndarray
    image: np.ndarray


def frames_strobe(
    refs: Sequence[Any],
    cycle: np.ndarray,
    window: int = FRAMES_WINDOW,
    mode: str = "mean",
    starts: Sequence[int] = (0, -1),
) -> list[StrobeWindow]:
    """Stroboscopic forward averages of the experiment's own frames.

    ``refs`` are the source frames (:class:`~analysis.reconstruction.frames.FrameRef` or paths), one per
    trajectory frame, and ``cycle`` the cycle label per frame (:func:`analysis.measure.cycles.label_trajectory`).
    The samples are :func:`~analysis.measure.cycles.strobe_frames` (the first frame of each cycle, and the
    last frame of the last cycle); the window is shortened to the number of samples if needed.
    ``starts`` picks the windows (sample index of the window's first sample, negative from the
    end; default the first and the last window, a repeated window is given once); only their
    frames are read. Images are grey in [0, 1]; a frame that cannot be read, or whose size differs
    from the first one read, raises :class:`~analysis.reconstruction.frames.FrameError` naming its file.
    """
    from analysis.reconstruction.frames import FrameError, read_frame

    cyc = np.asarray(cycle)
    if len(refs) != len(cyc):
        raise FrameError(f"{len(refs)} source frames for a trajectory of {len(cyc)} frames")
    spans = cycle_spans(cyc)
    if not spans:
        raise ValueError("no cycle: no stroboscopic samples")
    idx = strobe_frames(cyc)
    # a sample that starts no cycle is the closing one: the foam after the last cycle
    cycle_of = {s.start: s.cycle for s in spans}
    w = min(window, len(idx))
    n_win = len(idx) - w + 1
    bad = [s for s in starts if not -n_win <= s < n_win]
    if bad:
        raise ValueError(f"window starts {bad} out of range for {n_win} windows")
    first = sorted({s % n_win for s in starts})
    cache: dict[int, np.ndarray] = {}
    shape: tuple[int, ...] | None = None
    out = []
    for s in first:
        sel = idx[s : s + w]
        for k in sel:
            if int(k) not in cache:
                img = read_frame(refs[k])
                if shape is None:
                    shape = img.shape
                elif img.shape != shape:
                    name = getattr(refs[k], "path", refs[k])
                    raise FrameError(f"{name}: frame size {img.shape} differs from {shape} of the other frames")
                cache[int(k)] = img
        img = forward_average(np.stack([cache[int(k)] for k in sel]), w, mode)[0]
        cycles = np.array([cycle_of.get(int(k), spans[-1].cycle + 1) for k in sel], dtype=np.int64)
        out.append(StrobeWindow(sel.copy(), cycles, img))
    return out
