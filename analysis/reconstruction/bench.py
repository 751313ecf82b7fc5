"""``foam bench reconstruct``: frames per second of the reconstruction, and tracking cost per frame.

Also timed: the same frame side at x4 magnification (16x fewer, 4x wider bubbles) and, for the cost
per pixel, the sides ``--sizes`` (default 1024 and 4096) at the same bubble size.

A 2048x2048 synthetic photograph of a ~5000-bubble Voronoi foam (films 3 px,
blur, noise, illumination gradient) is rendered once (not timed), then
reconstructed from pixels to a checked mesh ``--repeat`` times in this one
process (one core); the median wall time gives ``frames_per_s``, the median CPU
time of the process ``frames_per_cpu_s`` (the same on an idle core; on a shared
machine the wall time also counts waiting for the core), with the load average. Tracking and T1 detection
are timed on a short drifting sequence of smaller frames and reported per frame,
for sequences of two lengths (linear cost means equal per-frame times).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``reconstruct`` to ``foam bench``."""
    p = subparsers.add_parser("reconstruct", help="2048^2 frame of ~5000 bubbles: segmentation to mesh, frames/s")
    p.add_argument("--size", type=int, default=2048, help="image side (px)")
    p.add_argument("--bubbles", type=int, default=5000, help="bubbles in the frame")
    p.add_argument("--repeat", type=int, default=5, help="timed reconstructions; the median is reported")
    p.add_argument(
        "--sizes", type=int, nargs="*", default=[1024, 4096],
        help="further image sides (px) timed at the same bubble size, for the cost per pixel",
    )  # fmt: skip
    p.set_defaults(func=run)


def _time_frame(side: int, bubbles: float, repeat: int) -> tuple[float, int, float]:
    """Median wall time (s) to reconstruct a rendered ``side``^2 frame of about ``bubbles`` bubbles,
    the bubbles drawn and the fraction of them in the mesh."""
    from analysis.reconstruction.reconstruct import reconstruct_frame
    from analysis.reconstruction.synth import pixel_foam, render_foam

    n = max(20, int(round(bubbles)))
    d = 0.97 * (side - 20) / np.sqrt(n * np.pi / 4)
    mesh, size = pixel_foam(n, bubble_diameter=d, margin=10.0, seed=3)
    img = render_foam(mesh, (max(size, side), max(size, side)), film_width=3.0, seed=3)
    times, res = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = reconstruct_frame(img)
        times.append(time.perf_counter() - t0)
    assert res is not None
    return float(np.median(times)), int(mesh.n_bubbles), res.mesh.n_bubbles / mesh.n_bubbles


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print the figures; the last line is one JSON object."""
    from analysis.reconstruction.reconstruct import reconstruct_frame
    from analysis.reconstruction.synth import pixel_foam, render_foam
    from analysis.reconstruction.track import track_sequence

    d = 0.97 * (args.size - 20) / np.sqrt(args.bubbles * np.pi / 4)
    mesh, size = pixel_foam(args.bubbles, bubble_diameter=d, margin=10.0, seed=1)
    img = render_foam(mesh, (max(size, args.size), max(size, args.size)), film_width=3.0, seed=1)
    reconstruct_frame(img[:256, :256])  # compile the numba kernels outside the timings
    times, cpu, res = [], [], None
    load0 = os.getloadavg()[0]
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        res = reconstruct_frame(img)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    if res is None:
        print(f"foam bench reconstruct: --repeat must be at least 1, got {args.repeat}", file=sys.stderr)
        return 2
    t = float(np.median(times))
    tc = float(np.median(cpu))
    load = 0.5 * (load0 + os.getloadavg()[0])
    found = res.mesh.n_bubbles / mesh.n_bubbles
    print(f"frame {img.shape[0]}x{img.shape[1]}, {mesh.n_bubbles} bubbles drawn, {res.mesh.n_bubbles} in the mesh")
    print(f"reconstruct: median {t:.3f} s per frame over {args.repeat} ({1.0 / t:.2f} frames/s on one core)")
    print(
        f"  median CPU time of this process {tc:.3f} s per frame ({1.0 / tc:.2f} frames per CPU second); "
        f"load average {load:.1f} on {os.cpu_count()} cores (wall time exceeds CPU time on a busy machine)"
    )
    # the same frame side at x4 magnification (bubbles 4x wider, 16x fewer)
    t4, n4, f4 = _time_frame(args.size, args.bubbles / 16.0, args.repeat)
    print(f"x4 magnification: {n4} bubbles drawn, {f4:.4f} found, median {t4:.3f} s per frame")
    per_px = {int(img.shape[0]): t / img.size * 1e9}
    for side in args.sizes:
        ts, ns, fs = _time_frame(side, args.bubbles * (side / args.size) ** 2, max(1, args.repeat // 2))
        per_px[side] = ts / side**2 * 1e9
        print(f"{side}x{side}, {ns} bubbles: median {ts:.3f} s per frame ({per_px[side]:.1f} ns/px, found {fs:.4f})")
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
    print(
        json.dumps(
            {
                "frames_per_s": round(1.0 / t, 3),
                "seconds_per_frame": round(t, 3),
                "cpu_seconds_per_frame": round(tc, 3),
                "frames_per_cpu_s": round(1.0 / tc, 3),
                "load_average": round(load, 2),
                "image_px": int(img.shape[0]),
                "bubbles_drawn": int(mesh.n_bubbles),
                "bubbles_found_fraction": round(found, 4),
                "x4_seconds_per_frame": round(t4, 3),
                "x4_bubbles_drawn": int(n4),
                "x4_bubbles_found_fraction": round(f4, 4),
                "ns_per_px": {str(k): round(v, 2) for k, v in sorted(per_px.items())},
                "track_ms_per_frame_8": round(per_frame[8] * 1e3, 2),
                "track_ms_per_frame_16": round(per_frame[16] * 1e3, 2),
            }
        )
    )
    return 0
