"""T1 events from tracked bubble adjacency (SI "Methods for T1 Transition Identification").

A T1 is a pair of bubbles (a, b) that stops sharing a film while the two
bubbles (c, d) on either side of it start to share one, each of c, d having
touched both a and b before and after. Candidate events are changes of the
adjacency between consecutive frames, possibly spread over a few frames (a
four-fold vertex in between); the paper's filter keeps an event only when the
four bubbles are all present for ``persistence`` frames before and after it and
the swap itself persists: (a, b) adjacent and (c, d) apart for ``persistence``
frames before, the reverse for ``persistence`` frames after. Segmentation
flicker (a film lost for a frame and found again) fails the filter, and so does
a change that alters the four bubbles' areas by more than a factor (a T1
conserves each bubble's gas; segmentation artefacts do not), and a swap undone
within a few frames.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

Pair = tuple[int, int]


def _pair(a: int, b: int) -> Pair:
    return (a, b) if a < b else (b, a)


def detect_t1(
    adjacency: Sequence[set[Pair]],
    present: Sequence[set[int]],
    positions: Sequence[dict[int, np.ndarray]],
    *,
    uncertain: Sequence[set[Pair]] | None = None,
    areas: Sequence[dict[int, float]] | None = None,
    persistence: int = 2,
    window: int = 2,
    max_area_ratio: float = 1.6,
    min_area: float = 0.0,
    reversal_gap: int | None = None,
) -> list[dict]:
    """T1 events of a tracked sequence.

    Parameters
    ----------
    adjacency : per frame, the set of bubble-id pairs ``(i, j)``, ``i < j``, sharing a film
    present : per frame, the set of bubble ids found
    positions : per frame, bubble id -> centroid (x, y) in px
    uncertain : per frame, pairs whose contact is below the resolution (a four-fold vertex);
        such a pair keeps its state of the previous frame, so a four-fold vertex resolved one
        way and then the other is not a T1, while a T1 passing through one is found once.
    areas : per frame, bubble id -> area (px^2), optional
        With it, an event also needs each of the four bubbles to keep its area within a
        factor ``max_area_ratio`` across the event (gas is conserved in a T1; a sliver between
        doubled film images or a bubble merged by a missed film changes area far more), and
        each to have at least ``min_area`` px^2 (fragments of segmentation are not bubbles).
    persistence : int
        Frames each side of the event over which the four bubbles and the swapped
        contacts must persist (the paper's filter); events closer than this to either
        end of the sequence cannot be confirmed and are not reported.
    window : int
        Largest number of frames between losing (a, b) and gaining (c, d).
    reversal_gap : int, optional
        A swap undone (the reverse swap of the same four bubbles) within this many frames,
        default ``2 * persistence``, is segmentation flicker: neither is reported.

    Returns
    -------
    list of dict
        One per event, in frame order: ``frame`` (first frame of the new topology),
        ``lost`` (a, b), ``gained`` (c, d), ``xy`` (mean centroid of the four bubbles in that frame).
    """
    nt = len(adjacency)
    if uncertain is not None:
        eff = [set(adjacency[0]) - uncertain[0]]
        for k in range(1, nt):
            eff.append((set(adjacency[k]) - uncertain[k]) | (eff[-1] & uncertain[k]))
        adjacency = eff
    nbrs: list[dict[int, set[int]]] = []
    for adj in adjacency:
        nb: dict[int, set[int]] = {}
        for i, j in adj:
            nb.setdefault(i, set()).add(j)
            nb.setdefault(j, set()).add(i)
        nbrs.append(nb)
    lost: list[set[Pair]] = [set()] + [adjacency[k - 1] - adjacency[k] for k in range(1, nt)]
    gained: list[set[Pair]] = [set()] + [adjacency[k] - adjacency[k - 1] for k in range(1, nt)]
    events = []
    used: set[tuple[int, Pair]] = set()
    for k in range(1, nt):
        for c, d in sorted(gained[k]):
            best = None
            for k2 in range(max(1, k - window), min(nt - 1, k + window) + 1):
                for a, b in sorted(lost[k2]):
                    if {a, b} & {c, d} or (k2, (a, b)) in used:
                        continue
                    k0, k1 = min(k, k2), max(k, k2)
                    before, after = nbrs[k0 - 1], nbrs[k1]
                    if not (
                        {c, d} <= before.get(a, set())
                        and {c, d} <= before.get(b, set())
                        and {a, b} <= after.get(c, set())
                        and {a, b} <= after.get(d, set())
                    ):
                        continue
                    if best is None or abs(k2 - k) < abs(best[0] - k):
                        best = (k2, (a, b))
            if best is None:
                continue
            k2, (a, b) = best
            k0, k1 = min(k, k2), max(k, k2)
            lo, hi = k0 - persistence, k1 + persistence
            if lo < 0 or hi > nt:
                continue
            four = {a, b, c, d}
            if not all(four <= present[t] for t in range(lo, hi)):
                continue
            if not all((a, b) in adjacency[t] and (c, d) not in adjacency[t] for t in range(lo, k0)):
                continue
            if not all((c, d) in adjacency[t] and (a, b) not in adjacency[t] for t in range(k1, hi)):
                continue
            area_ok = areas is None or all(
                1.0 / max_area_ratio <= areas[k1][i] / areas[k0 - 1][i] <= max_area_ratio
                and min(areas[k1][i], areas[k0 - 1][i]) >= min_area
                for i in four
            )
            used.add(best)
            xy = np.mean([positions[k1][i] for i in four], axis=0)
            events.append({"frame": k1, "lost": (a, b), "gained": (c, d), "xy": xy, "_ok": area_ok})
    # a swap undone within ``reversal_gap`` frames is flicker, both ways
    gap = 2 * persistence if reversal_gap is None else reversal_gap
    undone = set()
    for i, e in enumerate(events):
        for j, f in enumerate(events):
            if j > i and f["lost"] == e["gained"] and f["gained"] == e["lost"] and abs(f["frame"] - e["frame"]) <= gap:
                undone |= {i, j}
    events = [{k: v for k, v in e.items() if k != "_ok"} for i, e in enumerate(events) if e["_ok"] and i not in undone]
    events.sort(key=lambda e: (e["frame"], e["lost"]))
    return events


def t1_arrays(events: list[dict], times: np.ndarray, films: Sequence[int] | None = None) -> dict[str, np.ndarray]:
    """The events as the trajectory's ``t1`` dict of arrays (``time, cycle, phase, film, lost, gained, xy``)."""
    n = len(events)
    return {
        "time": np.array([times[e["frame"]] for e in events], dtype=np.float64),
        "cycle": np.full(n, -1, dtype=np.int64),
        "phase": np.full(n, -1, dtype=np.int8),
        "film": np.full(n, -1, dtype=np.int64) if films is None else np.asarray(films, dtype=np.int64),
        "lost": np.array([e["lost"] for e in events], dtype=np.int64).reshape(n, 2),
        "gained": np.array([e["gained"] for e in events], dtype=np.int64).reshape(n, 2),
        "xy": np.array([e["xy"] for e in events], dtype=np.float64).reshape(n, 2),
    }
