"""Meyer's flooding with a one-pixel watershed line, in linear time (a hand-written numba kernel).

:func:`skimage.segmentation.watershed` (``watershed_line=True``) floods from a priority queue
(``O(n log n)``). On the levels and markers of a 2048^2 frame of 5000 bubbles (1.46 M of its
4.2 M pixels to flood) it takes 7.7 CPU s on one core (load 16), :func:`flood_watershed` 0.23 s
(median of 12, load 7.5; 0.30 s for the former version that read the labels and levels from two
arrays with bounds tests), with the same labels on every pixel of that frame (where two fronts
meet on a plateau the queue order decides; the test asks 99.9% agreement on rendered foams).
The flood is bound by cache misses: it takes 34 ns per flooded pixel on a 256^2 crop of that frame,
460 ns on crops of 1024^2 and more (wall, load 7), as the pixels of one level lie all over the frame. A 4x4-tiled
layout (two cache lines per pixel and its neighbours instead of three) measured no faster; asking for the
three rows of the pixel :data:`PREFETCH_AHEAD` queue entries ahead (LLVM's prefetch) while flooding one
takes the frame's flood from 0.13-0.14 to 0.08-0.09 CPU s (minimum of 7, load 15), the same labels.
The kernel is kept for that factor; the rest of the segmentation uses numpy, scipy.ndimage and
short numba passes (:mod:`analysis.reconstruction.thresholds`, :mod:`analysis.reconstruction.scale`).
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

#: Queue entries ahead of the one being flooded whose pixel rows are prefetched.
PREFETCH_AHEAD = 16


@intrinsic
def _prefetch(typingctx, arr, idx):  # pragma: no cover - numba
    """Ask the CPU to bring ``arr[idx]`` into the cache for writing (LLVM's ``prefetch``; no effect on values)."""
    sig = types.void(arr, idx)

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, signature.args[0], ary, [args[1]], wraparound=False)
        i8p, i32 = ir.IntType(8).as_pointer(), ir.IntType(32)
        # the unmangled name is upgraded by LLVM to its pointer type's overload (p0i8 or p0)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]), "llvm.prefetch"
        )
        builder.call(fn, [builder.bitcast(ptr, i8p), i32(1), i32(3), i32(1)])  # write, keep, data cache
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True)
def flood_into(
    levels: np.ndarray, labels: np.ndarray, n_levels: int, out: np.ndarray
) -> None:  # pragma: no cover - numba
    """Meyer's flooding with a one-pixel watershed line on 4-connected pixels, from the markers ``labels``
    into ``out`` (an int32 array of their shape; ``labels`` itself for a flood in place, else ``labels`` is
    left as it is: a segmentation that may flood again from fewer markers keeps them without a copy).

    ``levels`` (rows, cols) are integer elevations in ``0..n_levels-1`` (films high, ``n_levels`` at most
    256); ``labels`` holds the markers (> 0), 0 for pixels to flood and -1 for pixels outside the mask.
    Pixels are taken lowest level first, first in first out within a level (a hierarchical queue: one
    contiguous bucket per level, sized by the histogram of the pixels to flood, plus one FIFO for the
    level being flooded), so fronts meet on the crest of a film; a pixel reached by two labels becomes
    line (0), and a pixel no marker reaches becomes -1. This is the algorithm of
    :func:`skimage.segmentation.watershed` with ``watershed_line=True``, in linear time.

    The flood works on one padded int32 word per pixel, ``(label + 3) << 8 | level`` (an outside
    ring of -1 around the frame): a pixel's neighbours are then read from one array without bounds
    tests or divisions (the flood is bound by cache misses: the pixels of one level lie all over the frame).
    """
    if n_levels > 256:
        raise ValueError("flood_watershed: at most 256 levels")
    rows, cols = labels.shape
    W = cols + 2
    H = rows + 2
    n = H * W
    # code = label + 3: 0 line, 1 queued, 2 outside (-1), 3 to flood (0), > 3 a marker's label
    st = np.empty(n, np.int32)
    edge = np.int32(2 << 8)
    for c in range(W):
        st[c] = edge
        st[n - W + c] = edge
    cap = np.zeros(n_levels + 1, np.int64)
    nfl = 0
    for r in range(rows):
        base = (r + 1) * W
        st[base] = edge
        st[base + W - 1] = edge
        for c in range(cols):
            v = labels[r, c]
            lv = levels[r, c]
            if v > 8388600:
                raise ValueError("flood_watershed: labels must be below 2**23 - 8")
            st[base + 1 + c] = ((v + 3) << 8) | lv
            if v == 0:
                cap[lv + 1] += 1
                nfl += 1
    for i in range(n_levels):
        cap[i + 1] += cap[i]
    bfill = cap[:-1].copy()
    bucket = np.empty(max(nfl, 1), np.int32)
    cq = np.empty(max(nfl, 1), np.int32)
    MK = np.int32(4 << 8)  # st >= MK: a marker (label > 0)
    for r in range(rows):
        base = (r + 1) * W + 1
        for c in range(cols):
            p = base + c
            s = st[p]
            if (s >> 8) != 3:
                continue
            if st[p - W] >= MK or st[p + W] >= MK or st[p - 1] >= MK or st[p + 1] >= MK:
                lv = s & 255
                bucket[bfill[lv]] = p
                bfill[lv] += 1
    for lv in range(n_levels):
        for i in range(cap[lv], bfill[lv]):
            p = bucket[i]
            st[p] = (1 << 8) | (st[p] & 255)
    for cur in range(n_levels):
        head = 0
        tail = 0
        for i in range(cap[cur], bfill[cur]):
            cq[tail] = bucket[i]
            tail += 1
        while head < tail:
            if head + PREFETCH_AHEAD < tail:  # the rows above, at and below a pixel soon flooded
                pq = cq[head + PREFETCH_AHEAD]
                _prefetch(st, pq - W)
                _prefetch(st, pq)
                _prefetch(st, pq + W)
            p = cq[head]
            head += 1
            found = 0
            two = False
            a = st[p - W] >> 8
            if a > 3:
                found = a
            a = st[p + W] >> 8
            if a > 3:
                if found == 0:
                    found = a
                elif a != found:
                    two = True
            a = st[p - 1] >> 8
            if a > 3:
                if found == 0:
                    found = a
                elif a != found:
                    two = True
            a = st[p + 1] >> 8
            if a > 3:
                if found == 0:
                    found = a
                elif a != found:
                    two = True
            if two:
                st[p] = st[p] & 255  # code 0: line
                continue
            st[p] = (found << 8) | (st[p] & 255)
            for k in range(4):
                if k == 0:
                    q = p - W
                elif k == 1:
                    q = p + W
                elif k == 2:
                    q = p - 1
                else:
                    q = p + 1
                s = st[q]
                if (s >> 8) == 3:
                    lq = s & 255
                    st[q] = (1 << 8) | lq
                    if lq <= cur:
                        cq[tail] = q
                        tail += 1
                    else:
                        bucket[bfill[lq]] = q
                        bfill[lq] += 1
    for r in range(rows):
        base = (r + 1) * W + 1
        for c in range(cols):
            a = st[base + c] >> 8
            if a == 0:
                out[r, c] = 0
            elif a <= 3:
                out[r, c] = -1
            else:
                out[r, c] = a - 3


@njit(cache=True)
def flood_watershed(levels: np.ndarray, labels: np.ndarray, n_levels: int) -> None:  # pragma: no cover - numba
    """Meyer's flooding with a one-pixel watershed line, in place, on 4-connected pixels
    (:func:`flood_into` with ``labels`` as both the markers and the output)."""
    flood_into(levels, labels, n_levels, labels)
