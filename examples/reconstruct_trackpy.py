"""Reconstruct a real foam photograph sequence into tracked meshes, and draw the first frame's mesh on it.

The nine trackpy-foam frames (a quasi-2D dry foam photographed in transmission, see
``shared/data/README.md`` next to the repository) are segmented, turned into one `FoamMesh`
per frame (pixel units, y down), tracked (bubble and vertex ids that persist) and searched
for T1s. A region of interest leaves out the cell walls (x < 48, x > 735) and the liquid and
dark band at the bottom (y > 640). The overlay shows the first frame with the watershed
skeleton (red), the mesh films (cyan), vertices (yellow), bubble centroids (green) and the T1s
found in the sequence (magenta rings).

Run: python examples/reconstruct_trackpy.py [OUTPUT_DIR]
"""

import sys
import time
from pathlib import Path

import numpy as np

from analysis import read_frame, reconstruct_sequence
from analysis.reconstruction.cli import draw_overlay

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "trackpy-foam"
ROI = (48, 0, 735, 640)  # x0, y0, x1, y1 in pixels

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example_output")
files = sorted(DATA.glob("*.tif")) if DATA.is_dir() else []
if not files:
    print(f"trackpy-foam frames not found in {DATA}: nothing to reconstruct (see shared/data/README.md)")
    sys.exit(0)
out.mkdir(parents=True, exist_ok=True)

t0 = time.perf_counter()
seq = reconstruct_sequence(files, roi=ROI)
print(f"{len(files)} frames of {files[0].parent.name} reconstructed and tracked in {time.perf_counter() - t0:.1f} s")
for k, (fr, mesh) in enumerate(zip(seq.frames, seq.meshes, strict=True)):
    mesh.check(geometry=True)
    seg = fr.segmentation
    print(
        f"  frame {k}: {seg.n_labels} regions ({seg.stats['n_border']} cut by the border or ROI), "
        f"mesh of {mesh.n_bubbles} bubbles, {mesh.n_films} films, {mesh.n_vertices} vertices, "
        f"{fr.stats['n_four_fold']} four-fold junctions split"
    )
traj = seq.trajectory
whole = np.isfinite(traj.bubble_area).all(axis=0)
step = np.hypot(*np.diff(traj.bubble_xy[:, whole], axis=0).T)
print(
    f"{seq.stats['n_bubble_tracks']} bubble tracks, {int(whole.sum())} bubbles in the mesh of all {len(files)} frames; "
    f"median drift {np.median(step):.2f} px per frame"
)
print(f"{len(seq.events)} T1 event(s) after the persistence filter")
for e in seq.events:
    print(
        f"  frame {e['frame']}: bubbles {e['lost']} lose contact, {e['gained']} gain it (film {e['film']}) "
        f"at ({e['xy'][0]:.0f}, {e['xy'][1]:.0f}) px"
    )

mesh0 = seq.meshes[0]
t1_xy = np.array([e["xy"] for e in seq.events]).reshape(-1, 2)
png = out / "trackpy_frame0_overlay.png"
draw_overlay(
    read_frame(files[0]),
    seq.frames[0].segmentation.labels,
    png,
    mesh=mesh0,
    centroids=mesh0.bubble_centroids()[mesh0.bubble_ids()],
    t1_xy=t1_xy,
    title=f"{files[0].name}: {mesh0.n_bubbles} bubbles, {mesh0.n_vertices} vertices, {len(seq.events)} T1",
)
print(f"overlay of frame 0 (skeleton red, films cyan, vertices yellow, centroids green, T1s magenta) -> {png}")
