"""Drive protocols: the gas content of the active bubbles as a function of time.

A protocol gives a dimensionless profile ``s(t)`` and a phase label; a
:class:`Drive` turns it into gas content: active bubble ``b`` holds
``gas_b(t) = P_b0 (V_b0 + s(t) dV_b)`` (J), i.e. the volume ``s dV`` of air at
the bubble's initial pressure ``P_b0`` has been injected (a syringe pump), so
that at the initial pressure the bubble's volume would be ``V_b0 + s dV``.
Phases follow :mod:`foammesh.trajectory`: 0 inflation, 1 hold after inflation,
2 deflation, 3 hold after deflation, -1 unknown.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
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
        Amplitude as a fraction of each active bubble's initial volume (give one of the two).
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
        gamma: float = 1.0,
    ) -> None:
        self.protocol = protocol
        self.bubbles = np.asarray(bubbles, dtype=np.int64).ravel()
        nb = mesh.n_bubble_slots
        for b in self.bubbles:
            if not 0 <= b < nb or mesh.b_halfedge[b] < 0 or mesh.exterior[b]:
                raise ValueError(f"active bubble {int(b)} is not a live bubble of the mesh")
        if (volume is None) == (fraction is None):
            raise ValueError("give the drive amplitude as exactly one of volume= (m^3) or fraction=")
        v0 = mesh.gap * mesh.face_areas()[self.bubbles]
        self.gas0 = mesh.gas[self.bubbles].copy()
        self.p0 = self.gas0 / v0**gamma
        self.v0 = v0
        self.gamma = gamma
        amp = np.broadcast_to(np.asarray(volume if volume is not None else fraction, dtype=float), self.bubbles.shape)
        self.dv = amp * (v0 if fraction is not None else 1.0)
        if not np.all(np.isfinite(self.dv)):
            raise ValueError(f"drive amplitude must be finite, got {amp.tolist()}")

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
