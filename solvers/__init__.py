"""solvers: the force-based dynamics of 2D foams on :mod:`foammesh` meshes.

Public API: :class:`Params` (SI parameters), :func:`relax` (equilibrium at fixed
gas content, with T1s), :class:`Simulation` (drive protocols, automatic T1/T2,
recording), :func:`coarsen` (quasi-static coarsening by gas diffusion) and
:func:`von_neumann_rate`, the paper's small models (:func:`three_film`, :func:`four_bubble`,
:func:`spring_network`), the statistical edge-length model (:class:`EdgeLengthModel`)
and Dask parameter sweeps (:func:`sweep`).

Where things live: :mod:`solvers.dynamics` is the engine (parameters, forces, Jacobian and
linear algebra, integrators, the time loop, relaxation, drives, conservation after topology
changes); :mod:`solvers.models` the paper's reduced models; :mod:`solvers.sweeps` the sweeps
and ``foam sweep``; :mod:`solvers.cli` is ``foam simulate``. Benchmarks sit next to what they
measure (``foam bench forces|step|cycles`` in :mod:`solvers.dynamics.bench`, ``foam bench
sweep`` in :mod:`solvers.sweeps.cli`).

Imports :mod:`foammesh`, never :mod:`analysis`; inside, ``models`` and ``sweeps`` build on
``dynamics``, never the other way round.
"""

from __future__ import annotations

from solvers.dynamics.coarsen import coarsen
from solvers.dynamics.drive import Custom, Drive, RampHold, Sine
from solvers.dynamics.errors import SimulationError
from solvers.dynamics.params import Params
from solvers.dynamics.permeation import von_neumann_rate
from solvers.dynamics.relax import RelaxReport, relax
from solvers.dynamics.simulation import Simulation
from solvers.models.edge_model import EdgeLengthModel, EdgeModelResult
from solvers.models.four_bubble import four_bubble, four_bubble_phase_diagram
from solvers.models.springs import spring_network
from solvers.models.three_film import three_film, three_film_monte_carlo
from solvers.sweeps.runner import read_results, sweep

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
    "coarsen",
    "four_bubble",
    "four_bubble_phase_diagram",
    "read_results",
    "relax",
    "spring_network",
    "sweep",
    "three_film",
    "three_film_monte_carlo",
    "von_neumann_rate",
]
