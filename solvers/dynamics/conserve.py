"""Keep the gas's volumes through a topology change: bubble areas restored by the smallest change of film heights.

A T1 replaces a short film by a straight one of another length, which moves
area between the four bubbles around it (~1e-3 of a bubble's area at the default
T1 lengths). At 1 atm that is a pressure jump of ~100 Pa, ten times the Laplace
pressures, and the foam answers with a pressure transient of ~1e-4 s at up to
metres per second: physical for a sudden area change, but not what a T1 is (the
films rearrange at constant volumes). :func:`restore_areas` undoes it before the
integration goes on.
"""

from __future__ import annotations

import numpy as np

from foammesh import FoamMesh
from solvers.dynamics.forces import geometry, seg_dh


def restore_areas(mesh: FoamMesh, bubbles, target, *, iters: int = 4, rtol: float = 1e-12) -> float:
    """Adjust the heights of the films around ``bubbles`` so their areas equal ``target`` (m^2).

    The change of heights is the smallest (least squares) that meets the areas to
    first order (the arc geometry's exact area derivative, as in
    :func:`solvers.dynamics.stiff.area_gradient`), iterated (Gauss-Newton) until the
    largest relative area error is below ``rtol``. Films facing only other bubbles, vertex positions and topology
    are left alone. Dead or exterior faces in ``bubbles`` are ignored.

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
        jac = sign * np.array([chord[f] * seg_dh(theta[f]) for f in films])[None, :]
        dh, *_ = np.linalg.lstsq(jac, goal - area[bub], rcond=None)
        mesh.height[films] += dh
    return err
