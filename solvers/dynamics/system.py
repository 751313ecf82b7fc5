"""The foam as an ODE system: state packing, right-hand sides (overdamped and inertial).

State of the overdamped system: ``y = [xy.ravel() (2 nv), height (nf)]``; the
inertial system appends the velocities ``[vxy.ravel(), vheight]``. Vertex and
film slots keep their ids through T1s, so the layout changes only when a T2
kills elements (their entries then stay zero).

Overdamped limit (masses -> 0): ``beta_v dx/dt = F_v`` and ``D(dh/dt) = F_f`` with the
film drag ``D(w) = beta_f c |w|^a sign(w)`` (Bretherton, a = 2/3) regularised below the
crossover speed ``u0 = params.film_drag_crossover`` to be linear there (a pure power law's
rate ``|F|^(1/a)`` is not smooth at rest, which stalls any implicit solver near equilibrium).
Inertial (the paper): ``m_v a_v = F_v - beta_v v_v`` and
``m_f (d2h/dt2 + a_mid . n) = F_f - D(dh/dt)``, where
``a_mid . n`` is the acceleration of the chord's midpoint along the chord's
right normal (the Galilean frame correction: ``h`` is measured in the frame of
the moving chord).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from foammesh import FoamMesh
from solvers.dynamics.forces import PAPER, VARIATIONAL, forces
from solvers.dynamics.params import Params


@njit(cache=True)
def overdamped_rate(fxy, fh, chord, active_v, film_alive, vdrag, fdrag, expo, u0, out):
    """Velocities of the overdamped system from the forces, into ``out`` (state layout).

    The film drag ``beta c w (w^2 + u0^2)^((a - 1) / 2)`` is inverted in closed form for
    the regularised law ``w = x (x^2 + x0^2)^((1/a - 1) / 2)``, ``x = F / (beta c)``,
    ``x0 = u0^a``: the power law above the crossover speed ``u0``, linear below it.
    """
    nv = fxy.shape[0]
    pw = 0.5 * (1.0 / expo - 1.0)
    x0sq = u0 ** (2.0 * expo)
    for v in range(nv):
        if active_v[v]:
            out[2 * v] = fxy[v, 0] / vdrag
            out[2 * v + 1] = fxy[v, 1] / vdrag
        else:
            out[2 * v] = 0.0
            out[2 * v + 1] = 0.0
    o = 2 * nv
    for f in range(fh.shape[0]):
        c = chord[f]
        if not film_alive[f] or c <= 0.0:
            out[o + f] = 0.0
            continue
        x = fh[f] / (fdrag * c)
        if expo == 1.0:
            out[o + f] = x
        else:
            out[o + f] = x * (x * x + x0sq) ** pw


@njit(cache=True)
def inertial_rate(xy, origin, fxy, fh, chord, vel, active_v, film_alive, vdrag, fdrag, expo, u0, mv, mf, out):
    """Time derivative of the inertial state ``[x, h, v, w]`` into ``out``."""
    nv = fxy.shape[0]
    nf = fh.shape[0]
    o = 2 * nv + nf
    for v in range(nv):
        if active_v[v]:
            out[2 * v] = vel[2 * v]
            out[2 * v + 1] = vel[2 * v + 1]
            out[o + 2 * v] = (fxy[v, 0] - vdrag * vel[2 * v]) / mv
            out[o + 2 * v + 1] = (fxy[v, 1] - vdrag * vel[2 * v + 1]) / mv
        else:
            out[2 * v] = 0.0
            out[2 * v + 1] = 0.0
            out[o + 2 * v] = 0.0
            out[o + 2 * v + 1] = 0.0
    for f in range(nf):
        w = vel[2 * nv + f]
        c = chord[f]
        out[2 * nv + f] = 0.0
        out[o + 2 * nv + f] = 0.0
        if not film_alive[f] or c <= 0.0:
            continue
        out[2 * nv + f] = w
        a = origin[2 * f]
        b = origin[2 * f + 1]
        nx = (xy[b, 1] - xy[a, 1]) / c
        ny = -(xy[b, 0] - xy[a, 0]) / c
        amx = 0.5 * (out[o + 2 * a] + out[o + 2 * b])
        amy = 0.5 * (out[o + 2 * a + 1] + out[o + 2 * b + 1])
        drag = fdrag * c * w * (w * w + u0 * u0) ** (0.5 * (expo - 1.0))
        out[o + 2 * nv + f] = (fh[f] - drag) / mf - (amx * nx + amy * ny)


class FoamSystem:
    """Forces and rates of one mesh under one parameter set (scratch arrays reused).

    The mesh's topology arrays are read at every call, so a T1 done on the
    mesh is seen at once; :meth:`refresh` must be called after a T2.
    """

    def __init__(self, mesh: FoamMesh, params: Params, inertial: bool = False) -> None:
        self.mesh = mesh
        self.params = params
        self.inertial = inertial
        self.model = PAPER if params.model == "paper" else VARIATIONAL
        nv = mesh.xy.shape[0]
        nf = mesh.height.shape[0]
        nfc = mesh.b_halfedge.shape[0]
        self.nv, self.nf = nv, nf
        self.n = 2 * nv + nf
        self.fxy = np.zeros((nv, 2))
        self.fh = np.zeros(nf)
        self.chord = np.zeros(nf)
        self.theta = np.zeros(nf)
        self.area = np.zeros(nfc)
        self.pressure = np.zeros(nfc)
        self.refresh()

    def refresh(self) -> None:
        """Recompute which vertices move and which films are alive (after a T2 or a pin change)."""
        m = self.mesh
        self.active_v = (m.v_halfedge >= 0) & ~m.pinned
        self.film_alive = m.he_origin[0::2] >= 0

    # ---------------------------------------------------------------- state
    def state(self) -> np.ndarray:
        """The mesh's current state vector (velocities zero for the inertial system)."""
        y = np.concatenate([np.nan_to_num(self.mesh.xy).ravel(), self.mesh.height])
        return np.concatenate([y, np.zeros_like(y)]) if self.inertial else y

    def load(self, y: np.ndarray) -> None:
        """Write a state vector's positions and heights into the mesh."""
        nv, nf = self.nv, self.nf
        alive = self.mesh.v_halfedge >= 0
        self.mesh.xy[alive] = y[: 2 * nv].reshape(nv, 2)[alive]
        self.mesh.height[:] = y[2 * nv : 2 * nv + nf]

    def eval_forces(self, xy: np.ndarray, height: np.ndarray) -> None:
        """Fill ``fxy, fh, chord, area, pressure`` at the given positions and heights."""
        m, p = self.mesh, self.params
        forces(
            xy, m.he_origin, m.he_bubble, height, m.b_halfedge, m.exterior, m.pinned, m.gas,
            p.tension, p.gap, p.gamma, p.p_ext, self.model,
            self.fxy, self.fh, self.chord, self.theta, self.area, self.pressure,
        )  # fmt: skip

    def rate(self, t: float, y: np.ndarray) -> np.ndarray:
        """``dy/dt`` at state ``y`` (the gas content is whatever the mesh holds now)."""
        nv, nf = self.nv, self.nf
        xy = y[: 2 * nv].reshape(nv, 2)
        h = y[2 * nv : 2 * nv + nf]
        self.eval_forces(xy, h)
        p = self.params
        out = np.empty_like(y)
        if self.inertial:
            inertial_rate(
                xy, self.mesh.he_origin, self.fxy, self.fh, self.chord, y[2 * nv + nf :], self.active_v,
                self.film_alive, p.vertex_drag, p.film_drag, p.film_drag_exponent, p.film_drag_crossover,
                p.vertex_mass, p.film_mass, out,
            )  # fmt: skip
        else:
            overdamped_rate(
                self.fxy, self.fh, self.chord, self.active_v, self.film_alive, p.vertex_drag,
                p.film_drag, p.film_drag_exponent, p.film_drag_crossover, out,
            )  # fmt: skip
        return out

    def residual(self) -> float:
        """Largest force (N) on a moving vertex or live film at the mesh's current state."""
        self.eval_forces(self.mesh.xy, self.mesh.height)
        fv = np.abs(self.fxy[self.active_v]).max(initial=0.0)
        ff = np.abs(self.fh[self.film_alive]).max(initial=0.0)
        return float(max(fv, ff))

    def first_bad(self, y: np.ndarray, dy: np.ndarray | None = None) -> str:
        """Name the first vertex or film whose state (or rate) is non-finite or above ``max_speed``."""
        nv, nf = self.nv, self.nf
        for arr in (y, dy):
            if arr is None:
                continue
            bad = ~np.isfinite(arr[: 2 * nv + nf])
            if arr is dy:
                bad |= np.abs(arr[: 2 * nv + nf]) > self.params.max_speed
            idx = np.flatnonzero(bad)
            if idx.size:
                i = int(idx[0])
                return f"vertex {i // 2}" if i < 2 * nv else f"film {i - 2 * nv}"
        nb = self.mesh.n_bubble_slots
        badp = np.flatnonzero(~np.isfinite(self.pressure[:nb]) & (self.mesh.b_halfedge[:nb] >= 0))
        if badp.size:
            return f"bubble {int(badp[0])} (area {self.area[badp[0]]:.3g} m^2 not positive)"
        return ""
