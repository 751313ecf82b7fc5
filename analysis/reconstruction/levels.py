"""The watershed's flooding levels and the working image's resolution.

Frames with bubbles over 48 px are segmented on an image reduced by :func:`working_factor`
(markers) and flooded at full resolution on levels made from the input itself
(:func:`full_levels`); markers of the working image are repeated onto the full frame.
Levels are uint8, films high (255 at the films' level, 0 at the bubbles').
"""

from __future__ import annotations

import numpy as np
from numba import njit

from analysis.reconstruction.imfilters import correct_background, gaussian


@njit(cache=True)
def _quantize(g, origin, scale, top, out):  # pragma: no cover - numba
    """``(g - origin) * scale`` clipped to ``0..top`` (float32), truncated into the integer array ``out``."""
    zero = np.float32(0.0)
    for r in range(g.shape[0]):
        for c in range(g.shape[1]):
            out[r, c] = min(max((g[r, c] - origin) * scale, zero), top)
    return out


def _level_range(g: np.ndarray, mask: np.ndarray) -> tuple[float, float]:
    """The 0.1 and 99.9 percentiles of ``g`` inside ``mask`` (on at most ~500000 of its pixels)."""
    vals = (g.ravel() if mask.all() else g[mask])[:: max(1, mask.size // 500000)]
    lo, hi = (float(v) for v in np.percentile(vals, [0.1, 99.9]))
    return lo, hi


def _levels(g: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Flooding levels of ``g`` (films dark) as uint8, films high: ``hi`` -> 0, ``lo`` -> 255."""
    return _quantize(
        g, np.float32(hi), np.float32(-255.0 / max(hi - lo, 1e-12)), np.float32(255.0), np.empty(g.shape, np.uint8)
    )


def working_factor(bubble_diameter: float) -> int:
    """Block size of the working image: bubbles larger than 48 px are segmented at about 32 px per diameter."""
    return 1 if bubble_diameter <= 48.0 else max(1, int(round(bubble_diameter / 32.0)))


def full_levels(
    g_full: np.ndarray, film_width: float, background: float | None, mask: np.ndarray, smooth: bool = True
) -> np.ndarray:
    """Flooding levels at full resolution (uint8, films high): the input (films dark) smoothed over a
    quarter of a film width (at least 1 px; not when ``smooth`` is False), background-corrected over
    ``background`` px (None: not), stretched between its 0.1 and 99.9 percentiles inside ``mask``.

    The watershed lines then run along the films' centre lines as the input shows them. Levels
    interpolated from the working image (blocks of ``f`` px, smoothed over a working pixel) put them
    where the blurred working image has its ridges instead, off the films by up to a few px near the
    vertices. Measured on the relaxed 120-bubble foam of ``tests/data/relaxed_foams`` rendered at 50,
    100, 150 and 250 px per bubble (``f`` = 2, 3, 5, 9; films 1-6 px): median error of the three-fold
    vertices 0.40, 0.55-0.59, 1.30, 2.86-2.99 px before, 0.23, 0.17-0.22, 0.15, 0.10-0.11 px with these
    levels; median arc-height error 0.16, 0.31-0.35, 0.69, 1.28 px before, 0.13, 0.10, 0.09, 0.06 px
    after; the outer films read as one arc again (at 250 px 134-151 two-fold corners before, 4-15 after).
    Cost: one separable Gaussian and one background division over the frame's pixels.
    """
    g = gaussian(g_full, max(1.0, 0.25 * film_width)) if smooth else g_full
    if background:
        g = correct_background(g, background)
    return _levels(g, *_level_range(g, mask))


@njit(cache=True)
def _repeat_into(a, f, out):  # pragma: no cover - numba
    """Each pixel of ``a`` written as an ``f`` x ``f`` block of ``out`` (from its top left corner): each row of
    blocks once, then copied, with no full-size temporary."""
    r, c = a.shape
    for i in range(r):
        row = out[i * f]
        for j in range(c):
            v = a[i, j]
            for m in range(f):
                row[j * f + m] = v
        for k in range(1, f):
            out[i * f + k, : c * f] = row[: c * f]


def _upsample_markers(markers: np.ndarray, f: int, shape: tuple[int, int]) -> np.ndarray:
    """Markers (int32; or a bool mask) of the working image repeated onto the full ``shape``; the ragged
    edge is left to flood (0, False). One pass: ``np.repeat`` along each axis made two full-size temporaries
    (the x4 bench frame's markers and half-depth mask: 0.027 -> 0.006 CPU s)."""
    r, c = markers.shape
    if r * f > shape[0] or c * f > shape[1]:
        raise ValueError(f"{r}x{c} markers repeated {f} times do not fit a frame of shape {shape}")
    out = np.zeros(shape, dtype=bool if markers.dtype == bool else np.int32)
    _repeat_into(np.ascontiguousarray(markers), int(f), out)
    return out
