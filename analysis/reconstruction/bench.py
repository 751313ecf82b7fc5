"""``foam bench reconstruct``: frames per second of the reconstruction, and tracking cost per frame.

A 2048x2048 synthetic photograph of a ~5000-bubble Voronoi foam (films 3 px, blur, noise,
illumination gradient) is rendered once (not timed), then reconstructed from pixels to a
checked mesh ``--repeat`` times in this one process (one core; run it under
``taskset -c 0`` with ``OMP_NUM_THREADS=1`` to be sure). Two ways are timed:

* ``frames_per_s``: a frame on its own, its scale (bubble diameter, film width) and foam region
  estimated from it (:func:`~analysis.reconstruction.reconstruct.reconstruct_frame` with the defaults);
* ``sequence_frames_per_s``: a frame of a sequence as ``foam reconstruct`` does it, the scale and
  region of the first frame reused (:func:`~analysis.reconstruction.track.sequence_options`).

For each the median wall time and the median CPU time of the process (the same on an idle core; on
a shared machine the wall time also counts waiting for the core) are reported, with the load average
and the CPU time of each stage (``stage_cpu_s``: scale, region, segment, network, mesh). Also timed:
the same frame side at x4 magnification (16x fewer, 4x wider bubbles), and, for the cost per pixel
(``ns_per_px``, CPU), the sides ``--sizes`` (default 1024, 2048, 4096) cut from or mirrored out of the
foam of the first frame (the same bubbles; mirror images across the edges beyond it). ``--big 8192``
reconstructs one frame of that side (mirrored likewise, 16-bit) in a fresh process and reports its
time and peak resident memory (and that before the frame: the interpreter, the libraries and the
16-bit image). Tracking and T1 detection are timed on a short drifting sequence of
smaller frames and reported per frame, for sequences of two lengths (linear cost means equal
per-frame times).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``reconstruct`` to ``foam bench``."""
    p = subparsers.add_parser("reconstruct", help="2048^2 frame of ~5000 bubbles: segmentation to mesh, frames/s")
    p.add_argument("--size", type=int, default=2048, help="image side (px)")
    p.add_argument("--bubbles", type=int, default=5000, help="bubbles in the frame")
    p.add_argument("--repeat", type=int, default=5, help="timed reconstructions; the median is reported")
    p.add_argument(
        "--sizes", type=int, nargs="*", default=[1024, 2048, 4096],
        help="image sides (px) timed at the same bubble size, for the cost per pixel",
    )  # fmt: skip
    p.add_argument(
        "--big", type=int, default=0,
        help="side (px) of one frame reconstructed in a fresh process for its peak memory (0: none)",
    )  # fmt: skip
    p.set_defaults(func=run)


def _render(side: int, bubbles: float, seed: int) -> tuple[int, np.ndarray, int]:
    """A ``side``^2 frame of about ``bubbles`` bubbles: ``(bubbles drawn, image, foam extent px)``."""
    from analysis.reconstruction.synth import pixel_foam, render_foam

    n = max(20, int(round(bubbles)))
    d = 0.97 * (side - 20) / np.sqrt(n * np.pi / 4)
    mesh, size = pixel_foam(n, bubble_diameter=d, margin=10.0, seed=seed)
    return int(mesh.n_bubbles), render_foam(mesh, (max(size, side), max(size, side)), film_width=3.0, seed=seed), size


def _timed(img: np.ndarray, repeat: int, **options: Any) -> tuple[float, float, Any, dict[str, float]]:
    """Median wall and CPU s of ``repeat`` reconstructions of ``img``, the last result, median CPU s per stage."""
    from analysis.reconstruction.reconstruct import reconstruct_frame

    wall, cpu, stages, res = [], [], [], None
    for _ in range(max(1, repeat)):
        t0, c0 = time.perf_counter(), time.process_time()
        res = reconstruct_frame(img, **options)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        stages.append(res.stats["cpu_s"])
    med = {k: round(float(np.median([s[k] for s in stages])), 3) for k in stages[0]}
    return float(np.median(wall)), float(np.median(cpu)), res, med


def _mirrored(base: np.ndarray, side: int) -> np.ndarray:
    """``base`` cut or extended by mirror images to ``side`` x ``side``."""
    h, w = base.shape
    return np.pad(base, ((0, max(0, side - h)), (0, max(0, side - w))), mode="symmetric")[:side, :side]


_CHILD = """
import json, resource, sys, time
import numpy as np
from analysis.reconstruction.reconstruct import reconstruct_frame

def peak_mb():
    # VmHWM: this process image's peak (ru_maxrss would also count the forking parent's)
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0

img = np.load(sys.argv[1])
reconstruct_frame(img[:512, :512])  # load the compiled kernels outside the timing
base = peak_mb()
t0, c0 = time.perf_counter(), time.process_time()
res = reconstruct_frame(img)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
print(json.dumps({"wall": wall, "cpu": cpu, "rss_mb": peak_mb(), "base_mb": base, "bubbles": int(res.mesh.n_bubbles)}))
"""


def _big_frame(base: np.ndarray, side: int) -> dict[str, Any]:
    """Reconstruct one ``side``^2 16-bit frame in a fresh process: wall/CPU s and peak resident memory (MB)."""
    img = np.round(_mirrored(base, side) * 65535.0).astype(np.uint16)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "frame.npy"
        np.save(path, img)
        mb = img.nbytes / 2**20
        del img
        out = subprocess.run(
            [sys.executable, "-c", _CHILD, str(path)], capture_output=True, text=True, check=False, env=os.environ
        )
    if out.returncode != 0:
        raise RuntimeError(f"the {side}^2 frame failed: {out.stderr.strip().splitlines()[-1:]}")
    r = json.loads(out.stdout.strip().splitlines()[-1])
    r["image_mb"] = mb
    return r


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print the figures; the last line is one JSON object."""
    from analysis.reconstruction.reconstruct import reconstruct_frame
    from analysis.reconstruction.synth import pixel_foam, render_foam
    from analysis.reconstruction.track import reconstruct_in_sequence, sequence_options, track_sequence

    if args.repeat < 1:
        print(f"foam bench reconstruct: --repeat must be at least 1, got {args.repeat}", file=sys.stderr)
        return 2
    drawn, img, size = _render(args.size, args.bubbles, seed=1)
    reconstruct_frame(img)  # compile (or load) the numba kernels outside the timings
    load0 = os.getloadavg()[0]
    t, tc, res, stages = _timed(img, args.repeat)
    found = res.mesh.n_bubbles / drawn
    print(f"frame {img.shape[0]}x{img.shape[1]}, {drawn} bubbles drawn, {res.mesh.n_bubbles} in the mesh")
    print(
        f"on its own (scale and region estimated): median {t:.3f} s wall, {tc:.3f} s CPU per frame over "
        f"{args.repeat} ({1.0 / t:.2f} frames/s, {1.0 / tc:.2f} frames per CPU s); CPU s per stage {stages}"
    )
    seq = sequence_options(res, {"roi": "auto"})
    wall, cpu = [], []
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        r_seq = reconstruct_in_sequence(img, seq)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    ts, tsc = float(np.median(wall)), float(np.median(cpu))
    print(
        f"in a sequence (scale and region of the first frame): median {ts:.3f} s wall, {tsc:.3f} s CPU per frame "
        f"({1.0 / ts:.2f} frames/s, {1.0 / tsc:.2f} frames per CPU s), {r_seq.mesh.n_bubbles} bubbles"
    )
    # the same frame side at x4 magnification (bubbles 4x wider, 16x fewer)
    n4, img4, _ = _render(args.size, args.bubbles / 16.0, seed=3)
    t4, t4c, res4, stages4 = _timed(img4, args.repeat)
    f4 = res4.mesh.n_bubbles / n4
    print(f"x4 magnification: {n4} bubbles drawn, {f4:.4f} found, median {t4:.3f} s wall, {t4c:.3f} s CPU per frame")
    # cost per pixel: the foam inside the first frame's outer film, cut or mirrored to each side
    base = img[12 : size - 12, 12 : size - 12]
    per_px: dict[int, float] = {}
    for side in args.sizes:
        _, c, r, _ = _timed(_mirrored(base, side), max(1, args.repeat // 2 if side > args.size else args.repeat))
        per_px[side] = c / side**2 * 1e9
        print(f"{side}x{side}: {r.mesh.n_bubbles} bubbles, median {c:.3f} CPU s per frame ({per_px[side]:.1f} ns/px)")
    big = _big_frame(base, args.big) if args.big > 0 else None
    if big is not None:
        print(
            f"{args.big}x{args.big} ({big['image_mb']:.0f} MB of 16-bit pixels), fresh process: "
            f"{big['wall']:.2f} s wall, {big['cpu']:.2f} s CPU, peak resident memory {big['rss_mb']:.0f} MB "
            f"({big['base_mb']:.0f} MB before the frame), "
            f"{big['bubbles']} bubbles"
        )
    load = 0.5 * (load0 + os.getloadavg()[0])
    print(f"load average {load:.1f} on {os.cpu_count()} cores (wall time exceeds CPU time on a busy machine)")
    # tracking + T1 detection per frame, for two sequence lengths
    small_mesh, small = pixel_foam(400, bubble_diameter=30.0, margin=12.0, seed=2)
    frames = []
    for k in range(16):
        m = small_mesh.copy()
        m.xy += 0.8 * k
        frames.append(reconstruct_frame(render_foam(m, (small + 16, small + 16), seed=k)))
    per_frame = {}
    for n in (8, 16):
        t0 = time.perf_counter()
        track_sequence(frames[:n])
        per_frame[n] = (time.perf_counter() - t0) / n
        print(
            f"tracking + T1 detection, {n} frames of {small_mesh.n_bubbles} bubbles: {per_frame[n] * 1e3:.1f} ms/frame"
        )
    out: dict[str, Any] = {
        "frames_per_s": round(1.0 / t, 3),
        "seconds_per_frame": round(t, 3),
        "cpu_seconds_per_frame": round(tc, 3),
        "frames_per_cpu_s": round(1.0 / tc, 3),
        "stage_cpu_s": stages,
        "sequence_frames_per_s": round(1.0 / ts, 3),
        "sequence_cpu_seconds_per_frame": round(tsc, 3),
        "sequence_frames_per_cpu_s": round(1.0 / tsc, 3),
        "load_average": round(load, 2),
        "image_px": int(img.shape[0]),
        "bubbles_drawn": drawn,
        "bubbles_found_fraction": round(found, 4),
        "x4_seconds_per_frame": round(t4, 3),
        "x4_cpu_seconds_per_frame": round(t4c, 3),
        "x4_frames_per_cpu_s": round(1.0 / t4c, 3),
        "x4_stage_cpu_s": stages4,
        "x4_bubbles_drawn": int(n4),
        "x4_bubbles_found_fraction": round(f4, 4),
        "ns_per_px": {str(k): round(v, 2) for k, v in sorted(per_px.items())},
        "track_ms_per_frame_8": round(per_frame[8] * 1e3, 2),
        "track_ms_per_frame_16": round(per_frame[16] * 1e3, 2),
    }
    if big is not None:
        out.update(
            big_px=args.big, big_seconds=round(big["wall"], 2), big_cpu_seconds=round(big["cpu"], 2),
            big_peak_rss_mb=round(big["rss_mb"], 1), big_rss_before_mb=round(big["base_mb"], 1),
            big_image_mb=round(big["image_mb"], 1), big_bubbles=big["bubbles"],
        )  # fmt: skip
    print(json.dumps(out))
    return 0
