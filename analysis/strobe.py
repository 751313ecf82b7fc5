"""Stroboscopic forward time-average of frames (the paper's Fig. 1d, in the manner of FlowTrace).

The stroboscopic samples are the first frame of each cycle; the forward average of window w at
sample k is the mean (or max / min) of samples k .. k + w - 1, so slow cycle-to-cycle drift
appears as streaks. Frames are images (ns, H, W) or (ns, H, W, C): experiment frames as loaded,
or simulation frames rendered by :func:`rasterize_points`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.cycles import label_trajectory, strobe_frames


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
