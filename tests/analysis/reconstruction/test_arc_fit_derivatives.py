"""The joint arc fit's derivatives are those of the distance to the circle (exact geometry, central differences).

The distance of a point from the circle through ``p -> q`` with parameter ``k`` is checked against the
circle's centre and radius; the Gauss-Newton blocks of :mod:`analysis.reconstruction.vertexfit` use
exact derivatives of it with respect to both ends and the curvature, checked against central differences.
"""

import numpy as np

from analysis.reconstruction.vertexfit import _normal_blocks, arc_distance


def _circle_distance(p, q, k, x):
    """Signed distance of ``x`` from the circle through ``p`` and ``q`` whose centre lies ``1 / k`` from the
    chord's midpoint along ``n = (t_y, -t_x)`` (the right of ``p -> q``, so ``k > 0`` bulges to the left):
    ``sign(k) (|x - centre| - radius)``."""
    t = (q - p) / np.linalg.norm(q - p)
    centre = 0.5 * (p + q) + np.array([t[1], -t[0]]) / k
    return np.sign(k) * (np.linalg.norm(x - centre) - np.linalg.norm(p - centre))


def test_distance_is_the_distance_to_the_circle():
    rng = np.random.default_rng(1)
    for _ in range(200):
        p, q = rng.normal(size=(2, 2)) * 10
        k = rng.choice([-1, 1]) * rng.uniform(0.01, 1.0)
        x = rng.normal(size=2) * 8
        got = arc_distance(p[None], q[None], np.array([k]), x[None])[0]
        assert abs(got - _circle_distance(p, q, k, x)) < 1e-9


def test_gauss_newton_blocks_use_the_exact_derivatives():
    rng = np.random.default_rng(2)
    for _ in range(200):
        xy = rng.normal(size=(2, 2)) * 10
        k = rng.normal() * 0.1
        x = rng.normal(size=(1, 2)) * 8
        # one pixel, a Cauchy scale far above its distance: g = jac * r, a = jac jac^T
        a, g = _normal_blocks(xy, np.array([[0, 1]]), np.array([k]), x, np.array([0]), np.array([0, 1]), 1e9, False)
        r = arc_distance(xy[:1], xy[1:], np.array([k]), x)[0]
        h = 1e-6
        num = np.empty(5)
        for i in range(5):
            v = np.array([*xy.ravel(), k])
            lo, hi = v.copy(), v.copy()
            lo[i] -= h
            hi[i] += h
            d = [arc_distance(w[None, :2], w[None, 2:4], w[4:5], x)[0] for w in (hi, lo)]
            num[i] = (d[0] - d[1]) / (2 * h)
        scale = max(1.0, np.abs(num).max())
        np.testing.assert_allclose(g[0], num * r, rtol=0, atol=1e-6 * scale * max(1.0, abs(r)))
        np.testing.assert_allclose(a[0], np.outer(num, num), rtol=0, atol=1e-6 * scale * scale)
