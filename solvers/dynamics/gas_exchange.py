"""Gas diffusion during a dynamic run: the gas contents as part of the evolving state.

Two ways, both conserving the total gas to round-off (every film's flux leaves one
face and enters the other; a free cluster's outflow is booked in ``outside``):

:class:`GasExchange`
    The production path (:class:`solvers.Simulation` with a non-zero ``params.permeability``).
    The implicit solver keeps the gas as a prescribed function of time, as it does for
    the drive: between two accepted steps each bubble's content is linear in time,
    ``gas(t) = gas(t_k) + (t - t_k) q_k``, with the rates ``q_k`` of the film fluxes at the
    state of step ``k`` (:func:`solvers.dynamics.permeation.face_gas_rates`). After each
    accepted step the line is re-anchored at the new state (an explicit, first-order
    splitting whose error per step is ``dt^2 dq/dt``: the fluxes change on the mechanical
    time scale of the drive, the gas on the scale of hours). An active bubble's gas is the
    drive's plus what diffusion has brought it. A T2 hands the vanishing bubble's gas to
    its surviving neighbouring bubbles in equal shares, as the evolver does in the mesh.
:class:`PermeableSystem`
    For any explicit integrator, overdamped or inertial. The gas contents are appended to
    a :class:`~solvers.dynamics.system.FoamSystem`'s state vector and their rates to its
    right-hand side, so RK4 or Dormand-Prince
    (:mod:`solvers.dynamics.integrate`) integrate the mechanics and the diffusion together.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from foammesh import FoamMesh, T2Event
from solvers.dynamics.drive import Drive, t2_heirs
from solvers.dynamics.params import Params
from solvers.dynamics.permeation import check_permeable, face_gas_rates
from solvers.dynamics.system import FoamSystem


class GasExchange:
    """The gas contents of a permeable foam under the implicit solver (see the module docstring).

    Parameters
    ----------
    mesh : FoamMesh
        The foam; its gas array is the reference at time ``t0``.
    params : Params
        ``permeability`` (> 0, m/s), gap, ``p_ext``, ``gamma = 1``.
    drive : Drive, optional
        The drive of the active bubbles (their gas is the drive's plus the diffused amount).
    t0 : float
        Start time (s).
    """

    def __init__(self, mesh: FoamMesh, params: Params, drive: Drive | None = None, t0: float = 0.0) -> None:
        check_permeable(params)
        self.mesh, self.params, self.drive = mesh, params, drive
        nb = mesh.n_bubble_slots
        self.active = np.zeros(nb, dtype=bool)
        if drive is not None:
            self.active[drive.bubbles] = True
        self.t_ref = float(t0)
        self.base = mesh.gas[:nb].copy()  # passive bubbles: gas at t_ref; active ones: diffused amount at t_ref
        self.base[self.active] = 0.0
        self.rate = np.zeros(nb)
        self.rate_out = 0.0
        self.outside = 0.0  # gas (J) given to the air around a free cluster up to t_ref
        self.update(self.t_ref)

    def gas_at(self, t: float, gas: np.ndarray) -> None:
        """Write every bubble's gas content (J) at time ``t`` (s) into ``gas`` (the evolver's ``gas_at``)."""
        nb = self.mesh.n_bubble_slots
        gas[:nb] = self.base + (t - self.t_ref) * self.rate
        if self.drive is not None:
            extra = gas[self.drive.bubbles].copy()
            self.drive.gas_at(t, gas)
            gas[self.drive.bubbles] += extra

    def update(self, t: float) -> None:
        """Re-anchor at the mesh's state at time ``t`` (s): the contents there, and the fluxes of that state."""
        dt = t - self.t_ref
        self.base += dt * self.rate
        self.outside += dt * self.rate_out
        self.t_ref = float(t)
        self.gas_at(t, self.mesh.gas)
        q = face_gas_rates(self.mesh, self.params)
        nb = self.mesh.n_bubble_slots
        self.rate = np.where(self.mesh.b_halfedge[:nb] >= 0, q[:nb], 0.0)
        self.rate_out = float(q[nb:].sum())

    def t2(self, event: T2Event, t: float) -> None:
        """A T2 removed ``event.bubble`` at ``t``: its gas goes in equal shares to its neighbouring bubbles.

        The same shares as :class:`solvers.dynamics.evolve.Evolver` gives in the mesh: the
        neighbours whose gas no drive prescribes (all neighbouring bubbles if every one is
        driven); none goes to the outside of a free cluster, which takes gas only through
        its films. An active bubble's share is what diffused into it (the drive's own gas
        leaves with the drive).
        """
        b = int(event.bubble)
        nb = self.mesh.n_bubble_slots
        gas = self.base[b] + (t - self.t_ref) * self.rate[b]  # an active bubble's: what diffused into it
        self.base[b] = self.rate[b] = 0.0
        around = [int(f) for f in event.neighbors if f < nb]
        free = t2_heirs(around, set(np.flatnonzero(self.active).tolist()))
        for f in free:
            self.base[f] += gas / len(free)

    def total(self, t: float) -> float:
        """Total gas (J) at ``t`` in the passive bubbles, diffused into the active ones, and given outside."""
        dt = t - self.t_ref
        return float(self.base.sum() + dt * self.rate.sum() + self.outside + dt * self.rate_out)

    def state(self) -> dict[str, Any]:
        """Arrays for a checkpoint."""
        return {"gx_base": self.base, "gx_rate": self.rate,
                "gx_scalars": np.array([self.t_ref, self.rate_out, self.outside])}  # fmt: skip

    def restore(self, z: dict[str, Any]) -> None:
        """Undo :meth:`state` (from a checkpoint's arrays)."""
        self.base, self.rate = np.array(z["gx_base"], dtype=float), np.array(z["gx_rate"], dtype=float)
        self.t_ref, self.rate_out, self.outside = (float(x) for x in z["gx_scalars"])


class PermeableSystem:
    """A :class:`~solvers.dynamics.system.FoamSystem` whose state also holds the bubbles' gas contents.

    ``y = [system state, gas of the bubble slots]``; :meth:`rate` appends
    ``d(gas)/dt`` from the film fluxes at the state's positions and heights. For the
    explicit integrators of :mod:`solvers.dynamics.integrate` (overdamped or inertial).
    """

    def __init__(self, system: FoamSystem) -> None:
        check_permeable(system.params)
        self.system = system
        self.nb = system.mesh.n_bubble_slots
        self.n = system.state().size

    def state(self) -> np.ndarray:
        """The mesh's state with its gas contents appended."""
        return np.concatenate([self.system.state(), self.system.mesh.gas[: self.nb]])

    def load(self, y: np.ndarray) -> None:
        """Write positions, heights and gas contents into the mesh."""
        self.system.load(y[: self.n])
        self.system.mesh.gas[: self.nb] = y[self.n :]

    def rate(self, t: float, y: np.ndarray) -> np.ndarray:
        """``dy/dt``: the mechanics at the state's gas contents, then the gas rates (J/s)."""
        s, m, p = self.system, self.system.mesh, self.system.params
        m.gas[: self.nb] = y[self.n :]
        mech = s.rate(t, y[: self.n])  # fills s.chord, s.theta, s.pressure at y
        live = np.flatnonzero(m.he_origin[0::2] >= 0)
        th = s.theta[live]
        small = np.abs(th) < 1e-4
        length = s.chord[live] * np.where(small, 1.0 + th * th / 6.0, th / np.where(small, 1.0, np.sin(th)))
        left, right = m.he_bubble[2 * live], m.he_bubble[2 * live + 1]
        pres = s.pressure.copy()
        pres[self.nb :] = p.p_ext
        q = p.permeability * p.gap * length * (pres[right] - pres[left])
        if m.boundary == "pinned":
            q[(left >= self.nb) | (right >= self.nb)] = 0.0
        n = m.b_halfedge.size
        dgas = np.bincount(left, q, n) - np.bincount(right, q, n)
        return np.concatenate([mech, dgas[: self.nb]])

    def outflow(self, y: np.ndarray) -> float:
        """Gas (J/s) leaving a free cluster to the air at state ``y``."""
        return -float(self.rate(0.0, y)[self.n :].sum())
