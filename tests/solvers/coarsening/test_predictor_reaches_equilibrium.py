"""Coarsening's predictor ends every step at mechanical equilibrium: Plateau's 120 degrees and Laplace's law.

With the predictor the relaxation is skipped whenever the predictor met relax's force
criterion, so the state it leaves must itself obey the equilibrium laws, and be the
equilibrium relax finds from the gas step's geometry (same topology, same gas).
"""

import numpy as np

import foammesh as fm
from solvers import Params, coarsen, von_neumann_rate
from solvers.dynamics.relax import max_angle_error_deg, max_laplace_error

MEAN_AREA = np.pi * 25e-6 / 4  # 5 mm bubbles


def _run(predictor: bool) -> tuple[fm.FoamMesh, dict]:
    mesh = fm.voronoi_foam(60, seed=4, boundary="free", shape="disk")
    params = Params(permeability=1e-3)
    duration = 0.1 * MEAN_AREA / von_neumann_rate(params)
    traj = coarsen(mesh, params, duration, progress=False, step_fraction=0.02, open_outside=False, predictor=predictor)
    return mesh, traj.meta["coarsen"]


def test_predictor_state_is_plateau_laplace_and_relax_equilibrium():
    mesh, s = _run(True)
    assert s["predictor_steps"] > 0 and s["t2_count"] >= 1
    assert s["newton_iterations"] < s["steps"] * 3  # the relaxations were mostly skipped
    params = Params(permeability=1e-3)
    assert max_angle_error_deg(mesh) < 1e-6
    assert max_laplace_error(mesh, params) < 1e-6
    ref, s_ref = _run(False)
    assert s_ref["t2_count"] == s["t2_count"] and ref.n_bubbles == mesh.n_bubbles
    np.testing.assert_allclose(mesh.bubble_areas()[mesh.bubble_ids()], ref.bubble_areas()[ref.bubble_ids()], rtol=1e-8)
