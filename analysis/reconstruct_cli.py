"""`foam reconstruct FRAMES... --out DIR`: photographs to tracked meshes, tables and overlays.

Frames are reconstructed in parallel with dask.distributed (a LocalCluster by
default, ``--scheduler ADDRESS`` for a running cluster), then tracked and
searched for T1s. DIR receives ``meshes/frame_NNNNN.foam.npz`` (native,
:func:`foammesh.save`), ``vtk/frames.pvd`` with one ``.vtu`` per frame,
``tracks.csv`` (bubble id, frame, centroid, area, flags), ``vertices.csv``,
``t1.csv``, ``trajectory.h5`` and ``overlays/frame_NNNNN.png``. Everything is
written to ``DIR.partial`` and renamed to DIR only when complete, so an
interrupted or failed run never leaves a directory that looks finished.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import foammesh as fm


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
    """Write a PNG of ``image`` with the watershed skeleton (red), mesh films (cyan), vertices
    (yellow; four-fold split vertices are ordinary vertices here), bubble centroids (green) and T1s (magenta rings)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, cols = labels.shape
    dpi = 100
    scale = max(1.0, 1000.0 / max(rows, cols))
    fig = plt.figure(figsize=(cols * scale / dpi, rows * scale / dpi), dpi=dpi)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.imshow(image, cmap="gray", interpolation="nearest")
    rgba = np.zeros((rows, cols, 4))
    rgba[labels == 0] = (1.0, 0.1, 0.1, 0.55)
    rgba[labels < 0] = (0.0, 0.0, 0.6, 0.25)
    ax.imshow(rgba, interpolation="nearest")
    if mesh is not None:
        pts = mesh.sample_films(8)
        for f in mesh.film_ids():
            ax.plot(pts[f, :, 0], pts[f, :, 1], "-", color="cyan", lw=0.6)
        v = mesh.vertex_ids()
        ax.plot(mesh.xy[v, 0], mesh.xy[v, 1], ".", color="yellow", ms=2.5)
    if centroids is not None and len(centroids):
        ax.plot(centroids[:, 0], centroids[:, 1], "+", color="lime", ms=3, mew=0.6)
    if t1_xy is not None and len(t1_xy):
        ax.plot(t1_xy[:, 0], t1_xy[:, 1], "o", mfc="none", mec="magenta", ms=12, mew=1.5)
    if title:
        ax.text(5, 15, title, color="yellow", fontsize=9, backgroundcolor=(0, 0, 0, 0.5))
    ax.set_xlim(-0.5, cols - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    ax.axis("off")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
