"""Figures of the statistical edge-length model in the style of the paper's Fig. 6a-e.

(a) the network coloured by susceptibility (red ``chi > 0``, lengthens on inflation; blue
``chi < 0``; opacity the magnitude), (b) cumulative flips against time in cycles (black the
net count, flips back to an edge's initial topology counting -1; red and blue the flips of
edges with initial ``chi > 0`` / ``chi < 0``), (c) edge-length histograms before and after
near the injection site, (d) the coupling matrix ``eta_ij`` for the edges nearest the site,
(e) reversible and irreversible flips per cycle. Lengths in the model's unit ``ell`` (the
mean bubble diameter for a model built from a mesh).
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection

from solvers.models.edge_model import EdgeLengthModel, EdgeModelResult

__all__ = ["figure_6", "plot_coupling", "plot_flips", "plot_flips_per_cycle", "plot_histograms", "plot_network"]

RED, BLUE = "#c0392b", "#2e6db4"


def _distance(model: EdgeLengthModel) -> np.ndarray:
    if model.segments is None or model.site is None:
        return np.arange(model.n_edges, dtype=float)
    return np.hypot(*(model.segments.mean(axis=1) - model.site).T)


def plot_network(ax: Axes, model: EdgeLengthModel) -> None:
    """Panel (a): the edges as chords, red for ``chi > 0``, blue for ``chi < 0``, opacity ``|chi|``."""
    if model.segments is None:
        raise ValueError("the model has no segments to draw (build it with from_mesh or pass segments)")
    mag = np.abs(model.chi) / max(float(np.abs(model.chi).max()), 1e-300)
    colours = np.array([matplotlib.colors.to_rgba(RED if c > 0 else BLUE) for c in model.chi])
    colours[:, 3] = 0.08 + 0.92 * mag
    ax.add_collection(LineCollection(list(model.segments), colors=colours, linewidths=1.6))
    if model.site is not None:
        ax.plot(*model.site, marker="*", color="k", ms=10, label="injection site")
        ax.legend(loc="upper right", frameon=False, fontsize=8)
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_xlabel("x / ell")
    ax.set_ylabel("y / ell")
    ax.set_title("(a) susceptibility chi (red > 0, blue < 0)")


def plot_flips(ax: Axes, result: EdgeModelResult) -> None:
    """Panel (b): cumulative flips against time (cycles), with the drive in grey."""
    nsteps = result.drive.shape[0]
    t = np.arange(1, nsteps + 1) * result.n_cycles / nsteps
    ax.plot(t, np.cumsum(result.net_flips_per_step), color="k", label="net (flips back count -1)")
    ax.plot(t, np.cumsum(result.flips_per_step[:, 0]), color=RED, label="chi > 0 edges")
    ax.plot(t, np.cumsum(result.flips_per_step[:, 1]), color=BLUE, label="chi < 0 edges")
    ax.set_xlabel("time (cycles)")
    ax.set_ylabel("cumulative flips")
    ax.legend(frameon=False, fontsize=8, loc="upper left")
    twin = ax.twinx()
    twin.plot(t, np.cumsum(result.drive), color="0.6", lw=0.8)
    twin.set_ylabel("pumped area (ell^2)", color="0.5")
    ax.set_title("(b) flips under cyclic drive")


def plot_histograms(ax: Axes, model: EdgeLengthModel, result: EdgeModelResult, near: float = 3.0) -> None:
    """Panel (c): histograms of the edge lengths within ``near`` (ell) of the site, before and after."""
    sel = _distance(model) < near if model.site is not None else np.ones(model.n_edges, bool)
    before, after = result.lengths_before[sel], result.lengths_after[sel]
    bins = np.linspace(0.0, max(before.max(), after.max()), 25).tolist()
    ax.hist(before, bins=bins, histtype="stepfilled", color="0.75", label=f"before (mean {before.mean():.3f})")
    ax.hist(after, bins=bins, histtype="step", color="k", lw=1.5,
            label=f"after {result.n_cycles} cycles (mean {after.mean():.3f})")  # fmt: skip
    ax.set_xlabel("edge length / ell")
    ax.set_ylabel("edges")
    ax.legend(frameon=False, fontsize=8)
    ax.set_title(f"(c) edge lengths within {near:g} ell of the site")


def plot_coupling(ax: Axes, model: EdgeLengthModel, n: int = 150) -> None:
    """Panel (d): ``eta_ij`` for the ``n`` edges nearest the site (ordered by distance)."""
    order = np.argsort(_distance(model), kind="stable")[:n]
    sub = model.eta[order][:, order].toarray()
    lim = max(float(np.abs(sub).max()), 1e-300)
    im = ax.imshow(sub, cmap="RdBu_r", vmin=-lim, vmax=lim, interpolation="nearest")
    plt.colorbar(im, ax=ax, label="eta_ij (ell)", shrink=0.8)
    ax.set_xlabel("edge i (by distance to the site)")
    ax.set_ylabel("edge j")
    ax.set_title("(d) coupling matrix eta")


def plot_flips_per_cycle(ax: Axes, result: EdgeModelResult) -> None:
    """Panel (e): reversible and irreversible flips in each cycle."""
    c = np.arange(1, result.n_cycles + 1)
    w = 0.4
    ax.bar(c - w / 2, result.reversible_per_cycle, w, color="0.6", label="reversible")
    ax.bar(c + w / 2, result.irreversible_by_sign[:, 0], w, color=RED, label="irreversible, chi > 0")
    ax.bar(c + w / 2, result.irreversible_by_sign[:, 1], w, bottom=result.irreversible_by_sign[:, 0], color=BLUE,
           label="irreversible, chi < 0")  # fmt: skip
    ax.set_xlabel("cycle")
    ax.set_ylabel("flips")
    ax.set_xticks(c)
    ax.legend(frameon=False, fontsize=8)
    ax.set_title("(e) flips per cycle")


def figure_6(
    model: EdgeLengthModel,
    result: EdgeModelResult,
    path: str | os.PathLike[str],
    *,
    near: float = 3.0,
    n_matrix: int = 150,
) -> Path:
    """The five panels (a)-(e) of the model in one figure, written to ``path``.

    Parameters
    ----------
    model, result : the model and its :meth:`~EdgeLengthModel.run`.
    path : path
        Image file (PNG or any format matplotlib knows by the suffix).
    near : float
        Radius (ell) around the site of the edges in the histograms.
    n_matrix : int
        Edges (nearest the site) shown in the coupling matrix.

    Returns
    -------
    The path written.
    """
    fig = plt.figure(figsize=(15, 9), constrained_layout=True)
    grid = fig.add_gridspec(2, 3)
    plot_network(fig.add_subplot(grid[:, 0]), model)
    plot_flips(fig.add_subplot(grid[0, 1]), result)
    plot_histograms(fig.add_subplot(grid[0, 2]), model, result, near)
    plot_coupling(fig.add_subplot(grid[1, 1]), model, n_matrix)
    plot_flips_per_cycle(fig.add_subplot(grid[1, 2]), result)
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
