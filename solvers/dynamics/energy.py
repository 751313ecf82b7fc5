"""The free energy of a foam under the solver's parameters (J)."""

from __future__ import annotations

from foammesh import FoamMesh
from solvers.dynamics.forces import free_energy
from solvers.dynamics.params import Params


def mesh_free_energy(mesh: FoamMesh, params: Params) -> float:
    """``lambda g L + sum_i U(gas_i, V_i) + p_ext V_total`` (J); see :func:`solvers.dynamics.forces.free_energy`."""
    p = params
    return float(
        free_energy(
            mesh.xy,
            mesh.he_origin,
            mesh.he_bubble,
            mesh.height,
            mesh.b_halfedge,
            mesh.exterior,
            mesh.gas,
            p.tension,
            p.gap,
            p.gamma,
            p.p_ext,
        )  # fmt: skip
    )
