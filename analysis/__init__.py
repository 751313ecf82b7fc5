"""analysis: reconstructing foam photographs into tracked `FoamMesh` frames, and measurements.

``reconstruct(image)`` gives the mesh of one frame (pixel units, y down);
``reconstruct_sequence(frames)`` tracks bubbles and vertices over a sequence and
finds its T1 events (see :mod:`analysis.track` and :mod:`analysis.t1detect`).
"""

from __future__ import annotations

from .frames import FrameError, FrameRef, detect_polarity, list_frames, read_frame
from .reconstruct import FrameResult, build_mesh, reconstruct, reconstruct_frame
from .segment import NoFilmNetworkError, Segmentation, SegmentationError, segment
from .skeleton import Network, extract_network, fit_arcs
from .t1detect import detect_t1, t1_arrays
from .track import TrackedSequence, reconstruct_sequence, relabel_mesh, track_bubbles, track_sequence, track_vertices

__all__ = [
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
