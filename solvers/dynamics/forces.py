"""Force kernels (numba, flat arrays): tensions, ideal-gas pressures, exact areas.

Geometry comes from :mod:`foammesh.arcs` (one implementation of arc geometry).
Degrees of freedom: vertex positions ``xy (nv, 2)`` and film arc heights
``height (nf,)``; bubble pressures follow from the gas content,
``P = gas / (gap * A)**gamma`` with the exact area ``A`` (polygon plus signed
circular segments). Every exterior face (the atmosphere around a free cluster,
or beyond the boundary films of a pinned container) is at ``p_ext``: in a pinned
container the outer vertices are fixed but the boundary films between them are
ordinary films with the atmosphere on their outer side, so they bulge by
Laplace's law and take up the drive's volume (the container is open, as the
paper's cell is at its edge). Pinned and dead vertices get zero force.

Two force models, with the same equilibria (Plateau's 120 degrees, Laplace's law):

``"paper"`` (the paper's SI force balance)
    vertex: ``lambda g sum_f t_f`` (unit arc tangents at the vertex, pointing
    into the films, :func:`foammesh.arcs.halfedge_tangents`' convention);
    film: ``g [dP c - 8 lambda c h / (c^2 + 4 h^2)] = g c (dP - lambda kappa)``,
    ``dP = P[bubble[2f]] - P[bubble[2f+1]]``, positive pushing the height up.
``"variational"``
    minus the exact gradient of the free energy
    ``E = lambda g L + sum_i U(V_i) + p_ext V_total``, ``U = -gas ln V``
    (gamma = 1) or ``gas V^(1-gamma) / (gamma - 1)``: tension part
    ``-lambda g dL/dq``, pressure part ``sum_faces P g dA/dq`` (the work of P dV).
    Its film force is ``g (dP - lambda kappa) dA_seg/dh``: the paper's film force
    times the positive factor ``(dA_seg/dh) / c`` (2/3 for a flat film); its vertex
    force adds to the tangents terms proportional to the films' Laplace residuals.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from foammesh import arcs

PAPER = 0
VARIATIONAL = 1
_SERIES = 0.1


@njit(cache=True, inline="always")
def seg_dh(theta):
    """``(d A_seg / d h) / c`` at fixed chord: ``(sin t - t cos t)(1 + cos t) / sin^3 t``."""
    if abs(theta) < _SERIES:
        t2 = theta * theta
        return 2.0 / 3.0 + t2 * (1 / 10 + t2 * (3 / 280 + t2 * (3 / 2800 + t2 * 79 / 739200)))
    s = np.sin(theta)
    c = np.cos(theta)
    return (s - theta * c) * (1.0 + c) / (s * s * s)


@njit(cache=True, inline="always")
def seg_dc(theta):
    """``(d A_seg / d c) / c`` at fixed height: ``(1 + cos t)(t - sin t) / (2 sin^2 t)``."""
    if abs(theta) < _SERIES:
        t2 = theta * theta
        return theta * (1 / 6 + t2 * (1 / 180 + t2 * (1 / 5040 + t2 * (1 / 151200 + t2 / 4790016))))
    s = np.sin(theta)
    return (1.0 + np.cos(theta)) * (theta - s) / (2.0 * s * s)


@njit(cache=True, inline="always")
def len_dc(theta):
    """``d L / d c`` at fixed height: ``(t (1 + cos t) - sin t) / sin t``."""
    if abs(theta) < _SERIES:
        t2 = theta * theta
        return 1.0 - t2 * (1 / 6 + t2 * (1 / 360 + t2 * (1 / 15120 + t2 / 604800)))
    s = np.sin(theta)
    return (theta * (1.0 + np.cos(theta)) - s) / s


@njit(cache=True)
def areas_pressures(xy, origin, face, height, b_halfedge, exterior, gas, gap, gamma, p_ext, area, pressure):
    """Fill ``area (nfaces,)`` (exact, m^2) and ``pressure (nfaces,)`` (Pa); exterior faces get ``p_ext``.

    A bubble whose area is not positive gets pressure NaN (a runaway the caller names).
    """
    nf = height.shape[0]
    geometry(xy, origin, face, height, np.empty(nf), np.empty(nf), area)
    gas_pressures(area, b_halfedge, exterior, gas, gap, gamma, p_ext, pressure)


@njit(cache=True)
def geometry(xy, origin, face, height, chord, theta, area):
    """Chords (m), signed half-angles (rad) and exact face areas (m^2), in place (foammesh.arcs geometry)."""
    area[:] = 0.0
    for f in range(height.shape[0]):
        a = origin[2 * f]
        if a < 0:
            chord[f] = 0.0
            theta[f] = 0.0
            continue
        b = origin[2 * f + 1]
        xa, ya = xy[a, 0], xy[a, 1]
        xb, yb = xy[b, 0], xy[b, 1]
        c = np.hypot(xb - xa, yb - ya)
        th = arcs.half_angle(c, height[f])
        chord[f] = c
        theta[f] = th
        s = 0.5 * (xa * yb - xb * ya) + c * c * arcs.area_factor(th)
        area[face[2 * f]] += s
        area[face[2 * f + 1]] -= s


@njit(cache=True)
def gas_pressures(area, b_halfedge, exterior, gas, gap, gamma, p_ext, pressure):
    """Ideal-gas pressures (Pa) from exact areas; exterior faces ``p_ext``; NaN where the area is not positive."""
    for k in range(area.shape[0]):
        if b_halfedge[k] < 0:
            pressure[k] = 0.0
        elif exterior[k]:
            pressure[k] = p_ext
        elif area[k] > 0.0:
            v = gap * area[k]
            pressure[k] = gas[k] / v if gamma == 1.0 else gas[k] / v**gamma
        else:
            pressure[k] = np.nan


@njit(cache=True)
def force_pass(xy, origin, face, height, pinned, tension, gap, model, pressure, chord, theta, fxy, fh):
    """Vertex and film forces (N) from the geometry of :func:`geometry` and given face pressures (Pa)."""
    fxy[:, :] = 0.0
    lg = tension * gap
    for f in range(height.shape[0]):
        c = chord[f]
        fh[f] = 0.0
        if c == 0.0:
            continue
        a = origin[2 * f]
        b = origin[2 * f + 1]
        xa, ya = xy[a, 0], xy[a, 1]
        xb, yb = xy[b, 0], xy[b, 1]
        ux, uy = (xb - xa) / c, (yb - ya) / c
        th = theta[f]
        # sin and cos of theta from t = tan(theta / 2) = 2 h / c.
        tt = 2.0 * height[f] / c
        den = 1.0 / (1.0 + tt * tt)
        sn = 2.0 * tt * den
        dp = pressure[face[2 * f]] - pressure[face[2 * f + 1]]
        if model == PAPER:
            cs = (1.0 - tt * tt) * den
            # Tangent at a: u turned by -theta; at b: -u turned by +theta (arcs.halfedge_tangents).
            fxy[a, 0] += lg * (cs * ux + sn * uy)
            fxy[a, 1] += lg * (-sn * ux + cs * uy)
            fxy[b, 0] += lg * (-cs * ux + sn * uy)
            fxy[b, 1] += lg * (-sn * ux - cs * uy)
            fh[f] = gap * (dp * c - 2.0 * tension * sn)
        else:
            # Tension: -lambda g dL/dq with dL/da = -len_dc u, dL/dh = kappa dA_seg/dh.
            ldc = len_dc(th)
            sdc = c * seg_dc(th)
            sdh = c * seg_dh(th)
            kap = 2.0 * sn / c
            # Pressure work on A_L = cross/2 + S, A_R = -(cross/2 + S): g dP d(cross/2 + S)/dq.
            gp = gap * dp
            fxy[a, 0] += lg * ldc * ux + gp * (0.5 * yb - sdc * ux)
            fxy[a, 1] += lg * ldc * uy + gp * (-0.5 * xb - sdc * uy)
            fxy[b, 0] += -lg * ldc * ux + gp * (-0.5 * ya + sdc * ux)
            fxy[b, 1] += -lg * ldc * uy + gp * (0.5 * xa + sdc * uy)
            fh[f] = gap * (dp - tension * kap) * sdh
    for v in range(xy.shape[0]):
        if pinned[v]:
            fxy[v, 0] = 0.0
            fxy[v, 1] = 0.0


@njit(cache=True)
def forces(xy, origin, face, height, b_halfedge, exterior, pinned, gas, tension, gap, gamma, p_ext, model,
           fxy, fh, chord, theta, area, pressure):  # fmt: skip
    """All forces of the foam, in place: vertex forces ``fxy (nv, 2)`` (N), film forces ``fh (nf,)`` (N).

    Also fills ``chord (nf,)`` (m), the signed half-angles ``theta (nf,)`` (rad), the exact
    face areas ``area (nfaces,)`` (m^2) and pressures ``pressure (nfaces,)`` (Pa; exterior
    faces ``p_ext``, NaN for a bubble whose area is not positive). ``model`` is ``PAPER``
    (0) or ``VARIATIONAL`` (1) (see the module docstring). Force signs: ``fh > 0`` pushes
    ``height`` up (bulging right of half-edge 2f).
    """
    geometry(xy, origin, face, height, chord, theta, area)
    gas_pressures(area, b_halfedge, exterior, gas, gap, gamma, p_ext, pressure)
    force_pass(xy, origin, face, height, pinned, tension, gap, model, pressure, chord, theta, fxy, fh)


@njit(cache=True)
def tension_forces(xy, origin, height, tension, gap, model, fxy, fh):
    """The tension part alone (N): ``-lambda g grad L`` for ``VARIATIONAL``, the tangents for ``PAPER``."""
    fxy[:, :] = 0.0
    fh[:] = 0.0
    lg = tension * gap
    for f in range(height.shape[0]):
        a = origin[2 * f]
        if a < 0:
            continue
        b = origin[2 * f + 1]
        dx, dy = xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1]
        c = np.hypot(dx, dy)
        if c == 0.0:
            continue
        ux, uy = dx / c, dy / c
        th = arcs.half_angle(c, height[f])
        sn = np.sin(th)
        if model == PAPER:
            cs = np.cos(th)
            fxy[a, 0] += lg * (cs * ux + sn * uy)
            fxy[a, 1] += lg * (-sn * ux + cs * uy)
            fxy[b, 0] += lg * (-cs * ux + sn * uy)
            fxy[b, 1] += lg * (-sn * ux - cs * uy)
            fh[f] = -gap * 2.0 * tension * sn
        else:
            ldc = len_dc(th)
            fxy[a, 0] += lg * ldc * ux
            fxy[a, 1] += lg * ldc * uy
            fxy[b, 0] -= lg * ldc * ux
            fxy[b, 1] -= lg * ldc * uy
            fh[f] = -lg * 2.0 * sn * seg_dh(th)


@njit(cache=True)
def free_energy(xy, origin, face, height, b_halfedge, exterior, gas, tension, gap, gamma, p_ext):
    """Free energy ``E = lambda g L + sum_i U(V_i) + p_ext V_total`` (J).

    ``U = -gas ln V`` for gamma = 1, else ``gas V^(1 - gamma) / (gamma - 1)``.
    """
    n = b_halfedge.shape[0]
    area = np.zeros(n)
    pressure = np.zeros(n)
    areas_pressures(xy, origin, face, height, b_halfedge, exterior, gas, gap, gamma, p_ext, area, pressure)
    e = 0.0
    for f in range(height.shape[0]):
        a = origin[2 * f]
        if a < 0:
            continue
        b = origin[2 * f + 1]
        c = np.hypot(xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1])
        e += tension * gap * c * arcs.length_factor(arcs.half_angle(c, height[f]))
    for k in range(n):
        if b_halfedge[k] < 0:
            continue
        v = gap * area[k]
        if exterior[k]:
            e -= p_ext * v
        elif gamma == 1.0:
            e -= gas[k] * np.log(v)
        else:
            e += gas[k] * v ** (1.0 - gamma) / (gamma - 1.0)
    return e
