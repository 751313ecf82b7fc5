"""Gas diffusion through the films: the fluxes, their bookkeeping, and von Neumann's rate.

Gas crosses a film from the bubble of higher pressure to the one of lower pressure
(Princen and Mason's film permeability). With ``k = params.permeability`` (m/s), a
film of arc length ``l`` in a cell of gap ``g`` (area ``l g``) passes

    ``d(gas_L)/dt = k l g (P_R - P_L)``  (and the opposite into ``R``),

where ``gas = n R T`` (J) is the mesh's gas content: the molar flux per film area is
``k (P_R - P_L) / (R T)``, i.e. ``k`` is the gas volume (at the gas's own pressure and
temperature, per unit of pressure difference relative to that pressure) crossing a unit of
film area per second. Which films pass gas:

- films between two bubbles, always;
- films between a bubble and the outside of a **free cluster**: the atmosphere at
  ``params.p_ext`` takes the gas (an infinite reservoir; the amount is reported), unless the
  caller closes them (``open_outside=False``: a gas-tight raft, whose bubbles all coarsen
  among themselves);
- films on the boundary of a **pinned container** do not: the container is closed to the
  gas, so the total gas content is conserved to round-off.

Coarsening needs the isothermal gas (``gamma = 1``), for which ``gas`` is the number of
molecules times ``R T``; a polytropic ``P V^gamma`` is not a conserved amount.
"""

from __future__ import annotations

import numpy as np

from foammesh import FoamMesh
from solvers.dynamics.params import Params


def check_permeable(params: Params) -> None:
    """Raise ``ValueError`` unless ``params`` describe a coarsening foam (permeability > 0, gamma = 1)."""
    if not params.permeability > 0:
        raise ValueError(f"parameter permeability must be positive (m/s) to coarsen, got {params.permeability!r}")
    if params.gamma != 1.0:
        raise ValueError(f"coarsening needs the isothermal gas (gamma = 1), got gamma = {params.gamma!r}")


def von_neumann_rate(params: Params) -> float:
    """von Neumann's constant ``kappa`` (m^2/s): ``dA/dt = kappa (n - 6)`` for an n-sided bubble.

    Derivation, for an ideally dry 2D foam (films meet at points, at 120 degrees):
    the gas content of bubble ``i`` changes by the flux through its films,
    ``d(gas_i)/dt = k g sum_j l_ij (P_j - P_i)``. Laplace's law on each film,
    ``P_i - P_j = lambda c_ij`` with ``c_ij`` its curvature (positive bulging out of
    ``i``), makes this ``-k g lambda sum_j l_ij c_ij``, and ``sum_j l_ij c_ij`` is the
    total turning of the bubble's boundary along its films: ``2 pi`` minus the turning
    at its ``n`` vertices, each ``pi / 3`` at 120 degrees, i.e. ``(pi / 3)(6 - n)``. So
    ``d(gas_i)/dt = (pi / 3) k g lambda (n - 6)``, whatever the bubble's shape. The gas is
    ideal and isothermal, ``gas_i = P_i g A_i``, so
    ``d(gas_i)/dt = g (P_i dA_i/dt + A_i dP_i/dt)``; taking ``P_i = P0 = p_ext`` (the
    approximation ``P0 >> lambda / R``: the Laplace pressures are small) gives

        ``kappa = pi k lambda / (3 p_ext)``.

    The gap cancels (flux and content both scale with it). The approximation's relative
    size is that of the Laplace pressures over ``P0``: ``(P_i - p_ext) / p_ext`` and
    ``A dP/dt / (P dA/dt) ~ (lambda / R) / (2 P0)``, both ~1e-4 for 5 mm bubbles at 1 atm.

    Parameters
    ----------
    params : Params
        ``permeability`` k (m/s), ``tension`` lambda (N/m), ``p_ext`` P0 (Pa).

    Returns
    -------
    float
        kappa (m^2/s); 0 for an impermeable foam.
    """
    if not params.p_ext > 0:
        raise ValueError(f"von Neumann's rate needs a positive outside pressure p_ext (Pa), got {params.p_ext!r}")
    return float(np.pi * params.permeability * params.tension / (3.0 * params.p_ext))


def face_pressures(mesh: FoamMesh, params: Params) -> np.ndarray:
    """Pressure (Pa) of every face slot: ``gas / (g A)`` for bubbles, ``p_ext`` outside, NaN if dead."""
    nb = mesh.n_bubble_slots
    a = mesh.face_areas()
    P = np.full(a.shape, float(params.p_ext))
    with np.errstate(invalid="ignore", divide="ignore"):
        P[:nb] = mesh.gas[:nb] / (params.gap * a[:nb]) ** params.gamma
    P[mesh.b_halfedge < 0] = np.nan
    return P


def film_fluxes(
    mesh: FoamMesh, params: Params, closed: np.ndarray | None = None, open_outside: bool | None = None
) -> np.ndarray:
    """Gas flux (J/s, ``d(gas)/dt``) through every film slot, positive into the face of half-edge ``2f``.

    ``k l g (P[bubble[2f + 1]] - P[bubble[2f]])`` for a live film of arc length ``l``;
    zero for dead films, for films on the outside unless ``open_outside`` (default: a free
    cluster's are open, a pinned container's closed), and for films of a bubble in
    ``closed`` (a bool mask over bubble slots: bubbles whose films pass no gas).
    """
    nb = mesh.n_bubble_slots
    P = face_pressures(mesh, params)
    left, right = mesh.he_bubble[0::2], mesh.he_bubble[1::2]
    live = mesh.he_origin[0::2] >= 0
    q = np.zeros(mesh.height.shape[0])
    lf = mesh.film_lengths()
    q[live] = params.permeability * params.gap * lf[live] * (P[right[live]] - P[left[live]])
    if not (mesh.boundary == "free" if open_outside is None else open_outside):
        q[live & ((left >= nb) | (right >= nb))] = 0.0
    if closed is not None:
        shut = np.r_[np.asarray(closed, dtype=bool), np.zeros(mesh.b_halfedge.size - nb, dtype=bool)]
        q[live & (shut[np.maximum(left, 0)] | shut[np.maximum(right, 0)])] = 0.0
    return q


def face_gas_rates(
    mesh: FoamMesh, params: Params, closed: np.ndarray | None = None, open_outside: bool | None = None
) -> np.ndarray:
    """``d(gas)/dt`` (J/s) of every face slot from :func:`film_fluxes`; exterior faces get the outside's share.

    The entries sum to zero up to round-off: what bubbles lose, other bubbles or the
    outside gain.
    """
    q = film_fluxes(mesh, params, closed, open_outside)
    live = np.flatnonzero(mesh.he_origin[0::2] >= 0)
    n = mesh.b_halfedge.size
    return np.bincount(mesh.he_bubble[2 * live], q[live], n) - np.bincount(mesh.he_bubble[2 * live + 1], q[live], n)


def interior_bubbles(mesh: FoamMesh) -> np.ndarray:
    """Bool mask over bubble slots: live bubbles with no film on the outside and no pinned vertex."""
    nb = mesh.n_bubble_slots
    ok = mesh.b_halfedge[:nb] >= 0
    he = np.flatnonzero(mesh.he_origin >= 0)
    face = mesh.he_bubble[he]
    mine = face < nb
    outside = mesh.he_bubble[he ^ 1] >= nb
    pinned = mesh.pinned[mesh.he_origin[he]]
    bad = np.zeros(nb, dtype=bool)
    bad[face[mine & (outside | pinned)]] = True
    return ok & ~bad
