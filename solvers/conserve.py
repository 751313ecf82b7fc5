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


def restore_areas(mesh: FoamMesh, bubbles, target, *, iters: int = 4, rtol: float = 1e-12) -> float:
    """Adjust the heights of the films around ``bubbles`` so their areas equal ``target`` (m^2).

    The change of heights is the smallest (least squares) that meets the areas to
    first order, iterated (Gauss-Newton) until the largest relative area error is
    below ``rtol``. Films facing only other bubbles, vertex positions and topology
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
    faces = mesh.he_bubble
    films = np.unique(np.flatnonzero(np.isin(faces, bub)) >> 1)
    films = films[mesh.he_origin[2 * films] >= 0]
    err = np.inf
    for _ in range(iters + 1):
        area = mesh.bubble_areas()[bub]
        err = float(np.max(np.abs(area - goal) / goal))
        if err <= rtol:
            break
        # d area / d height, by the arc geometry's own differences (a few films: exact enough for Gauss-Newton).
        step = 1e-9 * max(1.0, float(np.sqrt(np.mean(goal))) / 1e-3)
        jac = np.empty((bub.size, films.size))
        for k, f in enumerate(films):
            h0 = mesh.height[f]
            mesh.height[f] = h0 + step
            up = mesh.bubble_areas()[bub]
            mesh.height[f] = h0 - step
            down = mesh.bubble_areas()[bub]
            mesh.height[f] = h0
            jac[:, k] = (up - down) / (2 * step)
        dh, *_ = np.linalg.lstsq(jac, goal - area, rcond=None)
        mesh.height[films] += dh
    return err
