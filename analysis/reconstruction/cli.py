"""`foam reconstruct FRAMES... --out DIR`: photographs to tracked meshes, tables and overlays.

Frames are reconstructed in parallel with dask.distributed (a LocalCluster by
default, ``--scheduler ADDRESS`` for a running cluster), then tracked and
searched for T1s. DIR receives ``meshes/frame_NNNNN.foam.npz`` (native,
:func:`foammesh.save`), ``vtk/frames.pvd`` with one ``.vtu`` per frame,
``tracks.csv`` (bubble id, frame, centroid, area, flags), ``vertices.csv``,
``t1.csv``, ``trajectory.h5``, ``frames.csv`` (the source frame of each
trajectory frame: file and page, so ``foam analyze`` can average the photographs
stroboscopically, and its quality report: scale, polarity, foam region, counts,
rejected regions; :mod:`analysis.reconstruction.quality`) and
``overlays/frame_NNNNN.png`` (with the quality report written on it). With ``--period`` every frame
and T1 is labelled with its cycle and phase (ramp-hold, a quarter period each)
and, with ``--active X Y``, the active site is recorded: the run can then be
measured by ``foam analyze DIR``. Everything is written to ``DIR.partial`` and
renamed to DIR only when complete, so an interrupted or failed run never leaves
a directory that looks finished.
"""

from __future__ import annotations

import argparse
import csv
import shutil
import sys
from pathlib import Path
from typing import Any

import numpy as np

import foammesh as fm
from analysis.reconstruction.segmentation import LINE

#: The list of source frames in a reconstructed run directory (columns frame, path, index).
FRAMES_FILE = "frames.csv"


def draw_overlay(
    image: np.ndarray,
    labels: np.ndarray,
    path: str | Path,
    *,
    mesh: fm.FoamMesh | None = None,
    centroids: np.ndarray | None = None,
    t1_xy: np.ndarray | None = None,
    title: str = "",
) -> None:
    """Write a PNG of ``image`` with the watershed skeleton (red), the region left out (blue), mesh films
    (cyan), vertices (yellow; four-fold split vertices are ordinary vertices here), bubble centroids (green),
    T1s (magenta rings) and ``title`` (lines) at the top left.

    The frame, skeleton and region are blended into one 8-bit RGB image, the rest drawn by matplotlib on
    a transparent canvas of the same size (the films as one line collection) and laid over it row block by
    row block: matplotlib's own image layers, a float64 RGBA layer and a line per film, took 15.9 GB and
    5.6 min for an 8192^2 frame of 85000 bubbles."""
    import imageio.v3 as iio
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    rows, cols = labels.shape
    dpi = 100
    scale = max(1.0, 1000.0 / max(rows, cols))
    fig = plt.figure(figsize=(cols * scale / dpi, rows * scale / dpi), dpi=dpi)
    fig.patch.set_alpha(0.0)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.patch.set_alpha(0.0)
    if mesh is not None:
        pts = mesh.sample_films(8)
        ax.add_collection(LineCollection(pts[mesh.film_ids()], colors="cyan", linewidths=0.6))
        v = mesh.vertex_ids()
        ax.plot(mesh.xy[v, 0], mesh.xy[v, 1], ".", color="yellow", ms=2.5)
    if centroids is not None and len(centroids):
        ax.plot(centroids[:, 0], centroids[:, 1], "+", color="lime", ms=3, mew=0.6)
    if t1_xy is not None and len(t1_xy):
        ax.plot(t1_xy[:, 0], t1_xy[:, 1], "o", mfc="none", mec="magenta", ms=12, mew=1.5)
    if title:
        ax.text(
            0.005, 0.995, title, transform=ax.transAxes, va="top", color="yellow", fontsize=8,
            backgroundcolor=(0, 0, 0, 0.5),
        )  # fmt: skip
    ax.set_xlim(-0.5, cols - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    ax.axis("off")
    fig.canvas.draw()
    layer = np.asarray(fig.canvas.buffer_rgba())  # type: ignore[attr-defined]  # (h, w, 4) uint8 (Agg)
    h, w = layer.shape[:2]
    ri = np.minimum((np.arange(h) * rows) // h, rows - 1)  # the frame's pixel under each canvas pixel
    ci = np.minimum((np.arange(w) * cols) // w, cols - 1)
    g = np.asarray(image)
    lo, k = float(g.min()), 255.0 / max(float(g.max()) - float(g.min()), 1e-12)  # imshow's grey scale
    out = np.empty((h, w, 3), np.uint8)
    step = max(1, (1 << 16) // max(w, 1))  # rows at a time: no full-size float temporary
    paint = ((LINE, (255.0, 26.0, 26.0), 0.55), (-1, (0.0, 0.0, 153.0), 0.25))
    for r in range(0, h, step):
        sub = np.ix_(ri[r : r + step], ci)
        rgb = np.repeat(np.clip((g[sub].astype(np.float32) - lo) * k, 0, 255)[..., None], 3, axis=2)
        lab = labels[sub]
        for value, colour, alpha in paint:
            at = (lab == value) if value == LINE else (lab < 0)
            rgb[at] = (1.0 - alpha) * rgb[at] + alpha * np.array(colour, np.float32)
        a = layer[r : r + step, :, 3:4].astype(np.float32) / 255.0
        out[r : r + step] = np.round((1.0 - a) * rgb + a * layer[r : r + step, :, :3]).astype(np.uint8)
    plt.close(fig)
    iio.imwrite(path, out)


def _reconstruct_ref(ref: Any, options: dict[str, Any]) -> Any:
    """Worker task: read and reconstruct one frame; errors come back as one line naming the frame."""
    from analysis.reconstruction.frames import FrameError, read_frame
    from analysis.reconstruction.segmentation import SegmentationError
    from analysis.reconstruction.track import reconstruct_in_sequence

    try:
        return reconstruct_in_sequence(read_frame(ref, dtype=np.float32), options)
    except (FrameError, SegmentationError, fm.TopologyError) as exc:
        return f"{ref.path}{'' if ref.index is None else f' frame {ref.index}'}: {exc}"


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``reconstruct`` to ``foam``."""
    p = subparsers.add_parser(
        "reconstruct", help="foam photographs -> tracked meshes, T1 events, tables and overlays (pixel units)"
    )
    p.add_argument("frames", nargs="+", help="image files, folders of images, multi-page TIFFs or videos, in order")
    p.add_argument("--out", required=True, type=Path, help="output directory (must not exist yet)")
    p.add_argument("--scheduler", default=None, help="dask scheduler address (default: a LocalCluster)")
    p.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: cores)")
    p.add_argument("--roi", type=float, nargs=4, metavar=("X0", "Y0", "X1", "Y1"), help="region of interest (px)")
    p.add_argument(
        "--auto-roi", action="store_true", help="find the region of interest per frame (the default; kept for scripts)"
    )
    p.add_argument("--whole-frame", action="store_true", help="use the whole frame (no automatic region of interest)")
    p.add_argument("--films", choices=("auto", "dark", "bright"), default="auto", help="film polarity")
    p.add_argument("--boundary", choices=("pinned", "free"), default="pinned", help="outside of each mesh")
    p.add_argument(
        "--bubble-diameter", type=float, default=None, help="bubble diameter (px; default: estimated per frame)"
    )
    p.add_argument("--film-width", type=float, default=None, help="film width (px; default: estimated per frame)")
    p.add_argument("--fps", type=float, default=1.0, help="frames per second (times = frame / fps)")
    p.add_argument(
        "--period", type=float, default=None, help="drive period (s, times = frame / fps): label cycles and phases"
    )
    p.add_argument("--active", type=float, nargs=2, metavar=("X", "Y"), help="the active site (px)")
    p.add_argument("--persistence", type=int, default=2, help="T1 filter: frames the swap must persist each side")
    p.add_argument("--no-overlays", action="store_true", help="skip the overlay PNGs")
    p.set_defaults(func=run)


def _write_csv(path: Path, header: list[str], rows: list[list[Any]]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def write_frame_list(path: Path, refs: list[Any], quality: list[dict[str, Any]] | None = None) -> None:
    """Write the source frames ``refs`` (:class:`~analysis.reconstruction.frames.FrameRef`, one per trajectory
    frame) as CSV: frame number, absolute file path, page/video index (empty for a single image) and, with
    ``quality`` (one report per frame, :func:`analysis.reconstruction.quality.quality_report`), its columns."""
    from analysis.reconstruction.quality import QUALITY_COLUMNS

    cols = list(QUALITY_COLUMNS) if quality is not None else []
    rows = [
        [k, str(r.path.resolve()), "" if r.index is None else r.index, *[quality[k][c] for c in cols]]
        if quality is not None
        else [k, str(r.path.resolve()), "" if r.index is None else r.index]
        for k, r in enumerate(refs)
    ]
    _write_csv(path, ["frame", "path", "index", *cols], rows)


def read_frame_list(path: Path) -> list[Any]:
    """The source frames listed by :func:`write_frame_list`, in frame order; relative paths are
    taken relative to the file's directory. :class:`~analysis.reconstruction.frames.FrameError` names the file
    if it is not such a list."""
    from analysis.reconstruction.frames import FrameError, FrameRef

    try:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
        refs = []
        for k, r in enumerate(rows):
            if int(r["frame"]) != k:
                raise ValueError(f"row {k + 2} is frame {r['frame']}, expected {k}")
            p = Path(r["path"])
            refs.append(FrameRef(p if p.is_absolute() else path.parent / p, int(r["index"]) if r["index"] else None))
    except (OSError, KeyError, TypeError, ValueError) as exc:
        raise FrameError(f"{path}: not a list of source frames (frame, path, index): {exc}") from None
    return refs


def label_cycles(traj: Any, period: float | None, active: Any = None) -> None:
    """Label the frames and T1s of a reconstructed ``traj`` in place with their cycle and phase
    (ramp-hold of ``period`` s from the first frame, a quarter period each) and record
    ``meta["period"]``; ``active`` (x, y) px becomes ``meta["active_xy"]``."""
    from analysis.measure.cycles import cycles_from_period, phases_from_period

    if active is not None:
        traj.meta["active_xy"] = [float(active[0]), float(active[1])]
    if period is None:
        return
    if not period > 0:
        raise ValueError(f"--period must be > 0 s, got {period}")
    t0 = float(traj.time[0])
    traj.cycle = cycles_from_period(traj.time, period, t0)
    traj.phase = phases_from_period(traj.time, period, t0=t0)
    t = np.asarray(traj.t1["time"], dtype=float)
    traj.t1["cycle"] = cycles_from_period(t, period, t0)
    traj.t1["phase"] = phases_from_period(t, period, t0=t0)
    traj.meta["period"] = float(period)


def write_outputs(seq: Any, refs: list[Any], out: Path, *, overlays: bool = True) -> dict[str, int]:
    """Write meshes, VTK series, trajectory, source frame list, CSV tables and overlays of a
    tracked sequence into ``out``."""
    from tqdm import tqdm

    from analysis.reconstruction.frames import read_frame
    from analysis.reconstruction.quality import quality_text

    (out / "meshes").mkdir(parents=True)
    if overlays:
        (out / "overlays").mkdir()
    by_frame: dict[int, list[np.ndarray]] = {}
    for e in seq.events:
        by_frame.setdefault(e["frame"], []).append(e["xy"])
    tracks, verts = [], []
    with fm.vtk.SeriesWriter(out / "vtk" / "frames.pvd") as vw:
        for k, (fr, mesh) in enumerate(tqdm(list(zip(seq.frames, seq.meshes, strict=True)), desc="write")):
            fm.save(mesh, out / "meshes" / f"frame_{k:05d}.foam.npz")
            vw.write(mesh, float(seq.times[k]))
            seg = fr.segmentation
            bid = seq.bubble_ids[k]
            in_mesh = np.zeros(seg.n_labels + 1, dtype=bool)
            in_mesh[fr.bubble_label] = True
            for lab in range(1, seg.n_labels + 1):
                x, y = seg.centroid[lab]
                tracks.append(
                    [int(bid[lab]), k, f"{seq.times[k]:.6g}", f"{x:.3f}", f"{y:.3f}", int(seg.area[lab]),
                     int(seg.border[lab]), int(seg.oversize[lab]), int(in_mesh[lab])]
                )  # fmt: skip
            for v in mesh.vertex_ids():
                verts.append([int(v), k, f"{mesh.xy[v, 0]:.3f}", f"{mesh.xy[v, 1]:.3f}"])
            if overlays:
                img = read_frame(refs[k], dtype=np.float32)
                xy = np.array(by_frame.get(k, [])).reshape(-1, 2)
                draw_overlay(
                    img, seg.labels, out / "overlays" / f"frame_{k:05d}.png", mesh=mesh,
                    centroids=mesh.bubble_centroids()[mesh.bubble_ids()], t1_xy=xy,
                    title=f"{refs[k].name}: {len(xy)} T1\n{quality_text(fr.stats['quality'])}",
                )  # fmt: skip
    header = ["bubble_id", "frame", "time", "x_px", "y_px", "area_px2", "border", "oversize", "in_mesh"]
    _write_csv(out / "tracks.csv", header, tracks)
    _write_csv(out / "vertices.csv", ["vertex_id", "frame", "x_px", "y_px"], verts)
    rows = [
        [e["frame"], f"{seq.times[e['frame']]:.6g}", *e["lost"], *e["gained"], e.get("film", -1),
         f"{e['xy'][0]:.3f}", f"{e['xy'][1]:.3f}"]
        for e in seq.events
    ]  # fmt: skip
    header = ["frame", "time", "lost_a", "lost_b", "gained_c", "gained_d", "film", "x_px", "y_px"]
    _write_csv(out / "t1.csv", header, rows)
    seq.trajectory.save(out / "trajectory.h5")
    write_frame_list(out / FRAMES_FILE, refs, [fr.stats["quality"] for fr in seq.frames])
    return {"frames": len(seq.meshes), "t1": len(seq.events), "bubble_tracks": int(seq.stats["n_bubble_tracks"])}


def run(args: argparse.Namespace) -> int:
    """Run ``foam reconstruct``; returns the exit code."""
    from dask.distributed import Client, LocalCluster, as_completed
    from tqdm import tqdm

    from analysis.reconstruction.frames import FrameError, list_frames
    from analysis.reconstruction.track import sequence_options, track_sequence

    out: Path = args.out
    if out.exists():
        raise SystemExit(f"foam reconstruct: output directory {out} already exists; choose a new one")
    try:
        refs = list_frames(args.frames)
    except FrameError as exc:
        raise SystemExit(f"foam reconstruct: {exc}") from None
    if args.period is not None and not args.period > 0:
        raise SystemExit(f"foam reconstruct: --period must be > 0 s, got {args.period}")
    options: dict[str, Any] = {"films": args.films, "boundary": args.boundary}
    for name in ("bubble_diameter", "film_width"):
        v = getattr(args, name)
        if v is not None and not v > 0:
            raise SystemExit(f"foam reconstruct: --{name.replace('_', '-')} must be > 0 px, got {v}")
        options[name] = v
    if sum([args.roi is not None, args.auto_roi, args.whole_frame]) > 1:
        raise SystemExit("foam reconstruct: give one of --roi, --auto-roi, --whole-frame")
    if args.roi is not None:
        options["roi"] = tuple(args.roi)
    elif args.whole_frame:
        options["roi"] = None
    else:
        options["roi"] = "auto"
    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        # the first frame fixes the foam region and the scale of the sequence (where not given)
        first = client.submit(_reconstruct_ref, refs[0], options=options, pure=False).result()
        if isinstance(first, str):
            raise SystemExit(f"foam reconstruct: {first}")
        options = sequence_options(first, options)
        futures = client.map(_reconstruct_ref, refs[1:], options=options, pure=False)
        index = {f.key: i + 1 for i, f in enumerate(futures)}
        results: list[Any] = [first] + [None] * (len(refs) - 1)
        for fut in tqdm(as_completed(futures), total=len(refs), initial=1, desc="reconstruct"):
            r = fut.result()
            if isinstance(r, str):
                client.cancel(futures)
                raise SystemExit(f"foam reconstruct: {r}")
            results[index[fut.key]] = r
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    shape = results[0].segmentation.labels.shape
    for ref, r in zip(refs, results, strict=True):
        if r.segmentation.labels.shape != shape:
            raise SystemExit(
                f"foam reconstruct: {ref.path}: frame size {r.segmentation.labels.shape} "
                f"differs from {shape} of {refs[0].path}"
            )
    seq = track_sequence(results, fps=args.fps, persistence=args.persistence)
    label_cycles(seq.trajectory, args.period, args.active)
    partial = out.with_name(out.name + ".partial")
    if partial.exists():
        shutil.rmtree(partial)
    try:
        counts = write_outputs(seq, refs, partial, overlays=not args.no_overlays)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    partial.rename(out)
    print(
        f"foam reconstruct: {counts['frames']} frames, {counts['bubble_tracks']} bubble tracks, "
        f"{counts['t1']} T1 events -> {out}",
        file=sys.stdout,
    )
    return 0
