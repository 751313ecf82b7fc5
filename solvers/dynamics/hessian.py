"""Exact first and second derivatives of the arc geometry, film by film, for Newton's method.

Every quantity the foam's energy is built from is a sum over films of two
functions of the film's five local unknowns ``q = (xa, ya, xb, yb, h)`` (its end
vertices and its signed arc height, :mod:`foammesh.arcs`' convention):

``L(q) = c * theta / sin(theta)``
    the arc length, ``c = |b - a|`` the chord and ``theta = 2 atan(2 h / c)``;
``s(q) = (xa yb - xb ya) / 2 + c^2 (theta - sin cos) / (4 sin^2)``
    the film's signed contribution to the area of the face on the left of
    half-edge ``2f`` (minus it to the face on the right): the shoelace cross
    term of the chord plus the signed circular segment.

:func:`film_derivatives` returns their gradients (analytic, with the series of
:mod:`solvers.dynamics.forces` near flat films) and their 5 x 5 Hessians by
**complex-step differentiation of the analytic gradient**: ``H[:, j] = Im grad(q + i e
e_j) / e``. Unlike a finite difference it subtracts nothing, so the Hessian is exact
to round-off (relative ~1e-15) whatever the step ``e`` (here 1e-30 of the chord);
the gradient's kernels are analytic in their arguments (``sqrt`` for the chord,
``atan`` for the half-angle, the closed forms and their series), so the complex
continuation is the true derivative. Tested against central differences of the
gradient and the gradient against differences of ``L`` and ``s``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from foammesh import arcs
from solvers.dynamics.forces import len_dc, seg_dc, seg_dh

#: Complex step, relative to the chord.
_STEP = 1e-30


@njit(cache=True)
def _grads(xa, ya, xb, yb, h, gl, gs):
    """Gradients of ``L`` and ``s`` w.r.t. ``(xa, ya, xb, yb, h)`` into ``gl``, ``gs`` (real or complex)."""
    dx = xb - xa
    dy = yb - ya
    c = np.sqrt(dx * dx + dy * dy)
    th = 2.0 * np.arctan(2.0 * h / c)
    ux = dx / c
    uy = dy / c
    ldc = len_dc(th)
    gl[0] = -ldc * ux
    gl[1] = -ldc * uy
    gl[2] = ldc * ux
    gl[3] = ldc * uy
    gl[4] = 2.0 * np.sin(th) * seg_dh(th)
    sdc = c * seg_dc(th)
    gs[0] = 0.5 * yb - sdc * ux
    gs[1] = -0.5 * xb - sdc * uy
    gs[2] = -0.5 * ya + sdc * ux
    gs[3] = 0.5 * xa + sdc * uy
    gs[4] = c * seg_dh(th)


@njit(cache=True)
def film_derivatives(xy, origin, height, films, gl, gs, hl, hs):
    """Gradients ``gl, gs (n, 5)`` and Hessians ``hl, hs (n, 5, 5)`` of ``L`` and ``s`` for ``films`` (n,).

    Lengths in the units of ``xy``; ``s`` is the signed area added to the face on
    the left of half-edge ``2f``. Films of zero chord get zeros.
    """
    q = np.empty(5)
    qc = np.empty(5, dtype=np.complex128)
    cl = np.empty(5, dtype=np.complex128)
    cs = np.empty(5, dtype=np.complex128)
    g1 = np.empty(5)
    g2 = np.empty(5)
    for i in range(films.shape[0]):
        f = films[i]
        a = origin[2 * f]
        b = origin[2 * f + 1]
        q[0], q[1], q[2], q[3], q[4] = xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], height[f]
        c = np.hypot(q[2] - q[0], q[3] - q[1])
        if c == 0.0:
            gl[i, :] = 0.0
            gs[i, :] = 0.0
            hl[i, :, :] = 0.0
            hs[i, :, :] = 0.0
            continue
        _grads(q[0], q[1], q[2], q[3], q[4], g1, g2)
        gl[i, :] = g1
        gs[i, :] = g2
        e = _STEP * c
        for j in range(5):
            for k in range(5):
                qc[k] = q[k]
            qc[j] += 1j * e
            _grads(qc[0], qc[1], qc[2], qc[3], qc[4], cl, cs)
            for k in range(5):
                hl[i, k, j] = cl[k].imag / e
                hs[i, k, j] = cs[k].imag / e
    return gl, gs, hl, hs


@njit(cache=True)
def film_values(xy, origin, height, films, length, seg):
    """Arc length ``L`` and signed area contribution ``s`` (see the module docstring) of ``films``."""
    for i in range(films.shape[0]):
        f = films[i]
        a = origin[2 * f]
        b = origin[2 * f + 1]
        xa, ya, xb, yb = xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1]
        c = np.hypot(xb - xa, yb - ya)
        th = arcs.half_angle(c, height[f])
        lf = arcs.length_factor(th)
        af = arcs.area_factor(th)
        length[i] = c * lf
        seg[i] = 0.5 * (xa * yb - xb * ya) + c * c * af
    return length, seg


@njit(cache=True)
def height_area_gradient(xy, origin, height, films, out):
    """``d s / d h = c * seg_dh(theta)`` of ``films`` (the area a film's height moves, per unit height)."""
    for i in range(films.shape[0]):
        f = films[i]
        a = origin[2 * f]
        b = origin[2 * f + 1]
        c = np.hypot(xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1])
        out[i] = c * seg_dh(arcs.half_angle(c, height[f]))
    return out
