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
from .four_bubble import four_bubble, four_bubble_phase_diagram
from .params import Params
from .relax import RelaxReport, relax
from .simulation import Simulation
from .springs import spring_network
from .sweep import read_results, sweep
from .three_film import three_film, three_film_monte_carlo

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
    "four_bubble",
    "four_bubble_phase_diagram",
    "read_results",
    "relax",
    "spring_network",
    "sweep",
    "three_film",
    "three_film_monte_carlo",
]
