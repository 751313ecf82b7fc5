"""Time integrators: classic RK4, adaptive Dormand-Prince 5(4), and the stiff production path.

The foam's gas makes the overdamped system stiff (see DESIGN.md, "Stiffness"):
a film's pressure-area mode is ~450 times stiffer than its tension mode at
1 atm, so an explicit method's step is bounded by the gas, not by the physics
one wants to resolve. The production path is therefore implicit: scipy's BDF
(variable order 1-5) with the Jacobian's sparsity pattern from the bubble graph
(every degree of freedom on a bubble's boundary couples to every other through
that bubble's pressure), so each Jacobian costs one force evaluation per colour
group and each Newton solve is a sparse LU. RK4 and Dormand-Prince are kept
for the paper's small (inertial) models and for fidelity checks; they refuse
nothing and take whatever step they are given.

Measured (40-bubble free cluster, 2 s of the inflation ramp, paper model,
rtol 1e-6, atol 1e-9 m): Dormand-Prince needs 3348 steps (39091 rate
evaluations, 3.5 s), BDF 59 steps (0.19 s), final positions equal within
9e-8 m. At 400 bubbles the structured Jacobian of :mod:`solvers.dynamics.stiff` takes
76 steps in 12 s where the finite-difference clique Jacobian takes 681 steps
in 392 s (same result within 7e-9 m); the structured path is the default.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp

from foammesh import FoamMesh

Rate = Callable[[float, np.ndarray], np.ndarray]


def rk4_step(fun: Rate, t: float, y: np.ndarray, dt: float) -> np.ndarray:
    """One classic fourth-order Runge-Kutta step of ``dy/dt = fun(t, y)`` from ``t`` by ``dt`` (s)."""
    k1 = fun(t, y)
    k2 = fun(t + 0.5 * dt, y + 0.5 * dt * k1)
    k3 = fun(t + 0.5 * dt, y + 0.5 * dt * k2)
    k4 = fun(t + dt, y + dt * k3)
    return y + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def rk4(fun: Rate, t0: float, y0: np.ndarray, t1: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Fixed-step RK4 from ``t0`` to ``t1`` (the last step shortened to land on ``t1``).

    Returns ``(times, states)`` of every step, states ``(n, len(y0))``.
    """
    ts, ys = [t0], [np.array(y0, dtype=float)]
    t, y = t0, ys[0]
    while t < t1 - 1e-12 * max(1.0, abs(t1)):
        h = min(dt, t1 - t)
        y = rk4_step(fun, t, y, h)
        t += h
        ts.append(t)
        ys.append(y)
    return np.array(ts), np.array(ys)


# Dormand-Prince 5(4) tableau.
_C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1, 1])
_A = [
    [],
    [1 / 5],
    [3 / 40, 9 / 40],
    [44 / 45, -56 / 15, 32 / 9],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
]
_B5 = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0])
_B4 = np.array([5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])


def dopri(
    fun: Rate,
    t0: float,
    y0: np.ndarray,
    t1: float,
    *,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    h0: float | None = None,
    max_step: float = np.inf,
    max_steps: int = 10_000_000,
) -> tuple[np.ndarray, np.ndarray]:
    """Adaptive embedded Dormand-Prince 5(4) with error control, from ``t0`` to ``t1``.

    The local error estimate (5th minus 4th order) is kept below
    ``atol + rtol * |y|`` in the RMS norm; the step is chosen by the standard
    controller (safety 0.9, growth limited to [0.2, 5]). Returns ``(times,
    states)`` of every accepted step. Raises ``RuntimeError`` after ``max_steps``.
    """
    y = np.array(y0, dtype=float)
    t = float(t0)
    span = t1 - t0
    # Stage derivatives; entries 1..6 are placeholders until stage i writes k[i] (read only for j < i).
    k: list[np.ndarray] = [fun(t, y)] * 7
    if h0 is None:
        scale = atol + rtol * np.abs(y)
        d0 = np.sqrt(np.mean((y / scale) ** 2))
        d1 = np.sqrt(np.mean((k[0] / scale) ** 2))
        h0 = 0.01 * d0 / d1 if d0 > 1e-5 and d1 > 1e-5 else 1e-6
    h = min(h0, max_step, span)
    ts, ys = [t], [y.copy()]
    for _ in range(max_steps):
        if t >= t1:
            break
        h = min(h, t1 - t)
        for i in range(1, 7):
            yi = y + h * sum(a * k[j] for j, a in enumerate(_A[i]) if a != 0.0)
            k[i] = fun(t + _C[i] * h, yi)
        y5 = y + h * sum(b * k[j] for j, b in enumerate(_B5) if b != 0.0)
        err = h * sum((b5 - b4) * k[j] for j, (b5, b4) in enumerate(zip(_B5, _B4, strict=True)) if b5 != b4)
        scale = atol + rtol * np.maximum(np.abs(y), np.abs(y5))
        en = float(np.sqrt(np.mean((err / scale) ** 2)))
        if en <= 1.0 and np.all(np.isfinite(y5)):
            t += h
            y = y5
            k[0] = k[6]  # first-same-as-last
            ts.append(t)
            ys.append(y.copy())
            fac = 5.0 if en == 0 else min(5.0, max(0.2, 0.9 * en**-0.2))
        else:
            fac = 0.2 if not np.isfinite(en) else max(0.2, 0.9 * en**-0.25)
        h = min(h * fac, max_step)
        if h < 1e-14 * max(1.0, abs(t)):
            raise RuntimeError(f"dopri: step size underflow at t = {t:.6g} s")
    else:
        raise RuntimeError(f"dopri: more than {max_steps} steps before t = {t1}")
    return np.array(ts), np.array(ys)


def jacobian_sparsity(mesh: FoamMesh, inertial: bool = False) -> sp.csr_matrix:
    """Sparsity pattern of the foam's Jacobian ``d rate / d state`` (overdamped layout).

    Every vertex coordinate and film height on a bubble's boundary is coupled
    to every other one on that bubble (through its pressure and the films'
    tangents); exterior faces are at a fixed pressure and couple nothing.
    """
    nv = mesh.xy.shape[0]
    nf = mesh.height.shape[0]
    n = 2 * nv + nf
    alive_h = np.flatnonzero(mesh.he_origin >= 0)
    fc = mesh.he_bubble[alive_h]
    keep = ~mesh.exterior[fc]
    alive_h, fc = alive_h[keep], fc[keep]
    v = mesh.he_origin[alive_h]
    f = alive_h >> 1
    # Per half-edge: its origin's two coordinates and its film's height, grouped by face.
    dof = np.concatenate([2 * v, 2 * v + 1, 2 * nv + f])
    face = np.concatenate([fc, fc, fc])
    order = np.argsort(face, kind="stable")
    dof, face = dof[order], face[order]
    starts = np.flatnonzero(np.r_[True, face[1:] != face[:-1]])
    ends = np.r_[starts[1:], face.size]
    rows, cols = [], []
    for s, e in zip(starts, ends, strict=True):
        d = dof[s:e]
        rows.append(np.repeat(d, d.size))
        cols.append(np.tile(d, d.size))
    r = np.concatenate(rows + [np.arange(n)])
    c = np.concatenate(cols + [np.arange(n)])
    m = sp.csr_matrix((np.ones(r.size, dtype=np.int8), (r, c)), shape=(n, n))
    m.data[:] = 1
    return m
