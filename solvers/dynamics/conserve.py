"""Keep the gas's volumes through a topology change: bubble areas restored by the smallest change of film heights.

A T1 replaces a short film by a straight one of another length, rotated by 90 degrees: its two
vertices jump by about half the new length across the films that meet there, which moves the
area ``~ c * t1_new_length / 2`` (c a neighbouring film's chord) between the four faces around
it, 3-6 % of a 5 mm bubble at the default lengths (measured in driven runs). At 1 atm that is a
pressure jump of kPa, a hundred times the Laplace pressures, and the foam would answer with a
pressure transient of ~1e-4 s at up to metres per second: physical for a sudden area change, but
not what a T1 is (the films rearrange at constant volumes). :func:`restore_areas` undoes it
before the integration goes on, bending only the films among the four faces (their union keeps
its area through the T1), so no other bubble's area or pressure moves.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import splu

from foammesh import FoamMesh
from solvers.dynamics.forces import geometry, seg_dh


def restore_areas(mesh: FoamMesh, bubbles, target, *, within=None, iters: int = 8, rtol: float = 1e-12) -> float:
    """Adjust the heights of the films around ``bubbles`` so their areas equal ``target`` (m^2).

    The change of heights is the smallest (least squares) that meets the areas to
    first order (the arc geometry's exact area derivative, as in
    :func:`solvers.dynamics.stiff.area_gradient`), iterated (Gauss-Newton) until the
    largest relative area error is below ``rtol``. Films facing only other bubbles, vertex positions and topology
    are left alone. Dead or exterior faces in ``bubbles`` are ignored.

    Parameters
    ----------
    within : sequence of int, optional
        Faces (bubbles or exterior faces) of a local change, e.g. the four of a T1, which
        moves area only among them. Then the bubbles in ``bubbles`` and their neighbouring
        bubbles (held at their present areas) are the constrained set, and only films both
        of whose sides are in it (or in ``within``) are re-bent: no bubble outside changes its
        area, and the bend is shared by about twenty films rather than the four or five among
        the faces alone (which at a T1 next to sub-millimetre films bends a film by a third of
        its chord and makes films cross). Without ``within`` the films the bubbles share with
        their neighbours bend with nothing holding the neighbours: each neighbour's area moves
        (0.4-1 % at a T1 with the default lengths, a ~10^3 Pa pressure jump at 1 atm). If the
        local films cannot meet the areas (error above 1e-9), all films around ``bubbles`` are
        used, as without ``within``.

    The least-squares change is weighted by chord: it minimises ``sum (dh / c)^2``, so a short
    film takes a bend in proportion to its length.

    Returns
    -------
    float
        The largest relative area error left.
    """
    nb = mesh.n_bubble_slots
    pairs = [(int(b), float(a)) for b, a in zip(bubbles, target, strict=True)
             if 0 <= b < nb and mesh.b_halfedge[b] >= 0]  # fmt: skip
    if not pairs:
        return 0.0
    bub = np.array([b for b, _ in pairs])
    goal = np.array([a for _, a in pairs])
    films = np.unique(np.flatnonzero(np.isin(mesh.he_bubble, bub)) >> 1)
    films = films[mesh.he_origin[2 * films] >= 0]
    if within is not None:
        area = mesh.face_areas()
        ring = np.setdiff1d(np.r_[mesh.he_bubble[2 * films], mesh.he_bubble[2 * films + 1]], bub)  # the neighbours
        ring = ring[(ring < nb) & (mesh.b_halfedge[ring] >= 0)]
        held = np.r_[bub, ring]
        faces = np.r_[held, np.asarray(list(within), dtype=np.int64)]
        local = np.unique(np.flatnonzero(np.isin(mesh.he_bubble, held)) >> 1)
        local = local[mesh.he_origin[2 * local] >= 0]
        local = local[np.isin(mesh.he_bubble[2 * local], faces) & np.isin(mesh.he_bubble[2 * local + 1], faces)]
        h0 = mesh.height.copy()
        err = _solve(mesh, held, np.r_[goal, area[ring]], local, iters, rtol)
        if err <= 1e-9:
            return err
        mesh.height[:] = h0
    return _solve(mesh, bub, goal, films, iters, rtol)


def _solve(mesh: FoamMesh, bub: np.ndarray, goal: np.ndarray, films: np.ndarray, iters: int, rtol: float) -> float:
    """Gauss-Newton on the heights of ``films`` for the areas ``goal`` of bubbles ``bub``."""
    # d area / d height of each (bubble, film): +c seg_dh(theta) on the face of half-edge 2f, minus on the other.
    row = np.full(mesh.b_halfedge.size, -1, dtype=np.int64)
    row[bub] = np.arange(bub.size)
    r0, r1 = row[mesh.he_bubble[2 * films]], row[mesh.he_bubble[2 * films + 1]]
    same = r0 == r1  # a film with one bubble on both sides moves no area
    r0, r1 = np.where(same, -1, r0), np.where(same, -1, r1)
    blocks = _blocks(bub.size, r0, r1)
    chord, theta = np.zeros(mesh.height.size), np.zeros(mesh.height.size)
    area = np.zeros(mesh.b_halfedge.size)
    xy = np.nan_to_num(mesh.xy)
    slope = np.empty(films.size)
    err = np.inf
    for _ in range(iters + 1):
        geometry(xy, mesh.he_origin, mesh.he_bubble, mesh.height, chord, theta, area)
        err = float(np.max(np.abs(area[bub] - goal) / goal))
        if err <= rtol:
            break
        c = chord[films]
        _height_slopes(chord, theta, films, slope)
        du = _min_norm(blocks, r0, r1, slope * c, goal - area[bub])  # dh = c du
        mesh.height[films] += c * du
    return err


@njit(cache=True)
def _height_slopes(chord: np.ndarray, theta: np.ndarray, films: np.ndarray, out: np.ndarray) -> None:
    """``d A / d h = c seg_dh(theta)`` (m) of every film of ``films`` into ``out``."""
    for i in range(films.size):
        out[i] = chord[films[i]] * seg_dh(theta[films[i]])


#: Rows of a block above which its least-norm change is found from the normal equations (sparse) rather than by
#: a dense SVD.
DENSE_ROWS = 400


def _blocks(m: int, r0: np.ndarray, r1: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """The independent blocks of the area equations: ``(rows, columns)`` of every connected set of bubbles.

    Rows are bubbles (0..m-1), columns films with sides ``r0``, ``r1`` (-1: a face outside the
    equations); two bubbles are in one block when a film joins them. A batch of T1s far
    apart gives one small block each, which are solved apart (the same least-norm change).
    """
    both = (r0 >= 0) & (r1 >= 0)
    graph = sp.coo_matrix((np.ones(int(both.sum())), (r0[both], r1[both])), shape=(m, m))
    k, label = connected_components(graph, directed=False)
    col = np.where((r0 >= 0) | (r1 >= 0), label[np.maximum(r0, r1)], k)  # k: in no equation
    rows = np.argsort(label, kind="stable")
    cols = np.argsort(col, kind="stable")[: int(np.sum(col < k))]
    rcut = np.searchsorted(label[rows], np.arange(1, k))
    ccut = np.searchsorted(col[cols], np.arange(1, k))
    return list(zip(np.split(rows, rcut), np.split(cols, ccut), strict=True))


def _min_norm(blocks: list[tuple[np.ndarray, np.ndarray]], r0: np.ndarray, r1: np.ndarray, v: np.ndarray,
              rhs: np.ndarray) -> np.ndarray:  # fmt: skip
    """The least-norm least-squares ``x`` of ``A x = rhs``, ``A[r0[j], j] = v[j]``, ``A[r1[j], j] = -v[j]``.

    Block by block (:func:`_blocks`): a dense SVD (``numpy.linalg.lstsq``) up to :data:`DENSE_ROWS`
    rows; above, ``x = A^T y`` with ``A A^T y = rhs`` (sparse LU). A block whose every film has
    a bubble of the block on both sides moves no area out of it (its rows sum to zero): its
    right-hand side is taken without its mean (the least-squares part) and ``y`` is held at 0 on
    its first row, which leaves ``A^T y`` unchanged.
    """
    x = np.zeros(v.size)
    where = np.full(r0.size, -1, dtype=np.int64)
    at = np.full(rhs.size, -1, dtype=np.int64)
    for rows, cols in blocks:
        at[rows] = np.arange(rows.size)
        where[cols] = np.arange(cols.size)
        a0, a1 = r0[cols], r1[cols]
        i = np.r_[at[a0[a0 >= 0]], at[a1[a1 >= 0]]]
        j = np.r_[where[cols[a0 >= 0]], where[cols[a1 >= 0]]]
        val = np.r_[v[cols[a0 >= 0]], -v[cols[a1 >= 0]]]
        b = rhs[rows]
        if rows.size <= DENSE_ROWS:
            a = np.zeros((rows.size, cols.size))
            a[i, j] = val
            x[cols] = np.linalg.lstsq(a, b, rcond=None)[0]
            continue
        a = sp.csr_matrix((val, (i, j)), shape=(rows.size, cols.size))
        if np.all((a0 >= 0) & (a1 >= 0)):
            a, b = a[1:], (b - b.mean())[1:]
        y = splu((a @ a.T).tocsc(), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True}).solve(b)
        x[cols] = a.T @ y
    return x
