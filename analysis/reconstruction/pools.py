"""Liquid pools in a dry foam: a connected body of liquid cells is cut out, liquid spread between bubbles refused.

A cell without gas (:func:`analysis.reconstruction.gas.gas_levels`) is liquid that the watershed cut
into a cell. Where it lies tells a dry foam with a pool from a wet foam:

- a **pool** (liquid gathered in one place: a puddle on the plate, a drop, a wide Plateau border at
  the liquid interface) is one connected body: its cells touch each other, and the foam around it is
  dry. The bubbles on its rim are not bounded by films all round: on the pool's side their cell runs
  into the liquid, so a share of the cell that no film explains is liquid (:attr:`Segmentation.liquid
  <analysis.reconstruction.segmentation.Segmentation>` over :data:`MAX_RIM_LIQUID`). The pool (its cells
  without gas and, within :data:`RIM_STEPS` contacts of them, those rim cells) is left out of the
  mesh and reported (``stats["n_pool"]``, ``stats["pool_px"]``, ``stats["pool_box"]``);
- a **wet foam** (liquid between all the bubbles) puts its liquid cells everywhere, between bubbles
  that are themselves round and separated: they make dozens to hundreds of small bodies, not one.
  With its :data:`MAX_POOLS` largest bodies set aside it still holds more liquid off the films or
  more cells without gas than a dry foam (:func:`~analysis.reconstruction.film_network.check_film_network`)
  and is refused.

Measured: a rendered dry foam (34 px bubbles, 3 px films) with a textured pool painted at 0.4-0.5
of the gas level, 1.2-2.4 bubble diameters in radius, was refused (1.1-2.9% of its cells liquid off
the films) and is now reconstructed with 4-15 cells set aside, every bubble a diameter clear of the
pool found, none in it; a pool of 1-2 diameters pasted into a development frame likewise (5-14
cells). The development frames with their test region: pools of 8 and 4 cells in the wet bottom
row of frames 7 and 9 (one cell without gas there), none elsewhere. Still refused: the sparkling-wine
frames 041, 060, 077 (1.9%, 1.1%, 4.9% liquid off the films once their two largest bodies are set
aside), 060's top-left quarter (16.7% of its cells without gas; its largest body 19 cells) and 060 at
x0.25 (2.6%). One pass over the labels (numba) for the cells' contacts, each pair kept once as it is found
(a small table of each cell's larger neighbours) instead of one code per line pixel sorted afterwards: 19 CPU ms
on the 2048^2 bench frame (57 ms before), 2.2 ms on a 768^2 development frame (5.7 ms; one core, load 8).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from analysis.reconstruction.components import labels_extent

#: Least share of a cell that is liquid off the films (:attr:`Segmentation.liquid
#: <analysis.reconstruction.segmentation.Segmentation>`) for a cell touching a pool to be taken as part of it
#: (a bubble whose cell runs into the liquid). Measured: rendered dry foams 0 (films 1-6 px, bidisperse,
#: 34 and 68 px bubbles), the development frames' dry foam above the wet bottom row under 0.02; the
#: bubbles on the rim of a pool painted into a rendered foam 0.05-0.23.
MAX_RIM_LIQUID = 0.05


#: Most connected bodies of liquid set aside as pools: a puddle, and the wet row at a foam's liquid
#: interface beside it. A wet foam's liquid lies in dozens to hundreds of bodies (the sparkling-wine frames).
MAX_POOLS = 2

#: Contacts from a cell without gas within which a cell of its body (liquid off the films) belongs to its pool.
RIM_STEPS = 2


#: Larger neighbours of a label held in its row of the contacts' table; more go to an overflow list.
_TABLE = 16


@njit(cache=True)
def _add_pair(seen, cnt, extra, a, b, n):  # pragma: no cover - numba
    """Note the pair ``a < b`` once: in ``a``'s row of ``seen`` (``cnt[a]`` used), else (the row full) its code
    ``a * (n + 1) + b`` appended to ``extra``, where it may repeat."""
    m = cnt[a]
    for j in range(min(m, _TABLE)):
        if seen[a, j] == b:
            return
    if m < _TABLE:
        seen[a, m] = b
        cnt[a] = m + 1
    else:
        extra.append(a * (n + 1) + b)


@njit(cache=True)
def _contacts(labels: np.ndarray, n: int) -> np.ndarray:  # pragma: no cover - numba
    """Codes ``a * (n + 1) + b`` (a < b) of the label pairs that touch: across a watershed-line pixel (in its
    3x3 neighbourhood) or side by side. Each pair is kept once in a table of each label's larger neighbours
    (a cell has a few), so the caller sorts about as many codes as there are pairs, not one per line pixel
    (a 2048^2 frame of 5000 cells: 15000 pairs, 2.0 M contacts); pairs past a row's :data:`_TABLE` may repeat."""
    rows, cols = labels.shape
    seen = np.zeros((n + 1, _TABLE), np.int32)
    cnt = np.zeros(n + 1, np.int64)
    extra = [np.int64(0) for _ in range(0)]
    nb = np.empty(8, np.int64)
    last_a, last_b = np.int64(-1), np.int64(-1)
    for r in range(rows):
        for c in range(cols):
            v = labels[r, c]
            if v == 0:
                k = 0  # the distinct labels around the line pixel
                for dr in range(-1, 2):
                    for dc in range(-1, 2):
                        rr, cc = r + dr, c + dc
                        if (dr != 0 or dc != 0) and 0 <= rr < rows and 0 <= cc < cols:
                            w = labels[rr, cc]
                            if w > 0:
                                new = True
                                for i in range(k):
                                    if nb[i] == w:
                                        new = False
                                if new:
                                    nb[k] = w
                                    k += 1
                for i in range(k):
                    for j in range(i + 1, k):
                        a, b = min(nb[i], nb[j]), max(nb[i], nb[j])
                        if a != last_a or b != last_b:  # the line's next pixel mostly sees the same pair
                            _add_pair(seen, cnt, extra, a, b, n)
                            last_a, last_b = a, b
            elif v > 0:
                if c + 1 < cols and labels[r, c + 1] > 0 and labels[r, c + 1] != v:
                    w = labels[r, c + 1]
                    _add_pair(seen, cnt, extra, min(v, w), max(v, w), n)
                if r + 1 < rows and labels[r + 1, c] > 0 and labels[r + 1, c] != v:
                    w = labels[r + 1, c]
                    _add_pair(seen, cnt, extra, min(v, w), max(v, w), n)
    total = len(extra)
    for a in range(n + 1):
        total += min(cnt[a], _TABLE)
    res = np.empty(total, np.int64)
    k = 0
    for a in range(n + 1):
        for j in range(min(cnt[a], _TABLE)):
            res[k] = a * (n + 1) + seen[a, j]
            k += 1
    for i in range(len(extra)):
        res[k + i] = extra[i]
    return res


def touching(labels: np.ndarray, n: int) -> np.ndarray:
    """The pairs ``(a, b)``, ``a < b``, of labels 1..n of ``labels`` (0 lines, -1 outside) that share a line.

    Returns
    -------
    (m, 2) int64
        Each touching pair once.
    """
    codes = np.unique(_contacts(np.ascontiguousarray(labels, dtype=np.int32), int(n)))
    return np.column_stack([codes // (n + 1), codes % (n + 1)])


def liquid_shares(
    no_gas: np.ndarray, liquid: np.ndarray, area: np.ndarray, whole: np.ndarray, out: np.ndarray
) -> tuple[float, float]:
    """The share of the whole cells' area (not ``out``, nor without gas) that is liquid off the films, and the
    share of the whole cells (not ``out``) without gas, of all whole cells."""
    ok = whole & ~out & ~no_gas
    ok[0] = False
    cells = float(area[ok].sum())
    off = float((liquid[ok] * area[ok]).sum()) / cells if cells > 0 else 0.0
    n_whole = int(whole[1:].sum())
    return off, (int((no_gas & whole & ~out)[1:].sum()) / n_whole if n_whole else 0.0)


def liquid_pools(
    labels: np.ndarray,
    no_gas: np.ndarray,
    liquid: np.ndarray,
    area: np.ndarray,
    whole: np.ndarray,
    *,
    max_liquid: float,
    max_no_gas: float,
) -> tuple[np.ndarray, dict[str, Any]]:
    """The frame's liquid pools: the fewest connected bodies of liquid cells (at most :data:`MAX_POOLS`)
    without which the rest is a dry foam.

    A frame whose whole cells hold more liquid off the films than ``max_liquid`` (a share of their
    area) or more cells without gas than ``max_no_gas`` (a share of the cells) is wet unless its
    liquid lies in one place: the whole cells without gas or with more than :data:`MAX_RIM_LIQUID`
    liquid off the films, joined where they share a line, make bodies; the bodies holding most liquid
    (area off the films plus the cells without gas) are set aside, largest first, until the rest passes
    both limits. A dry frame sets none aside.

    Parameters
    ----------
    labels : (rows, cols) int
        Labels 1..n (0 on the watershed lines, -1 outside the region of interest).
    no_gas : (n + 1,) bool
        Cells without gas.
    liquid : (n + 1,) float
        Share of each cell that is liquid off the films (0..1).
    area : (n + 1,) float
        Cell areas (px^2).
    whole : (n + 1,) bool
        Whole cells (not cut by the border, not oversize).
    max_liquid, max_no_gas : float
        The dry foam's limits (shares, 0..1).

    Returns
    -------
    pool : (n + 1,) bool
        The cells set aside; all False when the frame passes as it is or when :data:`MAX_POOLS` bodies
        do not make it pass (a wet foam: the caller refuses it).
    stats : dict
        ``off_film_liquid`` and ``no_gas_share`` of the cells left (of all whole cells when no pool
        helps), ``n_pool`` (cells set aside), ``pool_px`` (their area, px^2), ``pool_box``
        (``(x0, y0, x1, y1)`` px, ends exclusive; None without a pool).
    """
    n = no_gas.shape[0] - 1
    wet = whole & (no_gas | (liquid > MAX_RIM_LIQUID))
    wet[0] = False
    pool = np.zeros(n + 1, dtype=bool)
    off, share = liquid_shares(no_gas, liquid, area, whole, pool)
    stats: dict[str, Any] = {"off_film_liquid": off, "no_gas_share": share, "n_pool": 0, "pool_px": 0, "pool_box": None}
    if not wet.any():
        return pool, stats
    pairs = touching(labels, n)
    both = pairs[wet[pairs[:, 0]] & wet[pairs[:, 1]]]
    graph = coo_matrix((np.ones(both.shape[0]), (both[:, 0], both[:, 1])), shape=(n + 1, n + 1)).tocsr()
    _, comp = connected_components(graph, directed=False)
    dry = no_gas & whole
    if dry.any():
        # the body holding most cells without gas: those cells, and the body's cells within RIM_STEPS contacts
        # of them (a dry foam's wet row that the body reaches is not the pool's)
        body = comp == int(np.bincount(comp[dry]).argmax())
        pool = dry & body
        for _ in range(RIM_STEPS):
            pool |= body & wet & ((graph @ pool.astype(np.float64)) > 0)
    off, share = liquid_shares(no_gas, liquid, area, whole, pool)
    if off > max_liquid or share > max_no_gas:
        # still wet: the bodies holding most liquid (off the films, and cells without gas) set aside, largest first
        content = np.bincount(comp[wet], weights=(liquid * area + area * no_gas)[wet], minlength=comp.max() + 1)
        for body_id in np.argsort(-content, kind="stable")[:MAX_POOLS]:
            pool |= wet & (comp == body_id)
            off, share = liquid_shares(no_gas, liquid, area, whole, pool)
            if off <= max_liquid and share <= max_no_gas:
                break
        else:
            return np.zeros(n + 1, dtype=bool), stats  # a wet foam: the caller refuses it on the whole cells
    if pool.any():
        px, box = labels_extent(labels, pool)
        stats.update(off_film_liquid=off, no_gas_share=share, n_pool=int(pool.sum()), pool_px=px, pool_box=box)
    return pool, stats
