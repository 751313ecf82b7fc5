"""solvers: the force-based dynamics of 2D foams on :mod:`foammesh` meshes.

Public API: :class:`Params` (SI parameters), :func:`relax` (equilibrium at fixed
gas content, with T1s), :class:`Simulation` (drive protocols, automatic T1/T2,
recording), the force kernels (:mod:`solvers.forces`) and the paper's small models
(:mod:`solvers.small_models`).
"""

from __future__ import annotations

from .drive import Custom, Drive, RampHold, Sine
from .errors import SimulationError
from .params import Params
from .relax import RelaxReport, relax
from .simulation import Simulation

__all__ = [
    "Custom",
    "Drive",
    "Params",
    "RampHold",
    "RelaxReport",
    "Simulation",
    "SimulationError",
    "Sine",
    "relax",
]
