"""The gas is conserved to round-off while a foam coarsens through T1s and T2s.

In a pinned container (closed to the gas) and a gas-tight free raft the bubbles' total gas
content stays what it was; a free cluster's total plus what it gave the air stays what it was.
"""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, coarsen, von_neumann_rate

MEAN_AREA = np.pi * 25e-6 / 4  # 5 mm bubbles


@pytest.mark.parametrize(("boundary", "open_outside"), [("pinned", None), ("free", None), ("free", False)])
def test_total_gas_is_conserved_through_t1s_and_t2s(boundary, open_outside):
    mesh = fm.voronoi_foam(40, seed=2, boundary=boundary, shape="disk")
    params = Params(permeability=1e-3)
    gas0 = mesh.gas[: mesh.n_bubble_slots].sum()
    duration = 0.3 * MEAN_AREA / von_neumann_rate(params)
    traj = coarsen(mesh, params, duration, progress=False, step_fraction=0.02, open_outside=open_outside)
    s = traj.meta["coarsen"]
    assert s["t2_count"] >= 2 and s["t1_count"] >= 2
    assert len(traj.meta["t2"]["time"]) == s["t2_count"] == 40 - mesh.n_bubbles
    gas1 = mesh.gas[: mesh.n_bubble_slots].sum()
    assert s["gas_start"] == gas0
    assert abs(gas1 + s["gas_outside"] - gas0) <= 1e-12 * gas0
    if boundary == "pinned" or open_outside is False:
        assert s["gas_outside"] == 0.0
    else:
        assert s["gas_outside"] > 0.0
    # every T2 log entry names a bubble that is gone, at a time within the run
    t2 = traj.meta["t2"]
    assert np.all(mesh.b_halfedge[t2["bubble"]] < 0)
    assert np.all((t2["time"] > 0) & (t2["time"] <= duration))
    assert set(t2["sides"]) <= {3, 4, 5}
