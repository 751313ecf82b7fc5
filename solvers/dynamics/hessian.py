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

:func:`film_derivatives` returns their gradients and their 5 x 5 Hessians, both
analytic (closed forms of the half-angle ``theta``, with Taylor series near flat
films). ``L`` and the segment term of ``s`` depend on the ends only through the chord
``c``, so with ``u = (b - a) / c`` and ``F`` either of them

``d2F/db2 = d2F/da2 = -d2F/da db = F_cc u u^T + (F_c / c) (I - u u^T)``,
``d2F/db dh = -d2F/da dh = F_ch u``, and ``F_hh``,

where ``d theta / dh = 2 (1 + cos theta) / c`` and ``d theta / dc = -sin theta / c``; the
shoelace term adds the constant ``+-1/2`` couplings of ``(xa, yb)`` and ``(ya, xb)``.
:func:`complex_step_derivatives` gives the same Hessians by complex-step
differentiation of the analytic gradient (``H[:, j] = Im grad(q + i e e_j) / e``, exact
to round-off whatever ``e``, here 1e-30 of the chord: it subtracts nothing), an
independent check of the closed forms (~5 times slower on a relaxed foam's 3e4 films).
Tested against central differences of the gradient, the gradient against differences
of ``L`` and ``s``, and the closed forms against the complex step.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from foammesh import arcs
from solvers.dynamics.forces import len_dc, seg_dc, seg_dh

#: Complex step, relative to the chord.
_STEP = 1e-30
#: Below this half-angle (rad) the derivatives of ``seg_dh`` and ``seg_dc`` are taken from their Taylor series
#: (to theta^19: truncation < 1e-16 relative; the closed forms lose ~5e-16 / theta^2 to cancellation above it).
_SERIES2 = 0.2


@njit(cache=True, inline="always")
def seg_dh_dtheta(theta):
    """``d seg_dh / d theta`` (:func:`solvers.dynamics.forces.seg_dh`), dimensionless."""
    if abs(theta) < _SERIES2:
        t2 = theta * theta
        return theta * (1 / 5 + t2 * (3 / 70 + t2 * (9 / 1400 + t2 * (79 / 92400 + t2 * (7223 / 67267200 + t2 * (
            2917 / 224224000 + t2 * (20843 / 13571712000 + t2 * (291975083 / 1642584303360000 + t2 * (
                650733043 / 32121648599040000 + t2 * (116978409857 / 51293684005724160000))))))))))  # fmt: skip
    s = np.sin(theta)
    c = np.cos(theta)
    a = s - theta * c
    return (theta * s * s * (1.0 + c) - s * s * a - 3.0 * c * a * (1.0 + c)) / (s * s * s * s)


@njit(cache=True, inline="always")
def seg_dc_dtheta(theta):
    """``d seg_dc / d theta`` (:func:`solvers.dynamics.forces.seg_dc`; ``d len_dc / d theta`` is ``-2 seg_dc``)."""
    if abs(theta) < _SERIES2:
        t2 = theta * theta
        return 1 / 6 + t2 * (1 / 60 + t2 * (1 / 1008 + t2 * (1 / 21600 + t2 * (1 / 532224 + t2 * (
            691 / 9906624000 + t2 * (1 / 410572800 + t2 * (3617 / 44460928512000 + t2 * (
                43867 / 16696386330624000 + t2 * (174611 / 2112783322890240000)))))))))  # fmt: skip
    s = np.sin(theta)
    c = np.cos(theta)
    return 1.0 - theta / (2.0 * s) - c * (1.0 + c) * (theta - s) / (s * s * s)


@njit(cache=True, inline="always")
def _chord_block(h, k, fcc, fcc_over, fch, fhh, ux, uy):
    """Add ``F``'s Hessian (``F_cc``, ``F_c / c``, ``F_ch``, ``F_hh``; see the module docstring) into ``h[k]``."""
    bxx = fcc * ux * ux + fcc_over * (1.0 - ux * ux)
    byy = fcc * uy * uy + fcc_over * (1.0 - uy * uy)
    bxy = (fcc - fcc_over) * ux * uy
    blk = ((bxx, bxy), (bxy, byy))
    for i in range(2):
        for j in range(2):
            v = blk[i][j]
            h[k, i, j] = v
            h[k, 2 + i, 2 + j] = v
            h[k, i, 2 + j] = -v
            h[k, 2 + i, j] = -v
    h[k, 0, 4] = h[k, 4, 0] = -fch * ux
    h[k, 1, 4] = h[k, 4, 1] = -fch * uy
    h[k, 2, 4] = h[k, 4, 2] = fch * ux
    h[k, 3, 4] = h[k, 4, 3] = fch * uy
    h[k, 4, 4] = fhh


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


@njit(cache=True, inline="always")
def _film_gradient(xy, origin, height, f, q, gl, gs, hl, hs):
    """Film ``f``'s unknowns into ``q``, its gradients into ``gl, gs`` (5,); zeros everywhere, also in its
    Hessians ``hl, hs`` (5, 5), if its chord is zero. Returns the chord."""
    a = origin[2 * f]
    b = origin[2 * f + 1]
    q[0], q[1], q[2], q[3], q[4] = xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], height[f]
    c = np.hypot(q[2] - q[0], q[3] - q[1])
    if c == 0.0:
        gl[:] = 0.0
        gs[:] = 0.0
        hl[:, :] = 0.0
        hs[:, :] = 0.0
    else:
        _grads(q[0], q[1], q[2], q[3], q[4], gl, gs)
    return c


@njit(cache=True)
def film_derivatives(xy, origin, height, films, gl, gs, hl, hs):
    """Gradients ``gl, gs (n, 5)`` and Hessians ``hl, hs (n, 5, 5)`` of ``L`` and ``s`` for ``films`` (n,).

    Analytic (module docstring); lengths in the units of ``xy``, the unknowns ordered
    ``(xa, ya, xb, yb, h)``; ``s`` is the signed area added to the face on the left of
    half-edge ``2f``. Films of zero chord get zeros.
    """
    q = np.empty(5)
    for i in range(films.shape[0]):
        c = _film_gradient(xy, origin, height, films[i], q, gl[i], gs[i], hl[i], hs[i])
        if c == 0.0:
            continue
        xa, ya, xb, yb, h = q[0], q[1], q[2], q[3], q[4]
        th = 2.0 * np.arctan(2.0 * h / c)
        sn = np.sin(th)
        cs = np.cos(th)
        ux = (xb - xa) / c
        uy = (yb - ya) / c
        dth_dh = 2.0 * (1.0 + cs) / c
        dth_dc = -sn / c
        sdh = seg_dh(th)
        sdc = seg_dc(th)
        dsdh = seg_dh_dtheta(th)
        dsdc = seg_dc_dtheta(th)
        # L: L_c = len_dc, L_h = 2 sin seg_dh; d len_dc / d theta = -2 seg_dc.
        _chord_block(hl, i, -2.0 * sdc * dth_dc, len_dc(th) / c, -2.0 * sdc * dth_dh,
                     2.0 * (cs * sdh + sn * dsdh) * dth_dh, ux, uy)  # fmt: skip
        # The segment: S_c = c seg_dc, S_h = c seg_dh.
        _chord_block(hs, i, sdc + c * dsdc * dth_dc, sdc, sdh + c * dsdh * dth_dc, c * dsdh * dth_dh, ux, uy)
        hs[i, 0, 3] += 0.5  # the shoelace term (xa yb - xb ya) / 2
        hs[i, 3, 0] += 0.5
        hs[i, 1, 2] -= 0.5
        hs[i, 2, 1] -= 0.5
    return gl, gs, hl, hs


@njit(cache=True)
def film_gradients(xy, origin, height, films, gl, gs):
    """:func:`film_derivatives`'s gradients ``gl, gs (n, 5)`` alone, without the Hessians (zeros for a zero chord)."""
    for i in range(films.shape[0]):
        f = films[i]
        a, b = origin[2 * f], origin[2 * f + 1]
        if xy[a, 0] == xy[b, 0] and xy[a, 1] == xy[b, 1]:
            gl[i, :] = 0.0
            gs[i, :] = 0.0
            continue
        _grads(xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], height[f], gl[i], gs[i])


@njit(cache=True)
def complex_step_derivatives(xy, origin, height, films, gl, gs, hl, hs):
    """:func:`film_derivatives` with the Hessians by complex-step differentiation of the gradient (a check).

    Same arguments and outputs; exact to round-off (relative ~1e-15) but ~5 times slower.
    """
    q = np.empty(5)
    qc = np.empty(5, dtype=np.complex128)
    cl = np.empty(5, dtype=np.complex128)
    cs = np.empty(5, dtype=np.complex128)
    for i in range(films.shape[0]):
        c = _film_gradient(xy, origin, height, films[i], q, gl[i], gs[i], hl[i], hs[i])
        if c == 0.0:
            continue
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
