"""Fast image filters for the segmentation: square grey-scale max/min filters and a separable Gaussian.

These give the same values as :func:`scipy.ndimage.maximum_filter` /
:func:`~scipy.ndimage.minimum_filter` with a square ``size`` (any border mode that
repeats or mirrors border pixels gives the same max/min) and
:func:`scipy.ndimage.gaussian_filter` with ``mode="reflect"`` (to float32
rounding), several times faster on large frames: the square filters combine
windows of doubling length (``log2(size)`` array operations per axis instead of a
sliding-window pass along each strided column; integer images tap by tap in numba, one output row at a
time), the Gaussian is one numba pass
per axis that walks the image one output row at a time (no full-size temporary: 0.035 -> 0.008 CPU s
on a 2048^2 frame, load 15). :func:`distance_transform` gives the values of
:func:`scipy.ndimage.distance_transform_edt` (to float32 rounding) in linear time: 0.016 CPU s against
0.095 s on a 1024^2 mask (0.022 s with the envelope's intersections as floats, one division each).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numba import njit


def _window_along(a: np.ndarray, size: int, fn: Callable, axis: int) -> np.ndarray:
    """``fn`` (np.maximum or np.minimum) over a centred window of ``size`` samples along ``axis``, edges clamped."""
    r = size // 2
    pad = [(0, 0), (0, 0)]
    pad[axis] = (r, size - 1 - r)
    x = np.pad(a, pad, mode="edge")
    n = a.shape[axis]
    w, cur = 1, x
    while 2 * w <= size:
        m = cur.shape[axis] - w
        cur = fn(cur[:, :m], cur[:, w : w + m]) if axis == 1 else fn(cur[:m], cur[w : w + m])
        w *= 2
    s = size - w  # a window of length size = two overlapping windows of length w
    return fn(cur[:, :n], cur[:, s : s + n]) if axis == 1 else fn(cur[:n], cur[s : s + n])


@njit(cache=True)
def _square_extreme_int(a, size, take_max):  # pragma: no cover - numba
    """Maximum (``take_max``) or minimum of an integer image over the ``size`` x ``size`` windows of
    :func:`_window_along` (rows ``i - size // 2`` to ``i - size // 2 + size - 1``, edges clamped), one output
    row at a time: the column extremes of the window's rows into a row buffer, then the extremes along it;
    each tap is one pass along a row, which the compiler vectorises for integers."""
    rows, cols = a.shape
    r = size // 2
    out = np.empty((rows, cols), a.dtype)
    line = np.empty(cols + size - 1, a.dtype)
    for i in range(rows):
        acc = line[r : r + cols]
        acc[:] = a[min(max(i - r, 0), rows - 1)]
        for k in range(1, size):
            src = a[min(max(i - r + k, 0), rows - 1)]
            if take_max:
                for c in range(cols):
                    acc[c] = max(acc[c], src[c])
            else:
                for c in range(cols):
                    acc[c] = min(acc[c], src[c])
        for c in range(r):
            line[c] = line[r]
        for c in range(cols + r, cols + size - 1):
            line[c] = line[r + cols - 1]
        o = out[i]
        o[:] = line[:cols]
        for k in range(1, size):
            if take_max:
                for c in range(cols):
                    o[c] = max(o[c], line[c + k])
            else:
                for c in range(cols):
                    o[c] = min(o[c], line[c + k])
    return out


def _integer_taps(a: np.ndarray, size: int) -> bool:
    """Whether the tap-by-tap numba filter is the faster one: integer images, windows up to 15 px
    (11 ms against 28 ms for numpy's doubling windows, a 9 px maximum of a 2048^2 16-bit image; float
    comparisons do not vectorise, and longer windows favour the doubling)."""
    return a.ndim == 2 and a.size > 0 and np.issubdtype(a.dtype, np.integer) and 1 < size <= 15


def square_max(a: np.ndarray, size: int) -> np.ndarray:
    """Grey-scale dilation of a 2D array by a ``size`` x ``size`` square (same dtype)."""
    if _integer_taps(a, size):
        return _square_extreme_int(np.ascontiguousarray(a), int(size), True)
    return _window_along(_window_along(a, size, np.maximum, 1), size, np.maximum, 0)


def square_min(a: np.ndarray, size: int) -> np.ndarray:
    """Grey-scale erosion of a 2D array by a ``size`` x ``size`` square (same dtype)."""
    if _integer_taps(a, size):
        return _square_extreme_int(np.ascontiguousarray(a), int(size), False)
    return _window_along(_window_along(a, size, np.minimum, 1), size, np.minimum, 0)


def black_tophat(a: np.ndarray, size: int) -> np.ndarray:
    """Closing minus image with a ``size`` x ``size`` square: thin dark lines become bright (same dtype, >= 0)."""
    return square_min(square_max(a, size), size) - a


@njit(cache=True)
def _gauss_rows_cols(a: np.ndarray, w: np.ndarray) -> np.ndarray:  # pragma: no cover - numba
    """Separable convolution with the odd kernel ``w``, mirrored borders: down the columns, then along the row,
    one output row at a time (the column sums of a row go into a row buffer; no full-size temporary)."""
    rows, cols = a.shape
    r = (w.size - 1) // 2
    out = np.empty((rows, cols), np.float32)
    line = np.empty(cols + 2 * r, np.float32)
    acc = np.empty(cols, np.float32)
    for i in range(rows):
        acc[:] = 0.0
        for k in range(-r, r + 1):
            j = i + k
            while j < 0 or j >= rows:  # mirror about the edge (d c b a | a b c d)
                j = -j - 1 if j < 0 else 2 * rows - j - 1
            wk = w[k + r]
            src = a[j]
            for c in range(cols):
                acc[c] += wk * src[c]
        for c in range(r):
            j = c - r
            while j < 0 or j >= cols:
                j = -j - 1 if j < 0 else 2 * cols - j - 1
            line[c] = acc[j]
            j = cols + c
            while j < 0 or j >= cols:
                j = -j - 1 if j < 0 else 2 * cols - j - 1
            line[cols + r + c] = acc[j]
        line[r : r + cols] = acc
        o = out[i]
        o[:] = 0.0
        for k in range(2 * r + 1):  # tap by tap along the row: the same sums in the same order, vectorised
            wk = w[k]
            for c in range(cols):
                o[c] += wk * line[c + k]
    return out


def gaussian(a: np.ndarray, sigma: float, truncate: float = 4.0) -> np.ndarray:
    """Gaussian smoothing (standard deviation ``sigma`` px, kernel radius ``truncate * sigma``) as float32.

    Same kernel and mirrored borders as :func:`scipy.ndimage.gaussian_filter`.
    """
    if sigma <= 0:
        return np.asarray(a, dtype=np.float32)
    r = int(truncate * float(sigma) + 0.5)
    x = np.arange(-r, r + 1, dtype=np.float64)
    k = np.exp(-0.5 * x * x / float(sigma) ** 2)
    return _gauss_rows_cols(np.ascontiguousarray(a, dtype=np.float32), (k / k.sum()).astype(np.float32))


def correct_background(grey: np.ndarray, scale: float) -> np.ndarray:
    """Divide out slow illumination changes: ``grey / background`` (films dark, bubbles bright).

    The background is the grey closing over ``scale`` px (the local maximum, which removes
    the films, then the local minimum, which puts the maximum of a slope back where it was:
    on a gradient the maximum alone divides each pixel by the light half a window away,
    10% too dark in the middle of the development frame lit from a fifth to full), smoothed
    over ``scale`` px, estimated on a 4x reduced image.
    """
    f = 4 if min(grey.shape) >= 64 else 1
    small = _block_max(np.ascontiguousarray(grey, dtype=np.float32), f)
    size = max(3, int(round(scale / f)))
    bg = gaussian(square_min(square_max(small, size), size), size / 2.0)
    return _divide_blocks(grey, bg, f, np.float32(1e-3 + 1e-3 * float(grey.max())))


@njit(cache=True)
def _block_max(grey: np.ndarray, f: int) -> np.ndarray:  # pragma: no cover - numba
    """Maximum over each whole ``f`` x ``f`` block (the ragged last rows/columns are left out)."""
    nr, nc = grey.shape[0] // f, grey.shape[1] // f
    out = np.empty((nr, nc), np.float32)
    for br in range(nr):
        for cb in range(nc):
            m = grey[br * f, cb * f]
            for r in range(br * f, br * f + f):
                for c in range(cb * f, cb * f + f):
                    m = max(m, grey[r, c])
            out[br, cb] = m
    return out


@njit(cache=True)
def _divide_blocks(grey: np.ndarray, bg: np.ndarray, f: int, floor: np.float32) -> np.ndarray:  # pragma: no cover
    """``grey / max(bg, floor)`` with ``bg`` on an ``f``-times reduced grid (nearest block, edges extended)."""
    rows, cols = grey.shape
    out = np.empty((rows, cols), np.float32)
    nr, nc = bg.shape
    inv = np.empty(cols, np.float32)
    for r in range(rows):
        if r % f == 0 or r == rows - 1:
            br = min(r // f, nr - 1)
            for c in range(cols):
                inv[c] = np.float32(1.0) / max(bg[br, min(c // f, nc - 1)], floor)
        for c in range(cols):
            out[r, c] = grey[r, c] * inv[c]
    return out


@njit(cache=True)
def _column_sq_dist(mask: np.ndarray) -> np.ndarray:  # pragma: no cover - numba
    """Squared distance (int64) of every pixel to the nearest False pixel of its column, -1 where the column
    has none: two scans down and up, row by row."""
    rows, cols = mask.shape
    col = np.empty((rows, cols), np.int64)
    run = np.full(cols, -1, np.int64)
    for r in range(rows):
        m = mask[r]
        cr = col[r]
        for c in range(cols):
            if not m[c]:
                run[c] = 0
            elif run[c] >= 0:
                run[c] += 1
            cr[c] = run[c]
    run[:] = -1
    for r in range(rows - 1, -1, -1):
        m = mask[r]
        cr = col[r]
        for c in range(cols):
            if not m[c]:
                run[c] = 0
            elif run[c] >= 0:
                run[c] += 1
            d = cr[c]
            if run[c] >= 0 and (d < 0 or run[c] < d):
                d = run[c]
            cr[c] = d * d if d >= 0 else -1
    return col


@njit(cache=True)
def _row_sq_dist(f, out, v, zn, zd):  # pragma: no cover - numba
    """``out[x] = min_q (x - q)^2 + f[q]`` over the ``q`` with ``f[q] >= 0`` (-1 if none): the lower envelope of
    the parabolas along a row (Felzenszwalb-Huttenlocher), its intersections kept as exact fractions
    ``zn / zd`` (integer comparisons, no division); ``v``, ``zn``, ``zd`` are work rows of ``f.size (+ 1)``."""
    cols = f.size
    k = -1
    num, den = 0, 1
    for q in range(cols):
        fq = f[q]
        if fq < 0:
            continue
        if k < 0:
            k = 0
            v[0] = q
            continue
        while True:
            p = v[k]
            num = (fq + q * q) - (f[p] + p * p)  # the parabolas of p and q cross at num / den
            den = 2 * (q - p)
            if k > 0 and num * zd[k] <= zn[k] * den:
                k -= 1
            else:
                break
        k += 1
        v[k] = q
        zn[k] = num
        zd[k] = den
    if k < 0:
        out[:] = -1
        return
    j = 0
    for x in range(cols):
        while j < k and zn[j + 1] < x * zd[j + 1]:
            j += 1
        dx = x - v[j]
        out[x] = dx * dx + f[v[j]]


@njit(cache=True)
def _edt_rows(mask: np.ndarray) -> np.ndarray:  # pragma: no cover - numba
    """Euclidean distance of every pixel to the nearest False pixel, float32: the columns' squared distances,
    then the envelope along each row. Pixels with no False pixel at all get ``inf``."""
    rows, cols = mask.shape
    col = _column_sq_dist(mask)
    out = np.empty((rows, cols), np.float32)
    d2 = np.empty(cols, np.int64)
    v = np.empty(cols, np.int64)
    zn = np.empty(cols + 1, np.int64)
    zd = np.empty(cols + 1, np.int64)
    for r in range(rows):
        _row_sq_dist(col[r], d2, v, zn, zd)
        for x in range(cols):
            out[r, x] = np.sqrt(np.float64(d2[x])) if d2[x] >= 0 else np.inf
    return out


def distance_transform(mask: np.ndarray) -> np.ndarray:
    """Euclidean distance (px, float32) of every True pixel of ``mask`` to the nearest False pixel (0 on False).

    The values of :func:`scipy.ndimage.distance_transform_edt` (``inf`` where the image has no False
    pixel), in linear time by the separable lower envelope of parabolas; 16 ms against scipy's 90 ms
    on a 1024^2 mask (one core).
    """
    return _edt_rows(np.ascontiguousarray(mask, dtype=np.bool_))
