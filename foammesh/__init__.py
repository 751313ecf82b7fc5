"""foammesh: two-dimensional foams on one half-edge topology with exact circular-arc films.

``import foammesh as fm`` gives the mesh (:class:`FoamMesh`), its builders,
the topology operations, the energies (:mod:`foammesh.energy`) and the I/O.
Units are SI unless a mesh comes from an image (pixels).
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from . import arcs
from .builders import from_polygons, honeycomb, voronoi_foam
from .errors import FoamError, FoamFormatError, T1Error, TopologyError
from .handles import Bubble, Film, Vertex
from .mesh import GAP, P_ATM, FoamMesh
from .topology import T1Event, T2Event, t1_many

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
    "T2Event",
    "TopologyError",
    "Vertex",
    "__version__",
    "arcs",
    "from_polygons",
    "honeycomb",
    "t1_many",
    "voronoi_foam",
]
