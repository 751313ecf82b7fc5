"""A coarsening run stopped early (wall-clock limit, Ctrl-C) ends in a consistent state with its figures so far.

An interrupted step is undone: the mesh is then exactly the mesh after the steps before it (the
same run stopped by ``max_wall`` after those steps), and the gas ledger still balances to round-off.
"""

import numpy as np

import foammesh as fm
from solvers import Params, coarsen, von_neumann_rate
from solvers.dynamics import coarsen as coarsen_module

MEAN_AREA = np.pi * 25e-6 / 4  # 5 mm bubbles


def _foam() -> fm.FoamMesh:
    return fm.voronoi_foam(40, seed=2, boundary="free", shape="disk")


def test_interrupted_step_is_undone_and_the_run_reported(monkeypatch):
    params = Params(permeability=1e-3)
    duration = 0.3 * MEAN_AREA / von_neumann_rate(params)
    kw = dict(progress=False, step_fraction=0.02, open_outside=False, record_every=duration)
    one = _foam()
    ref = coarsen(one, params, duration, max_wall=0.0, **kw)  # stops after its first step
    assert ref.meta["coarsen"]["stopped"] == "max_wall" and ref.meta["coarsen"]["steps"] == 1

    real_step = coarsen_module._Run._step
    calls = []

    def step_then_interrupt(self, t, dt, vanish_fraction):
        calls.append(t)
        real_step(self, t, dt, vanish_fraction)  # the second step runs to its end, mesh changed ...
        if len(calls) == 2:
            raise KeyboardInterrupt  # ... and is interrupted before step() returns

    monkeypatch.setattr(coarsen_module._Run, "_step", step_then_interrupt)
    two = _foam()
    gas0 = two.gas[: two.n_bubble_slots].sum()
    traj = coarsen(two, params, duration, **kw)
    s = traj.meta["coarsen"]
    assert s["stopped"] == "interrupted" and s["steps"] == 1 and len(calls) == 2
    for name in fm.FoamMesh.ARRAYS:  # the second step undone: the mesh after the first
        a, b = getattr(two, name), getattr(one, name)
        if a.dtype.kind == "f":  # (threaded factorisations may differ in the last bits)
            assert np.allclose(a, b, rtol=1e-9, atol=1e-12, equal_nan=True), name
        else:
            assert np.array_equal(a, b), name
    assert s["t2_count"] == ref.meta["coarsen"]["t2_count"] == len(traj.meta["t2"]["time"])
    assert abs(two.gas[: two.n_bubble_slots].sum() + s["gas_outside"] - gas0) <= 1e-12 * gas0
    # the last frame is the state it stopped in; the progress log has a row per frame
    assert traj.n_frames == 2 and len(s["progress"]["bubbles"]) == 2
    assert s["progress"]["bubbles"][-1] == two.n_bubbles
    assert s["progress"]["wall_s"][0] == 0.0 and s["progress"]["wall_s"][-1] > 0.0


def test_should_stop_ends_the_run_after_the_step_at_hand():
    params = Params(permeability=1e-3)
    duration = 0.3 * MEAN_AREA / von_neumann_rate(params)
    mesh = _foam()
    gas0 = mesh.gas[: mesh.n_bubble_slots].sum()
    traj = coarsen(mesh, params, duration, progress=False, step_fraction=0.02, open_outside=False,
                   should_stop=lambda: True)  # fmt: skip
    s = traj.meta["coarsen"]
    assert s["stopped"] == "interrupted" and s["steps"] == 1 and traj.n_frames == 2
    assert abs(mesh.gas[: mesh.n_bubble_slots].sum() - gas0) <= 1e-12 * gas0
