"""Reversible and irreversible T1s: which events of a log undo one another within a cycle.

A T1 is identified by the two bubbles that lose contact (``lost``) and the two that gain it
(``gained``), so the classification works on simulated and on reconstructed events alike.
Within one cycle, an event that swaps back what an earlier event of the same cycle swapped (its
lost pair is the earlier one's gained pair and vice versa) *undoes* it: both events are
**reversible** (the paper's "flip into one connectivity state upon inflation and then back to
the original state upon deflation"). Every other event is **irreversible**: it changes the
topology between the cycle's start and its end.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np


def _key(pair: Any) -> tuple[int, int]:
    a, b = int(pair[0]), int(pair[1])
    return (a, b) if a <= b else (b, a)


def reversible_mask(t1: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """``(reversible (n,) bool, partner (n,) int)`` for the events in ``t1``.

    Parameters
    ----------
    t1 : mapping
        ``time`` (n,) in s, ``cycle`` (n,) int, ``lost`` (n, 2) and ``gained`` (n, 2) bubble ids.

    Returns
    -------
    reversible, partner : numpy.ndarray
        An event undone later in the same cycle and the event that undoes it are reversible
        and each other's partner (-1 for none). Events are matched in time order, each undo
        taking the latest open event it reverses.
    """
    n = len(t1["time"])
    rev = np.zeros(n, dtype=bool)
    partner = np.full(n, -1, dtype=np.int64)
    order = np.lexsort((np.arange(n), np.asarray(t1["time"]), np.asarray(t1["cycle"])))
    open_: dict[tuple[int, tuple[int, int], tuple[int, int]], list[int]] = {}
    for e in order:
        c = int(t1["cycle"][e])
        lost, gained = _key(t1["lost"][e]), _key(t1["gained"][e])
        stack = open_.get((c, gained, lost))
        if stack:
            o = stack.pop()
            rev[e] = rev[o] = True
            partner[e], partner[o] = o, e
        else:
            open_.setdefault((c, lost, gained), []).append(int(e))
    return rev, partner
