"""Numba kernels on the flat half-edge arrays used by construction and checks.

They take arrays, never handles, and return codes rather than raising, so the
Python layer can phrase the error and keep the mesh untouched.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def label_cycles(nxt, start_label, labels):
    """Label every unlabelled half-edge in ``nxt``'s cycles; returns the count.

    ``labels[h] == -1`` marks half-edges to label; the cycles found get labels
    ``start_label, start_label + 1, ...`` in order of their smallest member.
    Returns the number of new labels, or ``-(h + 1)`` when the cycle through
    ``h`` does not close within ``len(nxt)`` steps.
    """
    nh = nxt.shape[0]
    lab = start_label
    for h0 in range(nh):
        if labels[h0] != -1:
            continue
        h = h0
        steps = 0
        while True:
            labels[h] = lab
            h = nxt[h]
            steps += 1
            if h == h0:
                break
            if h < 0 or steps > nh or labels[h] != -1:
                return -(h0 + 1)
        lab += 1
    return lab - start_label


@njit(cache=True)
def cycle_lengths(nxt, he_bubble, b_halfedge):
    """Number of half-edges in each face's cycle (0 for dead faces, -1 if open)."""
    nb = b_halfedge.shape[0]
    out = np.zeros(nb, dtype=np.int64)
    nh = nxt.shape[0]
    for b in range(nb):
        h0 = b_halfedge[b]
        if h0 < 0:
            continue
        h = h0
        n = 0
        while True:
            n += 1
            h = nxt[h]
            if h == h0:
                break
            if h < 0 or n > nh:
                n = -1
                break
        out[b] = n
    return out


@njit(cache=True)
def vertex_degrees(he_origin, nv):
    """Number of outgoing (alive) half-edges at every vertex."""
    deg = np.zeros(nv, dtype=np.int64)
    for h in range(he_origin.shape[0]):
        v = he_origin[h]
        if v >= 0:
            deg[v] += 1
    return deg


@njit(cache=True)
def check_arrays(he_origin, he_next, he_prev, he_bubble, v_halfedge, b_halfedge):
    """First broken combinatorial invariant as ``(code, element)``; ``(0, -1)`` if none.

    Codes: 1 next out of range or dead; 2 prev is not next's inverse; 3 face
    differs along a ``next`` step; 4 origin inconsistent with ``prev``/twin
    (``origin[next[h]] != origin[twin(h)]``); 5 vertex halfedge not outgoing;
    6 bubble halfedge not on that bubble; 7 half-edge alive but twin dead;
    8 film is a loop (both ends at one vertex); 9 face cycle does not close;
    10 vertex of an alive half-edge is dead; 11 face of an alive half-edge is dead.
    """
    nh = he_origin.shape[0]
    nv = v_halfedge.shape[0]
    nb = b_halfedge.shape[0]
    for h in range(nh):
        if he_origin[h] < 0:
            if he_origin[h ^ 1] >= 0:
                return 7, h
            continue
        if he_origin[h ^ 1] < 0:
            return 7, h
        v = he_origin[h]
        if v >= nv or v_halfedge[v] < 0:
            return 10, h
        if he_origin[h ^ 1] == v:
            return 8, h >> 1
        n = he_next[h]
        if n < 0 or n >= nh or he_origin[n] < 0:
            return 1, h
        if he_prev[n] != h:
            return 2, h
        if he_bubble[n] != he_bubble[h]:
            return 3, h
        if he_origin[n] != he_origin[h ^ 1]:
            return 4, h
        fb = he_bubble[h]
        if fb < 0 or fb >= nb or b_halfedge[fb] < 0:
            return 11, h
    for v in range(nv):
        h = v_halfedge[v]
        if h < 0:
            continue
        if h >= nh or he_origin[h] != v:
            return 5, v
    for b in range(nb):
        h0 = b_halfedge[b]
        if h0 < 0:
            continue
        if h0 >= nh or he_bubble[h0] != b or he_origin[h0] < 0:
            return 6, b
        h = h0
        n = 0
        while True:
            h = he_next[h]
            n += 1
            if h == h0:
                break
            if n > nh:
                return 9, b
    return 0, -1


@njit(cache=True)
def count_face_cycles(he_origin, he_next, he_bubble, nb):
    """For each face, how many distinct ``next`` cycles carry its id (must be 1)."""
    nh = he_origin.shape[0]
    seen = np.zeros(nh, dtype=np.bool_)
    count = np.zeros(nb, dtype=np.int64)
    for h0 in range(nh):
        if he_origin[h0] < 0 or seen[h0]:
            continue
        count[he_bubble[h0]] += 1
        h = h0
        while not seen[h]:
            seen[h] = True
            h = he_next[h]
    return count


@njit(cache=True)
def vertex_rings_ok(he_origin, he_next, v_halfedge, degree):
    """Check the fan around every vertex closes and visits all its half-edges.

    Walking ``h -> next[twin(h)]`` (twin(h) ends at v, so its next leaves v)
    must return to the start after exactly ``degree[v]`` steps; returns the
    first vertex where it does not, or -1.
    """
    for v in range(v_halfedge.shape[0]):
        h0 = v_halfedge[v]
        if h0 < 0:
            continue
        h = h0
        n = 0
        while True:
            h = he_next[h ^ 1]
            n += 1
            if h == h0 or n > degree[v]:
                break
        if h != h0 or n != degree[v]:
            return v
    return -1
