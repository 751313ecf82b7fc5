"""The statistical edge-length model: reversibility without coupling, the flip rule, the chi constraint, adaptation."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import foammesh as fm
from solvers.models.edge_model import EdgeLengthModel, coupling_matrix, triangle_drive


def _ramp(a: np.ndarray, steps: int) -> np.ndarray:
    """Cumulative pumped area at the end of every step of the triangle drive."""
    return np.cumsum(triangle_drive(1.0, steps)) * a


def test_uncoupled_network_under_a_symmetric_drive_is_perfectly_reversible():
    rng = np.random.default_rng(3)
    n = 200
    L0 = rng.uniform(0.05, 1.0, n)
    chi = rng.normal(0.0, 1.0, n)
    model = EdgeLengthModel.from_arrays(L0, chi)
    res = model.run(6, amplitude=1.5, steps_per_cycle=40)
    assert res.reversible_per_cycle.min() > 20  # many edges cross zero and come back
    assert not res.irreversible_per_cycle.any()
    for lengths in res.lengths_per_cycle:
        np.testing.assert_allclose(lengths, L0, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(res.chi_after, chi)


def test_lengths_follow_the_reflected_closed_form_on_inflation():
    # without coupling an edge's length is |L0 + chi a| for the pumped area a (the T1 reflects it)
    rng = np.random.default_rng(4)
    L0 = rng.uniform(0.05, 1.0, 50)
    chi = rng.normal(0.0, 1.0, 50)
    amp = 1.3
    res = EdgeLengthModel.from_arrays(L0, chi).run(1, drive=np.full(10, amp / 10))
    np.testing.assert_allclose(res.lengths_after, np.abs(L0 + chi * amp), atol=1e-12)
    np.testing.assert_array_equal(res.flips, (L0 + chi * amp < 0).astype(int))


@pytest.mark.parametrize("amplitude, per_cycle", [(1.5, 2), (0.7, 0)])
def test_single_edge_flips_once_per_crossing_of_zero(amplitude, per_cycle):
    # L = 1, chi = -1: the edge reaches zero when the pumped area passes 1, on the way up and down
    steps, cycles = 50, 4
    res = EdgeLengthModel.from_arrays([1.0], [-1.0]).run(cycles, amplitude=amplitude, steps_per_cycle=steps)
    assert res.flips[0] == per_cycle * cycles
    a = np.tile(_ramp(amplitude, steps), cycles)
    a_prev = np.r_[0.0, a[:-1]]
    crossing = (a_prev - 1.0) * (a - 1.0) < 0
    np.testing.assert_array_equal(res.flips_per_step.sum(axis=1), crossing.astype(int))
    assert not res.irreversible_per_cycle.any()
    assert res.lengths_after[0] == pytest.approx(1.0, abs=1e-12)


def test_coupling_kick_is_undone_when_the_edge_flips_back():
    # edge 0 crosses zero on inflation and back on deflation; edge 1 (chi = 0) feels -eta then +eta
    eta = sp.csr_matrix(np.array([[0.0, 0.2], [0.2, 0.0]]))
    model = EdgeLengthModel.from_arrays([0.5, 1.0], [-1.0, 0.0], eta)
    up = model.run(1, drive=np.full(10, 0.1))
    assert up.lengths_after[1] == pytest.approx(1.0 - 0.2, abs=1e-12)  # (-1)**1 * eta after one flip
    cycle = model.run(3, amplitude=1.0, steps_per_cycle=20)
    np.testing.assert_allclose(cycle.lengths_per_cycle[:, 1], 1.0, atol=1e-12)
    assert cycle.flips[0] == 6 and not cycle.irreversible_per_cycle.any()


def test_susceptibilities_sum_to_the_pumped_bubble_constraint():
    mesh = fm.voronoi_foam(80, seeds="einstein", disorder=0.2, seed=1)
    model = EdgeLengthModel.from_mesh(mesh)
    a0 = mesh.bubble_areas()[model.params["active"]] / model.ell**2
    assert model.chi.sum() == pytest.approx(np.sqrt(a0 / np.pi), rel=1e-12)
    assert EdgeLengthModel.from_mesh(mesh, chi_sum=-0.3).chi.sum() == pytest.approx(-0.3, rel=1e-12)
    assert (model.chi > 0).any() and (model.chi < 0).any()


def test_honeycomb_coupling_of_neighbours_at_120_degrees():
    # neighbouring honeycomb films meet at 120 deg: eta = -cos(240 deg) exp(-d) = exp(-d) / 2, d = sqrt(3)/2 side
    mesh = fm.honeycomb(5, 5)
    model = EdgeLengthModel.from_mesh(mesh, decay=1.0)
    side = model.lengths.mean()
    np.testing.assert_allclose(model.eta.data, 0.5 * np.exp(-np.sqrt(3) / 2 * side), rtol=1e-9)
    assert np.diff(model.eta.indptr).max() == 4  # two neighbours at each trivalent end
    assert (abs(model.eta - model.eta.T) > 0).nnz == 0
    wider = coupling_matrix(mesh.film_ends()[model.films], model.segments.mean(1), np.zeros(model.n_edges), reach=2)
    assert np.diff(wider.indptr).max() == 12  # 4 neighbours + 2 beyond each of them


def test_irreversible_flips_die_out_within_ten_cycles():
    # the paper: irreversible T1s become rare after 5-10 cycles of the same drive
    first = late = 0
    for seed in range(6):
        mesh = fm.voronoi_foam(150, seeds="einstein", disorder=0.3, seed=seed)
        res = EdgeLengthModel.from_mesh(mesh).run(10)
        first += res.irreversible_per_cycle[0]
        late += res.irreversible_per_cycle[7:10].sum()
        assert res.reversible_per_cycle[-1] > 0  # the steady state still has reversible T1s
    assert first >= 30
    assert late < first / 5


def test_bad_input_names_the_edge():
    with pytest.raises(ValueError, match="edge 2"):
        EdgeLengthModel.from_arrays([1.0, 0.5, 0.0], [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="eta must be"):
        EdgeLengthModel.from_arrays([1.0, 0.5], [1.0, 1.0], np.zeros((3, 3)))
    with pytest.raises(ValueError, match="steps_per_cycle"):
        EdgeLengthModel.from_arrays([1.0], [1.0]).run(1, steps_per_cycle=7)
