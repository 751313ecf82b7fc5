"""Drive protocols: the gas content of the active bubbles as a function of time.

A protocol gives a dimensionless profile ``s(t)`` and a phase label; a
:class:`Drive` turns it into gas content: active bubble ``b`` holds
``gas_b(t) = P_b0 (V_b0 + s(t) dV_b)`` (J), i.e. the volume ``s dV`` of air at
the bubble's initial pressure ``P_b0`` has been injected (a syringe pump), so
that at the initial pressure the bubble's volume would be ``V_b0 + s dV``.
Phases follow :mod:`foammesh.trajectory`: 0 inflation, 1 hold after inflation,
2 deflation, 3 hold after deflation, -1 unknown.

The amplitude ``dV`` is given one of three ways: a volume (m^3), a fraction of the
bubble's initial volume, or (the paper's "amplitude of the order of the average bubble
diameter") ``radius_change``: the displacement of the active bubble's boundary in mean
bubble diameters. Precisely, with ``A0`` the bubble's initial area, ``R0 = sqrt(A0 / pi)``
its equivalent-circle radius and ``D`` the mean equivalent diameter ``sqrt(4 A / pi)`` of
the passive bubbles, the bubble is inflated to the area ``pi (R0 + radius_change D)^2``:
``dV = g (pi (R0 + radius_change D)^2 - A0)``, injected as gas at the bubble's initial
pressure (``gas0 / V0**gamma``). The foam's back-pressure (the Laplace pressure falls as the
bubble grows, the other bubbles compress by ~dV / (n V)) makes the reached radius differ from
the target by a relative ~1e-3.
"""

from __future__ import annotations

from collections.abc import Callable, Container, Sequence
from dataclasses import dataclass

import numpy as np

from foammesh import FoamMesh


@dataclass(frozen=True)
class RampHold:
    """Ramp up, hold, ramp down, hold (the paper: period 32 s); ``s`` goes 0 -> 1 -> 0.

    Attributes
    ----------
    period : float
        Cycle period (s).
    ramp_fraction : float
        Fraction of the period taken by each ramp (0 < f <= 0.5); the two holds
        share the rest equally.
    """

    period: float = 32.0
    ramp_fraction: float = 0.25

    def __post_init__(self) -> None:
        if not self.period > 0:
            raise ValueError(f"RampHold period must be positive (s), got {self.period!r}")
        if not 0 < self.ramp_fraction <= 0.5:
            raise ValueError(f"RampHold ramp_fraction must be in (0, 0.5], got {self.ramp_fraction!r}")

    def _local(self, t: float) -> tuple[float, float, float]:
        tau = t % self.period
        r = self.ramp_fraction * self.period
        hold = 0.5 * self.period - r
        return tau, r, hold

    def profile(self, t: float) -> float:
        """Injected fraction of the amplitude at time ``t`` (s), in [0, 1]."""
        tau, r, hold = self._local(t)
        if tau < r:
            return tau / r
        if tau < r + hold:
            return 1.0
        if tau < 2 * r + hold:
            return 1.0 - (tau - r - hold) / r
        return 0.0

    def phase(self, t: float) -> int:
        """Phase label at ``t``: 0 inflation, 1 hold, 2 deflation, 3 hold."""
        tau, r, hold = self._local(t)
        edges = np.cumsum([r, hold, r])
        return int(np.searchsorted(edges, tau, side="right"))

    def corners(self, t0: float, t1: float) -> list[float]:
        """Times in ``(t0, t1)`` where the profile has a kink (the integrator restarts there)."""
        r = self.ramp_fraction * self.period
        hold = 0.5 * self.period - r
        offs = np.unique([0.0, r, r + hold, 2 * r + hold])
        k0 = int(np.floor(t0 / self.period))
        out = [k * self.period + o for k in range(k0, int(np.ceil(t1 / self.period)) + 1) for o in offs]
        return sorted(x for x in out if t0 < x < t1)


@dataclass(frozen=True)
class Sine:
    """``s(t) = sin(2 pi t / period)``: inflate by the amplitude, deflate past the start, return."""

    period: float = 32.0

    def __post_init__(self) -> None:
        if not self.period > 0:
            raise ValueError(f"Sine period must be positive (s), got {self.period!r}")

    def profile(self, t: float) -> float:
        """``sin(2 pi t / period)``."""
        return float(np.sin(2 * np.pi * t / self.period))

    def phase(self, t: float) -> int:
        """0 while the volume grows, 2 while it shrinks."""
        return 0 if np.cos(2 * np.pi * t / self.period) >= 0 else 2

    def corners(self, t0: float, t1: float) -> list[float]:
        """Cycle boundaries in ``(t0, t1)`` (a smooth profile has no kinks)."""
        k = np.arange(np.floor(t0 / self.period), np.ceil(t1 / self.period) + 1) * self.period
        return [float(x) for x in k if t0 < x < t1]


@dataclass(frozen=True)
class Custom:
    """Any callable ``fn(t) -> s`` (dimensionless, times the amplitude); ``period`` (s) labels cycles (0: none)."""

    fn: Callable[[float], float]
    period: float = 0.0

    def profile(self, t: float) -> float:
        """``fn(t)``."""
        return float(self.fn(t))

    def phase(self, t: float) -> int:
        """0 while the profile grows, 2 while it shrinks (by a centred difference), -1 if flat."""
        d = self.fn(t + 1e-6) - self.fn(t - 1e-6)
        return 0 if d > 0 else 2 if d < 0 else -1

    def corners(self, t0: float, t1: float) -> list[float]:
        """Cycle boundaries in ``(t0, t1)`` if there is a period."""
        if self.period <= 0:
            return []
        k = np.arange(np.floor(t0 / self.period), np.ceil(t1 / self.period) + 1) * self.period
        return [float(x) for x in k if t0 < x < t1]


Protocol = RampHold | Sine | Custom


def t2_heirs(around: Sequence[int], prescribed: Container[int]) -> list[int]:
    """The bubbles that inherit, in equal shares, the gas of a bubble a T2 removed: of its neighbouring
    bubbles ``around``, those whose gas no drive prescribes (all of them if every one is prescribed).

    One rule for the mesh (:class:`solvers.dynamics.evolve.Evolver`) and the permeable gas ledger
    (:class:`solvers.dynamics.gas_exchange.GasExchange`), so the two agree on where the gas went.
    """
    return [k for k in around if k not in prescribed] or list(around)


def passive_diameter(mesh: FoamMesh, active: Sequence[int] | np.ndarray = ()) -> float:
    """Mean equivalent diameter ``sqrt(4 A / pi)`` (m) of the live bubbles not in ``active``."""
    a = mesh.face_areas()
    ok = (mesh.b_halfedge >= 0) & ~mesh.exterior
    ok[np.asarray(active, dtype=np.int64)] = False
    ok &= np.isfinite(a) & (a > 0)
    if not ok.any():
        raise ValueError("the mesh has no passive bubble to measure a mean diameter on")
    return float(np.mean(np.sqrt(4 * a[ok] / np.pi)))


class Drive:
    """The gas content of the active bubbles under a protocol.

    Parameters
    ----------
    mesh : FoamMesh
        The foam at the start; its active bubbles' gas and volume are the reference.
    protocol : RampHold, Sine or Custom
        The time profile.
    bubbles : sequence of int
        Active bubble ids.
    volume : float or sequence of float, optional
        Amplitude ``dV`` (m^3) per active bubble.
    fraction : float or sequence of float, optional
        Amplitude as a fraction of each active bubble's initial volume.
    radius_change : float or sequence of float, optional
        Amplitude as the growth of each active bubble's equivalent-circle radius, in mean
        passive bubble diameters (see the module docstring); give exactly one of
        ``volume``, ``fraction``, ``radius_change``.
    gamma : float
        Gas exponent (for the reference pressure ``gas / V**gamma``).
    """

    def __init__(
        self,
        mesh: FoamMesh,
        protocol: Protocol,
        bubbles: Sequence[int],
        *,
        volume: float | Sequence[float] | None = None,
        fraction: float | Sequence[float] | None = None,
        radius_change: float | Sequence[float] | None = None,
        gamma: float = 1.0,
    ) -> None:
        self.protocol = protocol
        self.bubbles = np.asarray(bubbles, dtype=np.int64).ravel()
        nb = mesh.n_bubble_slots
        for b in self.bubbles:
            if not 0 <= b < nb or mesh.b_halfedge[b] < 0 or mesh.exterior[b]:
                raise ValueError(f"active bubble {int(b)} is not a live bubble of the mesh")
        given = {k: v for k, v in (("volume", volume), ("fraction", fraction), ("radius_change", radius_change))
                 if v is not None}  # fmt: skip
        if len(given) != 1:
            raise ValueError("give the drive amplitude as exactly one of volume= (m^3), fraction= or radius_change= "
                             f"(mean diameters), got {sorted(given) or 'none'}")  # fmt: skip
        ((kind, value),) = given.items()
        area = mesh.face_areas()
        v0 = mesh.gap * area[self.bubbles]
        self.gas0 = mesh.gas[self.bubbles].copy()
        self.p0 = self.gas0 / v0**gamma
        self.v0 = v0
        self.gamma = gamma
        amp = np.broadcast_to(np.asarray(value, dtype=float), self.bubbles.shape)
        if not np.all(np.isfinite(amp)):
            raise ValueError(f"drive amplitude {kind} must be finite, got {amp.tolist()}")
        #: Mean equivalent diameter (m) of the passive bubbles at the start (the unit of ``radius_change``).
        self.diameter = passive_diameter(mesh, self.bubbles)
        if kind == "radius_change":
            r0 = np.sqrt(area[self.bubbles] / np.pi)
            r1 = r0 + amp * self.diameter
            if np.any(r1 <= 0):
                bad = int(self.bubbles[np.argmax(r1 <= 0)])
                raise ValueError(f"radius_change {amp.tolist()} would shrink active bubble {bad} "
                                 f"(radius {r0.min():.4g} m) below zero radius")  # fmt: skip
            self.dv = mesh.gap * (np.pi * r1**2 - area[self.bubbles])
        else:
            self.dv = amp * (v0 if kind == "fraction" else 1.0)

    @classmethod
    def restored(cls, protocol: Protocol, bubbles: Sequence[int], gas0, p0, v0, dv, gamma: float = 1.0) -> Drive:
        """The drive of a checkpoint, from its reference arrays (an active bubble may since have vanished by T2)."""
        d = cls.__new__(cls)
        d.protocol, d.bubbles, d.gamma = protocol, np.asarray(bubbles, dtype=np.int64).ravel(), gamma
        d.gas0, d.p0, d.v0, d.dv = (np.asarray(a, dtype=float) for a in (gas0, p0, v0, dv))
        return d

    def gas_at(self, t: float, gas: np.ndarray) -> None:
        """Write the active bubbles' gas content (J) at time ``t`` (s) into ``gas``."""
        s = self.protocol.profile(t)
        gas[self.bubbles] = self.p0 * (self.v0 + s * self.dv) ** self.gamma

    def cycle(self, t: float) -> int:
        """Cycle index at ``t`` (0-based; -1 without a period)."""
        per = getattr(self.protocol, "period", 0.0)
        return int(np.floor(t / per + 1e-12)) if per > 0 else -1

    def phase(self, t: float) -> int:
        """Phase label at ``t``."""
        return self.protocol.phase(t)
