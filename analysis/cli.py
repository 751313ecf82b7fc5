"""The ``foam analyze`` and ``foam demo`` commands (entry point ``analysis.cli:register``).

``foam analyze RUN_DIR [--out DIR]`` reads ``RUN_DIR/trajectory.h5`` and, when present, the
run's initial mesh (``initial.foam.npz``; also ``*initial*.npz``) and final mesh
(``final.foam.npz``; also ``*final*.npz``; else the mesh of a simulation's ``checkpoint.npz``;
for a reconstruction, else the first and last of ``meshes/frame_NNNNN.foam.npz``),
runs every measurement, and writes ``DIR/summary.json`` and the figures in ``DIR/figures/``
(default ``DIR = RUN_DIR``). For a reconstructed run, the source frames listed in
``RUN_DIR/frames.csv`` (written by ``foam reconstruct``; or given with ``--frames``) are
averaged stroboscopically (``figures/figS_strobe_frames``) and drawn under Fig. 2a.
A coarsening run (``foam simulate`` with a ``[coarsen]`` table) gets the coarsening
measurements and figures instead (:mod:`analysis.measure.coarsening_figures`).
``foam demo`` simulates the built-in default run and analyzes it (see :mod:`analysis.demo`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

INITIAL_NAMES = ("initial.foam.npz", "initial.npz", "mesh0.foam.npz")
FINAL_NAMES = ("final.foam.npz", "final.npz", "mesh1.foam.npz")


def _find(run: Path, names: tuple[str, ...], pattern: str) -> Path | None:
    for n in names:
        if (run / n).is_file():
            return run / n
    hits = sorted(run.glob(pattern))
    return hits[0] if hits else None


def _checkpoint_mesh(path: Path) -> Any:
    """The mesh of a :class:`solvers.dynamics.simulation.Simulation` checkpoint (the run's last cycle end),
    or None if the file is not one."""
    import json

    import numpy as np

    from foammesh import FoamMesh

    try:
        with np.load(path) as z:
            meta = json.loads(str(z["meta"]))
            arrays = [z[f"mesh_{n}"] for n in FoamMesh.ARRAYS]
        return FoamMesh(*arrays, gap=meta["gap"], p_ext=meta["p_ext"], boundary=meta["boundary"])
    except (OSError, KeyError, ValueError):
        return None


def _fail(cmd: str, msg: str) -> int:
    msg = " ".join(msg.split())  # one line, even for a library's multi-line message
    print(f"foam {cmd}: {msg}", file=sys.stderr)
    return 2


def run_analyze(args: argparse.Namespace) -> int:
    """``foam analyze``: measure a run directory; 0 on success, 2 with one line on bad input."""
    import foammesh as fm
    from foammesh.errors import FoamFormatError
    from foammesh.trajectory import Trajectory

    run = Path(args.run_dir)
    if not run.is_dir():
        return _fail("analyze", f"{run} is not a directory")
    h5 = run / "trajectory.h5"
    if not h5.is_file():
        return _fail("analyze", f"{run} is not a run directory (no trajectory.h5 in it)")
    try:
        traj = Trajectory.load(h5)
    except FoamFormatError as e:
        return _fail("analyze", str(e))
    if traj.meta.get("source") == "coarsening":
        return _analyze_coarsening(traj, run, Path(args.out) if args.out else run)
    meshes: list[Any] = []
    for names, pat in ((INITIAL_NAMES, "*initial*.npz"), (FINAL_NAMES, "*final*.npz")):
        p = _find(run, names, pat)
        try:
            meshes.append(fm.load(p) if p is not None else None)
        except FoamFormatError as e:
            return _fail("analyze", str(e))
    if meshes[1] is None and (run / "checkpoint.npz").is_file():
        meshes[1] = _checkpoint_mesh(run / "checkpoint.npz")
    frame_meshes = sorted((run / "meshes").glob("frame_*.foam.npz"))  # a reconstruction's per-frame meshes
    for i, ends in ((0, frame_meshes[:1]), (1, frame_meshes[-1:])):
        if meshes[i] is None and ends:
            try:
                meshes[i] = fm.load(ends[0])
            except FoamFormatError as e:
                return _fail("analyze", str(e))
    if traj.n_frames < 3:
        return _fail("analyze", f"{h5} has {traj.n_frames} frames: too few to measure")
    from analysis.measure.pipeline import analyze, report
    from analysis.reconstruction.cli import FRAMES_FILE, read_frame_list
    from analysis.reconstruction.frames import FrameError, list_frames

    frames = None
    try:
        if args.frames:
            frames = list_frames(args.frames)
        elif (run / FRAMES_FILE).is_file():
            frames = read_frame_list(run / FRAMES_FILE)
    except FrameError as e:
        return _fail("analyze", str(e))
    if frames is not None and len(frames) != traj.n_frames:
        src = "--frames" if args.frames else str(run / FRAMES_FILE)
        return _fail("analyze", f"{src} gives {len(frames)} frames but {h5} has {traj.n_frames}")
    out = Path(args.out) if args.out else run
    try:
        summary = analyze(traj, out, meshes[0], meshes[1], progress=not args.quiet, frames=frames)
    except FrameError as e:
        return _fail("analyze", str(e))
    except ValueError as e:
        return _fail("analyze", f"{h5}: {e}")
    print(report(summary, out))
    return 0


def _analyze_coarsening(traj: Any, run: Path, out: Path) -> int:
    """``foam analyze`` on a ``foam simulate`` run with a ``[coarsen]`` table."""
    from analysis.measure.coarsening_figures import analyze_coarsening, report

    if traj.n_frames < 2:
        return _fail("analyze", f"{run / 'trajectory.h5'} has {traj.n_frames} frame: too few to measure coarsening")
    print(report(analyze_coarsening(traj, run, out), out))
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``analyze`` and ``demo`` to the ``foam`` command line."""
    p = subparsers.add_parser("analyze", help="measure a run directory: figures and summary.json")
    p.add_argument("run_dir", metavar="RUN_DIR", help="directory holding trajectory.h5 (and the initial mesh)")
    p.add_argument("--out", default=None, help="output directory (default RUN_DIR)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument(
        "--frames",
        nargs="+",
        default=None,
        metavar="FRAMES",
        help="the run's source frames, one per trajectory frame (default: RUN_DIR/frames.csv if present)",
    )
    p.set_defaults(func=run_analyze)
    from analysis.demo import add_demo

    add_demo(subparsers)
