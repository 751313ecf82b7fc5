"""analysis: reconstructing foam photographs into tracked `FoamMesh` frames, and measurements.

The measurements (:mod:`analysis.displacement`, :mod:`analysis.swirl`,
:mod:`analysis.t1stats`, ...) take the shared :class:`foammesh.trajectory.Trajectory`,
so they run the same on simulations and experiments; :func:`analyze` runs them all.
``reconstruct(image)`` gives the mesh of one frame (pixel units, y down);
``reconstruct_sequence(frames)`` tracks bubbles and vertices over a sequence and
finds its T1 events (see :mod:`analysis.track` and :mod:`analysis.t1detect`).
"""

from __future__ import annotations

from . import cycles, displacement, energy_series, hysteresis, msd, strobe, structure, swirl, t1stats
from .frames import FrameError, FrameRef, detect_polarity, list_frames, read_frame
from .pipeline import analyze, measure, summarize
from .reconstruct import FrameResult, build_mesh, reconstruct, reconstruct_frame
from .segment import NoFilmNetworkError, Segmentation, SegmentationError, segment
from .skeleton import Network, extract_network, fit_arcs
from .t1detect import detect_t1, t1_arrays
from .track import TrackedSequence, reconstruct_sequence, relabel_mesh, track_bubbles, track_sequence, track_vertices

__all__ = [
    "analyze",
    "cycles",
    "displacement",
    "energy_series",
    "hysteresis",
    "measure",
    "msd",
    "strobe",
    "structure",
    "summarize",
    "swirl",
    "t1stats",
    "FrameError",
    "FrameRef",
    "FrameResult",
    "Network",
    "NoFilmNetworkError",
    "Segmentation",
    "SegmentationError",
    "build_mesh",
    "detect_polarity",
    "extract_network",
    "fit_arcs",
    "list_frames",
    "read_frame",
    "reconstruct",
    "reconstruct_frame",
    "segment",
    "TrackedSequence",
    "detect_t1",
    "reconstruct_sequence",
    "relabel_mesh",
    "t1_arrays",
    "track_bubbles",
    "track_sequence",
    "track_vertices",
]
