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
    sign = (mesh.he_bubble[2 * films][None, :] == bub[:, None]) * 1.0 - (
        mesh.he_bubble[2 * films + 1][None, :] == bub[:, None])  # fmt: skip
    chord, theta = np.zeros(mesh.height.size), np.zeros(mesh.height.size)
    area = np.zeros(mesh.b_halfedge.size)
    xy = np.nan_to_num(mesh.xy)
    err = np.inf
    for _ in range(iters + 1):
        geometry(xy, mesh.he_origin, mesh.he_bubble, mesh.height, chord, theta, area)
        err = float(np.max(np.abs(area[bub] - goal) / goal))
        if err <= rtol:
            break
        c = chord[films]
        jac = sign * np.array([chord[f] * seg_dh(theta[f]) for f in films])[None, :]
        du, *_ = np.linalg.lstsq(jac * c[None, :], goal - area[bub], rcond=None)  # dh = c du
        mesh.height[films] += c * du
    return err
