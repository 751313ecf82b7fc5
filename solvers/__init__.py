"""solvers: the force-based dynamics of 2D foams on :mod:`foammesh` meshes.

Public API: :class:`Params` (SI parameters), :func:`relax` (equilibrium at fixed
gas content, with T1s), :class:`Simulation` (drive protocols, automatic T1/T2,
recording), the force kernels (:mod:`solvers.forces`), the paper's small models
(:mod:`solvers.three_film`, :mod:`solvers.four_bubble`, :mod:`solvers.springs`), the
statistical edge-length model (:class:`EdgeLengthModel`) and Dask parameter sweeps
(:func:`sweep`; the module is :mod:`solvers.sweep`).
"""

from __future__ import annotations

from .drive import Custom, Drive, RampHold, Sine
from .edge_model import EdgeLengthModel, EdgeModelResult
from .errors import SimulationError
from .params import Params
from .relax import RelaxReport, relax
from .simulation import Simulation
from .sweep import read_results, sweep

__all__ = [
    "Custom",
    "Drive",
    "EdgeLengthModel",
    "EdgeModelResult",
    "Params",
    "RampHold",
    "RelaxReport",
    "Simulation",
    "SimulationError",
    "Sine",
    "read_results",
    "relax",
    "sweep",
]
