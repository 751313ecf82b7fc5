"""Draw the figures of the concepts page with foammesh itself.

Run from the repository root: ``python docs/figures/make_figures.py``. It writes
``docs/figures/t1.png`` (a T1 on a honeycomb: before and after, with the
faces and vertices named as in :mod:`foammesh.topology`) and
``docs/figures/arc_sign.png`` (the arc-height sign convention of
:mod:`foammesh.arcs`). The PNGs are committed so the docs build needs no plotting.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)
import numpy as np  # noqa: E402

import foammesh as fm  # noqa: E402
from foammesh import arcs  # noqa: E402

HERE = Path(__file__).resolve().parent


def _central_film(mesh: fm.FoamMesh) -> int:
    """The T1-able film whose midpoint is closest to the centre of the foam."""
    ends = mesh.film_ends()
    centre = mesh.xy[mesh.vertex_ids()].mean(axis=0)
    best, best_d = -1, np.inf
    for f in mesh.film_ids():
        if not mesh.can_t1(int(f)):
            continue
        a, b = ends[f]
        d = float(np.hypot(*((mesh.xy[a] + mesh.xy[b]) / 2 - centre)))
        if d < best_d:
            best, best_d = int(f), d
    return best


def _draw(ax: plt.Axes, mesh: fm.FoamMesh, film: int, ends: tuple[int, int], names: dict[int, str], title: str) -> None:
    """Films of ``mesh`` (``film`` in red, half-edge 2f as an arrow), its end vertices ``ends`` and named bubbles."""
    pts = mesh.sample_films(24)
    for f in mesh.film_ids():
        colour, width = ("tab:red", 2.5) if f == film else ("0.25", 1.2)
        ax.plot(pts[f, :, 0], pts[f, :, 1], color=colour, lw=width, solid_capstyle="round")
    h0, h1 = int(mesh.he_origin[2 * film]), int(mesh.he_origin[2 * film + 1])
    pa, pb = mesh.xy[h0], mesh.xy[h1]
    ax.annotate(
        "", xy=pa + 0.8 * (pb - pa), xytext=pa + 0.2 * (pb - pa), arrowprops={"arrowstyle": "->", "color": "tab:red"}
    )
    # Vertex labels (by id: the T1 keeps them) beside the dots, away from the film's midpoint.
    mid = (pa + pb) / 2
    for v, label in zip(ends, ("a", "b"), strict=True):
        ax.plot(*mesh.xy[v], "o", color="tab:red", ms=5)
        off = mesh.xy[v] - mid
        off = off / np.hypot(*off) * 0.35 * np.hypot(*(pb - pa))
        ax.text(*(mesh.xy[v] + off), label, color="tab:red", ha="center", va="center", fontsize=12)
    centroids = mesh.bubble_centroids()
    for bubble, label in names.items():
        ax.text(*centroids[bubble], label, ha="center", va="center", fontsize=15, weight="bold")
    ax.set_title(title)
    ax.set_aspect("equal")
    ax.axis("off")


def t1_figure(path: Path) -> None:
    """Before and after a T1 on the central film of a pinned 5 x 5 honeycomb, zoomed on the four bubbles."""
    mesh = fm.honeycomb(5, 5, bubble_diameter=1.0)
    film = _central_film(mesh)
    before = mesh.copy()
    ends = (int(mesh.he_origin[2 * film]), int(mesh.he_origin[2 * film + 1]))
    event = mesh.t1(film)
    lost, gained = event.lost, event.gained
    names = {lost[0]: "L", lost[1]: "R", gained[0]: "C", gained[1]: "D"}
    fig, axes = plt.subplots(1, 2, figsize=(8, 4))
    _draw(axes[0], before, film, ends, names, "before: L and R share film f")
    _draw(axes[1], mesh, film, ends, names, "after T1(f): C and D share it")
    cen = before.bubble_centroids()[list(names)]
    lo, hi = cen.min(axis=0) - 0.75, cen.max(axis=0) + 0.75
    for ax in axes:
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def arc_sign_figure(path: Path) -> None:
    """One film with height h > 0: chord a -> b, the arc bulging to its right, the segment he_bubble[2f] gains."""
    a, b, h = np.array([0.0, 0.0]), np.array([2.0, 0.0]), 0.45
    arc = arcs.sample_arc(a, b, h, 64)
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.fill(arc[:, 0], arc[:, 1], color="tab:blue", alpha=0.25, lw=0)
    ax.plot(arc[:, 0], arc[:, 1], color="tab:red", lw=2.5)
    ax.plot([a[0], b[0]], [a[1], b[1]], "--", color="0.4", lw=1)
    ax.annotate("", xy=(1.55, 0.08), xytext=(0.45, 0.08), arrowprops={"arrowstyle": "->", "color": "k"})
    ax.text(1.0, 0.16, "half-edge 2f", ha="center", fontsize=10)
    ax.annotate("", xy=(1.0, -h), xytext=(1.0, 0.0), arrowprops={"arrowstyle": "<->", "color": "tab:red", "shrinkA": 0})
    ax.text(1.06, -h / 2 - 0.03, "h > 0", color="tab:red", fontsize=11)
    ax.text(0.55, -0.2, "segment\ngained by\nhe_bubble[2f]", color="tab:blue", fontsize=9, ha="center", va="center")
    ax.text(1.0, 0.75, "he_bubble[2f]  (left of 2f)", ha="center", fontsize=11)
    ax.text(1.0, -0.85, "he_bubble[2f+1]  (right of 2f)", ha="center", fontsize=11)
    for p, label in ((a, "a = he_origin[2f]"), (b, "b = he_origin[2f+1]")):
        ax.plot(*p, "o", color="k", ms=5)
        ax.text(p[0], p[1] + 0.12, label, ha="center", fontsize=9)
    ax.set_xlim(-0.6, 2.6)
    ax.set_ylim(-1.05, 1.0)
    ax.set_aspect("equal")
    ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    t1_figure(HERE / "t1.png")
    arc_sign_figure(HERE / "arc_sign.png")
