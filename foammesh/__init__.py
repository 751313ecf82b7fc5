"""foammesh: two-dimensional foams on one half-edge topology with exact circular-arc films.

``import foammesh as fm`` gives the mesh (:class:`FoamMesh`), its builders,
the topology operations, the energies (:mod:`foammesh.energy`) and the I/O.
Units are SI unless a mesh comes from an image (pixels).
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from . import arcs, energy, evolver, graphs, order, trajectory, vtk
from .builders import from_polygons, honeycomb, voronoi_foam
from .errors import FoamError, FoamFormatError, T1Error, TopologyError
from .evolver import read_evolver, write_evolver
from .handles import Bubble, Film, Vertex
from .io import load, save
from .mesh import GAP, P_ATM, FoamMesh
from .topology import T1Event, T2Event, t1_many
from .trajectory import Trajectory, TrajectoryWriter
from .vtk import SeriesWriter, write_vtk

try:
    __version__ = version("foammesh")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = [
    "GAP",
    "P_ATM",
    "Bubble",
    "Film",
    "FoamError",
    "FoamFormatError",
    "FoamMesh",
    "T1Error",
    "T1Event",
    "SeriesWriter",
    "T2Event",
    "TopologyError",
    "Trajectory",
    "TrajectoryWriter",
    "Vertex",
    "__version__",
    "arcs",
    "energy",
    "evolver",
    "graphs",
    "from_polygons",
    "honeycomb",
    "load",
    "order",
    "read_evolver",
    "save",
    "t1_many",
    "trajectory",
    "voronoi_foam",
    "vtk",
    "write_evolver",
    "write_vtk",
]
