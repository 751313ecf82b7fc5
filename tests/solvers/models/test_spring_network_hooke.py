"""Spring network: a node held by three equal springs at 120 degrees has stiffness 3k/2 (Hooke)."""

import numpy as np
import pytest

from solvers.models.springs import spring_forces


@pytest.mark.parametrize("direction", [0.0, 0.7, 2.0])
def test_three_springs_at_120_degrees_have_stiffness_three_halves_k(direction):
    k, length, u = 0.02, 3e-3, 1e-9
    phi = np.radians([90.0, 210.0, 330.0])
    xy = np.vstack([[0.0, 0.0], length * np.column_stack([np.cos(phi), np.sin(phi)])])
    ends = np.array([[0, 1], [0, 2], [0, 3]])
    rest = np.full(3, length)
    xy[0] = u * np.array([np.cos(direction), np.sin(direction)])
    out = np.zeros_like(xy)
    spring_forces(xy, ends, rest, k, out)
    assert np.allclose(out[0], -1.5 * k * xy[0], rtol=0, atol=1e-5 * k * u)
    assert np.allclose(out.sum(0), 0.0, atol=1e-20)  # Newton's third law
