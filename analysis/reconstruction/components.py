"""Connected components of binary images, by runs of pixels and a union-find forest (numba).

Each row is read as runs of True pixels; a run joins the components of the runs it touches in
the row above (4-connected: overlapping columns; 8-connected: also diagonally). Provisional
labels are given in raster order and a union keeps the smaller root, so the roots in ascending
order are the components in the raster order of their first pixel: the numbering of
:func:`scipy.ndimage.label`. What the segmentation needs of the components is computed in the
same pass, without a full-size label image where none is needed:

* :func:`label_moments`: the labels (scipy's numbering) with each component's pixel count and
  its first and second moments (the bubble markers' sizes and shapes); :func:`image_moments` the
  same moments of any label image (the bubbles' areas and centroids), from its runs of equal labels;
* :func:`drop_specks`: the image without its small 8-connected components (noise specks in the
  scale estimate's film mask);
* :func:`region_reach`: the largest distance to the background in each 4-connected region and
  whether it touches the image border (the inscribed discs of the scale estimate);
* :func:`component_boxes`: the bounding boxes of the 8-connected components (whether any of the specks
  left by the cheap erosion of the dark pixels can be a wall's core, :mod:`analysis.reconstruction.wallbands`);
* :func:`labels_extent`: the pixel count and bounding box of a set of labels of a label image (the
  foam's and a liquid pool's extent in the quality report), in one pass without a mask image (the
  foam of the 2048^2 bench frame: 6 CPU ms, 14 ms by numpy masks; one core, load 8).

Measured on the 2048^2 bench frame (one core, load 15): the markers' labels and moments 0.036 ->
0.016 CPU s (:func:`scipy.ndimage.label` and a moments pass); the speck filter of a 1024^2 film
mask 0.013 -> 0.006 s (``ndimage.label`` with a 3x3 structure, ``bincount``, fancy indexing); the
regions' reach 0.026 -> 0.022 s (``ndimage.label``, the distance transform and per-label maxima); the
flooded labels' moments 0.013 -> 0.004 s (a pass adding pixel by pixel).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from analysis.reconstruction.imfilters import _column_sq_dist, _row_sq_dist


@njit(cache=True)
def _root(parent: np.ndarray, a: int) -> int:  # pragma: no cover - numba
    """Root of ``a`` in the union-find forest ``parent`` (path halving: parents stay below their children)."""
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@njit(cache=True)
def _union(parent: np.ndarray, a: int, b: int) -> int:  # pragma: no cover - numba
    """Join the trees of ``a`` and ``b``, the smaller root becoming the root of both; returns it."""
    a = _root(parent, a)
    b = _root(parent, b)
    if a < b:
        parent[b] = a
        return a
    parent[a] = b
    return b


@njit(cache=True)
def _link_row(m, reach, nrun, prev0, rs, re, rl, parent):  # pragma: no cover - numba
    """Append the runs of True pixels of the row ``m`` at ``nrun`` (starts ``rs``, exclusive ends ``re``, labels
    ``rl``), each joined to the runs ``prev0..nrun-1`` of the row above that it touches (columns within
    ``reach`` - 1 of its own: 0 for 4-, 1 for 8-connected); a run touching none gets a new provisional label,
    its index + 1. Returns the new number of runs."""
    cols = m.size
    prev1 = nrun
    j = prev0
    c = 0
    while c < cols:
        if not m[c]:
            c += 1
            continue
        s = c
        while c < cols and m[c]:
            c += 1
        while j < prev1 and re[j] + reach <= s:  # runs above that end before this one (diagonally: reach)
            j += 1
        lb = 0
        k = j
        while k < prev1 and rs[k] < c + reach:
            lb = rl[k] if lb == 0 else _union(parent, lb, rl[k])
            k += 1
        if lb == 0:
            lb = nrun + 1
            parent[lb] = lb
        rs[nrun], re[nrun], rl[nrun] = s, c, lb
        nrun += 1
    return nrun


@njit(cache=True)
def _all_runs(mask, reach, rs, re, rl, rr, parent):  # pragma: no cover - numba
    """The runs of every row of ``mask`` (:func:`_link_row`), their rows in ``rr``; returns their number."""
    nrun = 0
    for r in range(mask.shape[0]):
        start = nrun
        nrun = _link_row(mask[r], reach, nrun, _prev_start(rr, nrun, r), rs, re, rl, parent)
        rr[start:nrun] = r
    return nrun


@njit(cache=True)
def _numbering(parent: np.ndarray, used: int) -> tuple[np.ndarray, int]:  # pragma: no cover - numba
    """Final component numbers 1..n of the provisional labels 1..``used`` (0 for labels never given): roots in
    ascending order, i.e. the raster order of each component's first pixel."""
    final = np.zeros(used + 1, np.int32)
    n = 0
    for i in range(1, used + 1):
        p = parent[i]
        if p == 0:
            continue
        if p == i:
            n += 1
            final[i] = n
        else:
            final[i] = final[_root(parent, p)]
    return final, n


def _run_arrays(shape: tuple[int, int]) -> tuple[np.ndarray, ...]:
    """Room for the most runs an image of ``shape`` can hold (one every other pixel of a row; pages of
    memory are taken only as they are written): starts, ends, labels, rows and the union-find parents."""
    cap = shape[0] * ((shape[1] + 1) // 2) + 1
    rs, re, rl, rr = (np.empty(cap, np.int32) for _ in range(4))
    parent = np.zeros(cap + 1, np.int32)
    return rs, re, rl, rr, parent


@njit(cache=True)
def _add_run(acc, k, length, x0, y):  # pragma: no cover - numba
    """Add a run of ``length`` pixels from column ``x0`` on row ``y`` (about the origin) to the moments
    ``acc[:, k]`` (int64: count, sums of x, y, x^2, y^2, x y; closed forms, exact)."""
    sx = length * x0 + length * (length - 1) // 2
    acc[0, k] += length
    acc[1, k] += sx
    acc[2, k] += length * y
    acc[3, k] += length * x0 * x0 + x0 * length * (length - 1) + (length - 1) * length * (2 * length - 1) // 6
    acc[4, k] += length * y * y
    acc[5, k] += y * sx


@njit(cache=True)
def _image_moments(labels, n):  # pragma: no cover - numba
    rows, cols = labels.shape
    acc = np.zeros((6, n + 1), np.int64)
    org = np.full((2, n + 1), -1, np.int64)
    for r in range(rows):
        row = labels[r]
        c = 0
        while c < cols:
            v = row[c]
            s = c
            c += 1
            while c < cols and row[c] == v:
                c += 1
            if v <= 0:
                continue
            if org[0, v] < 0:
                org[0, v], org[1, v] = s, r
            _add_run(acc, v, c - s, s - org[0, v], r - org[1, v])
    return acc.astype(np.float64), np.maximum(org, 0).astype(np.float64)


def image_moments(labels: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Moments of every label 1..n of a label image (labels <= 0 ignored), run by run along the rows.

    Returns ``(m, origin)``: ``m`` (6, n + 1) the pixel count and the sums of x, y, x^2, y^2, x y about
    ``origin`` (2, n + 1), each label's first pixel in raster order (x = column, y = row; exact integers,
    the offset keeps the variances exact); a label without pixels has zeros.
    """
    return _image_moments(np.ascontiguousarray(labels), int(n))


@njit(cache=True)
def _label_moments(mask, rs, re, rl, rr, parent):  # pragma: no cover - numba
    rows, cols = mask.shape
    nrun = _all_runs(mask, 0, rs, re, rl, rr, parent)
    final, n = _numbering(parent, nrun)
    labels = np.zeros((rows, cols), np.int32)
    acc = np.zeros((6, n + 1), np.int64)
    org = np.full((2, n + 1), -1, np.int64)
    for i in range(nrun):
        k = final[rl[i]]
        y, s, e = rr[i], rs[i], re[i]
        labels[y, s:e] = k
        if org[0, k] < 0:
            org[0, k], org[1, k] = s, y
        _add_run(acc, k, e - s, s - org[0, k], y - org[1, k])
    m = acc.astype(np.float64)
    o = np.maximum(org, 0).astype(np.float64)
    return labels, n, m, o


@njit(cache=True)
def _prev_start(rr, nrun, r):  # pragma: no cover - numba
    """Index of the first run of row ``r - 1`` among the ``nrun`` runs (rows ``rr``, ascending)."""
    i = nrun
    while i > 0 and rr[i - 1] == r - 1:
        i -= 1
    return i


def label_moments(mask: np.ndarray) -> tuple[np.ndarray, int, np.ndarray, np.ndarray]:
    """4-connected components of ``mask``, numbered as :func:`scipy.ndimage.label` numbers them, with moments.

    Returns
    -------
    labels : (rows, cols) int32
        Component 1..n of each True pixel, 0 elsewhere.
    n : int
        Number of components.
    m : (6, n + 1) float
        Pixel count and the sums of x, y, x^2, y^2, x y of each component (x = column, y = row, px, about
        the component's first pixel in raster order; exact integers), as
        :func:`analysis.reconstruction.segment` reads them for the markers' shapes.
    origin : (2, n + 1) float
        That first pixel (x, y).
    """
    mask = np.ascontiguousarray(mask, dtype=np.bool_)
    return _label_moments(mask, *_run_arrays(mask.shape))


@njit(cache=True)
def _label_sizes(mask, rs, re, rl, rr, parent):  # pragma: no cover - numba
    nrun = _all_runs(mask, 0, rs, re, rl, rr, parent)
    final, n = _numbering(parent, nrun)
    size = np.zeros(n + 1, np.int64)
    org = np.full((2, n + 1), -1, np.int64)
    for i in range(nrun):
        k = final[rl[i]]
        if org[0, k] < 0:
            org[0, k], org[1, k] = rs[i], rr[i]
        size[k] += re[i] - rs[i]
    return n, size.astype(np.float64), np.maximum(org, 0).astype(np.float64)


def label_sizes(mask: np.ndarray) -> tuple[int, np.ndarray, np.ndarray]:
    """:func:`label_moments` without the label image and the higher moments: ``(n, count, origin)``, the number of
    4-connected components, each one's pixel count (n + 1,) and first pixel (2, n + 1), numbered alike (a test of
    the components before their labels are needed: the waists' cores of the 2048^2 bench frame 9.1 -> 5.6 CPU ms)."""
    mask = np.ascontiguousarray(mask, dtype=np.bool_)
    return _label_sizes(mask, *_run_arrays(mask.shape))


@njit(cache=True)
def _drop_specks(mask, min_px, rs, re, rl, rr, parent):  # pragma: no cover - numba
    rows, cols = mask.shape
    nrun = _all_runs(mask, 1, rs, re, rl, rr, parent)
    size = np.zeros(nrun + 1, np.int64)
    for i in range(nrun):
        size[_root(parent, rl[i])] += re[i] - rs[i]
    out = np.zeros((rows, cols), np.bool_)
    for i in range(nrun):
        if size[_root(parent, rl[i])] >= min_px:
            out[rr[i], rs[i] : re[i]] = True
    return out


def drop_specks(mask: np.ndarray, min_px: int) -> np.ndarray:
    """``mask`` without its 8-connected components of fewer than ``min_px`` pixels (a new bool array)."""
    mask = np.ascontiguousarray(mask, dtype=np.bool_)
    return _drop_specks(mask, int(min_px), *_run_arrays(mask.shape))


@njit(cache=True)
def _region_reach(free, rs, re, rl, rr, parent):  # pragma: no cover - numba
    rows, cols = free.shape
    col = _column_sq_dist(free)
    dist = np.empty(cols, np.int64)
    v = np.empty(cols, np.int64)
    zn = np.empty(cols + 1, np.int64)
    zd = np.empty(cols + 1, np.int64)
    best = np.empty(rs.size + 1, np.int64)  # per provisional label, set when the label is made
    edge = np.empty(rs.size + 1, np.bool_)
    nrun = 0
    for r in range(rows):
        start = nrun
        nrun = _link_row(free[r], 0, nrun, _prev_start(rr, nrun, r), rs, re, rl, parent)
        rr[start:nrun] = r
        if nrun == start:
            continue
        _row_sq_dist(col[r], dist, v, zn, zd)
        for i in range(start, nrun):
            lb = rl[i]
            if lb == i + 1:  # a new label: runs are labelled after the runs above them
                best[lb] = -1
                edge[lb] = False
            hi = best[lb]
            for x in range(rs[i], re[i]):
                hi = max(hi, dist[x])
            best[lb] = hi
            if r == 0 or r == rows - 1 or rs[i] == 0 or re[i] == cols:
                edge[lb] = True
    # gather on the roots (a root is below the labels of its tree: one ascending sweep)
    nr = 0
    for i in range(1, nrun + 1):
        p = parent[i]
        if p == 0:
            continue
        p = _root(parent, p)
        if p != i:
            best[p] = max(best[p], best[i])
            edge[p] = edge[p] or edge[i]
        else:
            nr += 1
    d2 = np.empty(nr, np.int64)
    eg = np.empty(nr, np.bool_)
    k = 0
    for i in range(1, nrun + 1):
        if parent[i] == i:
            d2[k], eg[k] = best[i], edge[i]
            k += 1
    return d2, eg


def region_reach(free: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The farthest any pixel of each 4-connected region of True pixels of ``free`` lies from a False pixel.

    Returns ``(reach, edge)`` over the regions, in no particular order: the largest Euclidean distance (px,
    float32, the value :func:`analysis.reconstruction.imfilters.distance_transform` gives that pixel; ``inf``
    where the image has no False pixel) and whether the region touches the image border.
    """
    free = np.ascontiguousarray(free, dtype=np.bool_)
    d2, edge = _region_reach(free, *_run_arrays(free.shape))
    reach = np.sqrt(np.maximum(d2, 0).astype(np.float64)).astype(np.float32)
    reach[d2 < 0] = np.inf
    return reach, edge


@njit(cache=True)
def _boxes(mask, reach, rs, re, rl, rr, parent):  # pragma: no cover - numba
    nrun = _all_runs(mask, reach, rs, re, rl, rr, parent)
    final, n = _numbering(parent, nrun)
    box = np.empty((n + 1, 4), np.int64)
    box[:, :2] = max(mask.shape[0], mask.shape[1])
    box[:, 2:] = -1
    for i in range(nrun):
        k = final[rl[i]]
        box[k, 0] = min(box[k, 0], rr[i])
        box[k, 1] = min(box[k, 1], rs[i])
        box[k, 2] = max(box[k, 2], rr[i] + 1)
        box[k, 3] = max(box[k, 3], re[i])
    return box[1:]


def component_boxes(mask: np.ndarray) -> np.ndarray:
    """Bounding boxes of the 8-connected components of ``mask``, numbered as :func:`scipy.ndimage.label`
    numbers them (its ``find_objects`` slices): (n, 4) int, first row, first column, row and column past
    the last (px)."""
    mask = np.ascontiguousarray(mask, dtype=np.bool_)
    return _boxes(mask, 1, *_run_arrays(mask.shape))


def labels_extent(labels: np.ndarray, keep: np.ndarray) -> tuple[int, tuple[int, int, int, int] | None]:
    """Pixel count and bounding box of the labels ``keep`` of a label image.

    Parameters
    ----------
    labels : (rows, cols) int
        Labels 1..n (0 on lines, -1 outside; neither is ever counted).
    keep : (n + 1,) bool
        The labels to take.

    Returns
    -------
    px : int
        Their pixels.
    box : tuple of int or None
        ``(x0, y0, x1, y1)`` (px, ends exclusive); None when they have no pixel.
    """
    px, r0, c0, r1, c1 = _extent(labels, np.ascontiguousarray(keep, dtype=np.bool_))
    if px == 0:
        return 0, None
    return int(px), (int(c0), int(r0), int(c1) + 1, int(r1) + 1)


@njit(cache=True)
def _extent(labels, keep):  # pragma: no cover - numba
    """Pixels of the labels ``keep`` (labels > 0 only) and their first and last row and column, in one pass."""
    px = 0
    r0, c0, r1, c1 = labels.shape[0], labels.shape[1], -1, -1
    n = keep.shape[0]
    for r in range(labels.shape[0]):
        m, first, last = 0, -1, -1
        for c in range(labels.shape[1]):
            v = labels[r, c]
            if v > 0 and v < n and keep[v]:
                m += 1
                last = c
                if first < 0:
                    first = c
        if m:
            px += m
            r0 = min(r0, r)
            r1 = r
            c0 = min(c0, first)
            c1 = max(c1, last)
    return px, r0, c0, r1, c1
