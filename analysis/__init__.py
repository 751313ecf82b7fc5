"""analysis: reconstructing foam photographs into tracked `FoamMesh` frames, and measurements.

``reconstruct(image)`` gives the mesh of one frame (pixel units, y down);
``reconstruct_sequence(frames)`` tracks bubbles and vertices over a sequence and finds its
T1 events; :func:`analyze` runs every measurement on a trajectory. The measurements take the
shared :class:`foammesh.trajectory.Trajectory`, so they run the same on simulations and
experiments.

Where things live: :mod:`analysis.reconstruction` holds photographs -> tracked meshes -> T1
events (with ``foam reconstruct`` and its benchmark); :mod:`analysis.measure` the paper's
measurements and figures; this package's own :mod:`analysis.cli` and :mod:`analysis.demo`
are ``foam analyze`` and ``foam demo``.

Imports :mod:`foammesh`; :mod:`solvers` only in :mod:`analysis.demo`, which runs a
simulation to analyse.
"""

from __future__ import annotations

from analysis.measure import cycles, displacement, energy_series, hysteresis, msd, strobe, structure, swirl, t1stats
from analysis.measure.pipeline import analyze, measure, summarize
from analysis.reconstruction.frames import FrameError, FrameRef, detect_polarity, list_frames, read_frame
from analysis.reconstruction.reconstruct import FrameResult, build_mesh, reconstruct, reconstruct_frame
from analysis.reconstruction.segment import segment
from analysis.reconstruction.segmentation import NoFilmNetworkError, Segmentation, SegmentationError
from analysis.reconstruction.skeleton import Network, extract_network, fit_arcs
from analysis.reconstruction.t1detect import detect_t1, t1_arrays
from analysis.reconstruction.track import (
    TrackedSequence,
    reconstruct_sequence,
    relabel_mesh,
    track_bubbles,
    track_sequence,
    track_vertices,
)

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
