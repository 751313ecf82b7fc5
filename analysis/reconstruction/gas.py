"""Which cells of a segmentation hold gas: a bubble is bright behind its films, a pool of liquid is not.

In a photograph of a foam every bubble's interior reaches about the same brightness (the light
through the gas), whatever the bubble's size, once the illumination is divided out; a region of
liquid (a pool between separated bubbles, a textured band inside a wall) cut into a cell by the
watershed never does. :func:`gas_levels` reads each region's brightest point on the working
image of :func:`analysis.reconstruction.segment.segment` and compares it with the films' level and
the cells' median. One pass over the working image (numba): 0.02 CPU s on the 2048^2 bench frame; the
flagged cells' inscribed discs (:data:`NARROW_CELL`) one more pass for their boxes, 4 ms at 2048^2.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy import ndimage

#: Least level of a region's brightest point, as a share of the way from the films' level (the median
#: on the watershed lines) to the median brightest level of the whole cells, for it to hold gas (a
#: bubble). Measured (the 5% quantile over the whole cells): the development frames 0.90-0.91, photographs
#: rendered from relaxed dry foams (films 2-6 px, bidisperse 1:10, rotated) 0.88-0.93, the epithelium
#: skeletons 1.0; the sparkling-wine frame 060's top-left quarter 0.09 (16% of its cells under 0.5: the
#: liquid between its round bubbles).
MIN_GAS_LEVEL = 0.5

#: Largest share of the whole cells without gas (:data:`MIN_GAS_LEVEL`) in a foam of thin films: more,
#: and the regions between the cells are liquid pools, not films. Measured: the development frames
#: between the walls, rendered dry foams and the epithelium 0; the development frames whole (no region
#: of interest) up to 2.4% (the grey band inside the right-hand wall); the wine frame 060's top-left
#: quarter 16.7%.
MAX_NO_GAS_SHARE = 0.05


#: The films' level is this quantile of the image on the watershed lines.
FILM_QUANTILE = 0.5

#: Fewest noise levels by which a cell's brightest point must lie under the cells' median to hold no gas.
GAS_NOISE = 8.0

#: A cell whose inscribed disc's radius is under this many film widths is narrower than its films' dark
#: bands (the blurred bands of two facing films overlap at its centre): its brightest point cannot reach
#: the gas level, so it is not judged by it. Measured: a squeezed small bubble of a rendered 1:10
#: bidisperse foam (6 px films, 34 px bubbles, film width read 3.3 px) 0.96 (level 0.38); the cells of
#: the grey band inside the development frames' right-hand wall, which hold no gas, 1.4-5.4 (2.0-7.6 px,
#: films 1.4 px).
NARROW_CELL = 1.2


@njit(cache=True)
def _peaks(g, labels, f, up, n):  # pragma: no cover - numba
    """Brightest ``g`` over each label 0..n of the full-size ``labels`` (``g`` reduced by ``f`` or enlarged
    by ``up``: each working pixel is read at the full-size pixel under its centre), and a 4096-bin
    histogram of ``g`` on the watershed lines over [0, max g]."""
    peak = np.full(n + 1, -np.inf)
    rows, cols = labels.shape
    top = max(np.float32(1e-6), g.max())
    hist = np.zeros(4096, np.int64)
    for r in range(g.shape[0]):
        fr = min(r * f + f // 2, rows - 1) if up == 1 else min(r // up, rows - 1)
        for c in range(g.shape[1]):
            fc = min(c * f + f // 2, cols - 1) if up == 1 else min(c // up, cols - 1)
            v = labels[fr, fc]
            if v > 0:
                if g[r, c] > peak[v]:
                    peak[v] = g[r, c]
            elif v == 0:
                hist[min(4095, max(0, int(g[r, c] / top * 4095.0)))] += 1
    return peak, hist, top


def gas_levels(
    g: np.ndarray,
    labels: np.ndarray,
    f: int,
    up: int,
    whole: np.ndarray,
    noise: float = 0.0,
    film_width: float | None = None,
) -> tuple[np.ndarray, float]:
    """Regions with no gas behind them: their brightest point under :data:`MIN_GAS_LEVEL` of the way from
    the films' level to the whole cells' median brightest level.

    Parameters
    ----------
    g : (rows, cols) float32
        The smoothed, background-corrected working image (films dark).
    labels : (R, C) int32
        The flooded labels at the input's size (0 on the lines, -1 outside).
    f, up : int
        The working image is the input reduced by ``f`` or enlarged by ``up`` (one of them 1); only
        a working image of the input's size (both 1) is read, elsewhere no cell is flagged.
    whole : (n + 1,) bool
        The whole cells (not cut by the border, not oversize), whose levels set the scale.
    noise : float
        The noise level of ``g``: a cell holds no gas only where its brightest point lies more than
        :data:`GAS_NOISE` noise levels under the cells' median too (faint thin films on a reduced
        image leave the films' level within a few noise levels of the cells').
    film_width : float, optional
        Width of the films' dark band (px): a cell whose inscribed disc's radius is under
        :data:`NARROW_CELL` of it is not flagged (narrower than its films' bands, it cannot show its gas).

    Returns
    -------
    no_gas : (n + 1,) bool
        Whole cells without gas (index 0 False).
    q05 : float
        The 5% quantile of the whole cells' gas level (0 films, 1 the median cell); NaN without cells.
    """
    n = whole.shape[0] - 1
    if f != 1 or up != 1:
        # a reduced image smears thin films into the cells' level (1 px films on 68 px bubbles, reduced x3:
        # the lines' level 0.87 of a cell's 0.96, small cells read as without gas); an enlarged one is made
        # for bubbles under 20 px, whose films the reduction back blurs alike: no levels are read there
        return np.zeros(n + 1, dtype=bool), float("nan")
    peak, hist, top = _peaks(np.ascontiguousarray(g, dtype=np.float32), labels, int(f), int(up), n)
    cells = whole.copy()
    cells[0] = False
    cells &= np.isfinite(peak)
    no_gas = np.zeros(n + 1, dtype=bool)
    if not cells.any() or hist.sum() == 0:
        return no_gas, float("nan")
    film = (np.searchsorted(np.cumsum(hist), FILM_QUANTILE * hist.sum()) + 0.5) / 4096.0 * float(top)
    level = (peak - film) / max(float(np.median(peak[cells])) - film, 1e-12)
    med = float(np.median(peak[cells]))
    no_gas[cells] = (level[cells] < MIN_GAS_LEVEL) & (med - peak[cells] > GAS_NOISE * noise)
    if film_width is not None and no_gas.any():
        no_gas[_narrow(labels, np.flatnonzero(no_gas), NARROW_CELL * film_width)] = False
    return no_gas, float(np.percentile(level[cells], 5))


@njit(cache=True)
def _boxes(labels, pick):  # pragma: no cover - numba
    """Bounding box ``(r0, r1, c0, c1)`` (end exclusive) of each label ``l`` with ``pick[l]``, one pass."""
    box = np.empty((pick.size, 4), np.int64)
    box[:, 0] = box[:, 2] = np.iinfo(np.int64).max
    box[:, 1] = box[:, 3] = -1
    for r in range(labels.shape[0]):
        for c in range(labels.shape[1]):
            v = labels[r, c]
            if v > 0 and v < pick.size and pick[v]:
                box[v, 0] = min(box[v, 0], r)
                box[v, 1] = max(box[v, 1], r + 1)
                box[v, 2] = min(box[v, 2], c)
                box[v, 3] = max(box[v, 3], c + 1)
    return box


def _narrow(labels: np.ndarray, ids: np.ndarray, radius: float) -> np.ndarray:
    """Those of the regions ``ids`` of ``labels`` whose inscribed disc's radius (px, the distance transform's
    maximum inside the region) is under ``radius``."""
    pick = np.zeros(int(ids.max()) + 1, dtype=np.bool_)
    pick[ids] = True
    box = _boxes(labels, pick)
    out = []
    for i in ids.tolist():
        r0, r1, c0, c1 = box[i]
        if r1 < 0:  # no pixel
            continue
        inside = np.pad(labels[r0:r1, c0:c1] == i, 1)
        if float(ndimage.distance_transform_edt(inside).max()) < radius:
            out.append(i)
    return np.array(out, dtype=np.int64)
