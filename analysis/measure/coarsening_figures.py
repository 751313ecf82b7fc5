"""``foam analyze`` on a coarsening run: the measurements of :mod:`analysis.measure.coarsening` and their figures.

Figures (PNG, in ``OUT/figures/``): ``coarsening_growth`` (bubbles and mean area over
time, with the linear fit of the late mean area), ``coarsening_sides`` (``p(n)`` at the
start and the end, ``mu2`` over time against the published 1.2-1.5), ``coarsening_lewis``,
``coarsening_aboav`` (the laws in the last frame, with their fits) and ``coarsening_t2``
(T2s per unit time, by the vanishing bubble's sides).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from analysis.measure.coarsening import measure_coarsening
from foammesh.trajectory import Trajectory

#: The scaling state's mu2 in 2D foams (Glazier, Gross and Stavans 1987; Stavans 1993).
MU2_PUBLISHED = (1.2, 1.5)


def analyze_coarsening(traj: Trajectory, run: Path, out: Path) -> dict[str, Any]:
    """Measure the coarsening run in ``run`` (its ``trajectory.h5``); write ``out/summary.json`` and the figures."""
    from solvers.dynamics.coarsen_io import read_t2

    t2, run_summary = read_t2(run / "trajectory.h5")
    kappa = float(run_summary.get("kappa", float("nan")))
    summary = {"source": "coarsening", "run": run_summary, **measure_coarsening(traj, t2, kappa)}
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    summary["figures"] = draw(summary, t2, fig_dir)
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    return summary


def draw(s: dict[str, Any], t2: dict[str, np.ndarray], fig_dir: Path) -> list[str]:
    """Draw the five figures from a summary; returns their file names."""
    import matplotlib.pyplot as plt

    ser = {k: np.asarray(v, dtype=float) for k, v in s["series"].items()}
    t = ser["time"]
    names = []

    def save(fig: Any, name: str) -> None:
        fig.tight_layout()
        fig.savefig(fig_dir / f"{name}.png", dpi=120)
        plt.close(fig)
        names.append(f"{name}.png")

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.6))
    ax1.plot(t, ser["bubbles"], "o-", ms=3)
    ax1.set(xlabel="time (s)", ylabel="bubbles", yscale="log", title="number of bubbles")
    ax2.plot(t, ser["mean_area"] * 1e6, "o-", ms=3, label="<A>")
    g = s["growth"]
    if np.isfinite(g["rate"]):
        late = t >= t[0] + 0.5 * (t[-1] - t[0])
        a_end = ser["mean_area"][late]
        fit = a_end.mean() + g["rate"] * (t[late] - t[late].mean())
        ax2.plot(t[late], fit * 1e6, "k--", label=f"d<A>/dt = {g['rate_over_kappa']:.2f} kappa")
    ax2.set(xlabel="time (s)", ylabel="mean area (mm$^2$)", title="mean bubble area")
    ax2.legend()
    save(fig, "coarsening_growth")

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.6))
    for key, lab in (("sides_first", "start"), ("sides_last", "end")):
        p = s[key]["p"]
        ns = sorted(int(n) for n in p)
        ax1.plot(ns, [p[n] if n in p else p[str(n)] for n in ns], "o-", label=f"{lab} (mu2 = {s[key]['mu2']:.2f})")
    ax1.set(xlabel="sides n", ylabel="p(n)", title="side distribution (interior bubbles)")
    ax1.legend()
    ax2.plot(t, ser["mu2"], "o-", ms=3)
    ax2.axhspan(*MU2_PUBLISHED, color="0.85", label="published scaling state")
    ax2.set(xlabel="time (s)", ylabel="mu2", title="second moment of p(n)")
    ax2.legend()
    save(fig, "coarsening_sides")

    fig, ax = plt.subplots(figsize=(4.5, 3.6))
    lw = s["lewis"]
    ax.plot(lw["n"], lw["ratio"], "o", label="interior bubbles, last frame")
    if np.isfinite(lw["slope"]):
        n = np.asarray(lw["n"], dtype=float)
        ax.plot(n, lw["intercept"] + lw["slope"] * n, "k--", label=f"slope {lw['slope']:.2f}, n0 = {lw['n0']:.2f}")
    ax.set(xlabel="sides n", ylabel="A_n / <A>", title="Lewis' law")
    ax.legend()
    save(fig, "coarsening_lewis")

    fig, ax = plt.subplots(figsize=(4.5, 3.6))
    aw = s["aboav_weaire"]
    n = np.asarray(aw["n"], dtype=float)
    ax.plot(n, n * np.asarray(aw["m"], dtype=float), "o", label="n m(n), last frame")
    if np.isfinite(aw["a"]):
        ax.plot(n, (6 - aw["a"]) * n + aw["b"], "k--", label=f"a = {aw['a']:.2f}, b = {aw['b']:.1f}")
    ax.set(xlabel="sides n", ylabel="n m(n)", title="Aboav-Weaire law")
    ax.legend()
    save(fig, "coarsening_aboav")

    fig, ax = plt.subplots(figsize=(4.5, 3.6))
    times = np.asarray(t2.get("time", []), dtype=float)
    sides = np.asarray(t2.get("sides", []), dtype=np.int64)
    edges = np.linspace(0.0, float(t[-1]), 11)
    width = np.diff(edges)
    bottom = np.zeros(edges.size - 1)
    for k in (3, 4, 5):
        c, _ = np.histogram(times[sides == k], edges)
        ax.bar(edges[:-1], c / width, width, bottom=bottom, align="edge", label=f"{k}-sided")
        bottom += c / width
    ax.set(xlabel="time (s)", ylabel="T2s per second", title=f"T2s ({times.size})")
    ax.legend()
    save(fig, "coarsening_t2")
    return names


def report(summary: dict[str, Any], out: Path) -> str:
    """A few lines for the terminal, the last one the summary file."""
    ser = summary["series"]
    g, aw, lw = summary["growth"], summary["aboav_weaire"], summary["lewis"]
    return "\n".join([
        f"coarsening: {int(ser['bubbles'][0])} -> {int(ser['bubbles'][-1])} bubbles in {ser['time'][-1]:.4g} s, "
        f"{summary['t2_count']} T2s",
        f"mean area grows at {g['rate_over_kappa']:.3g} kappa (late half, r2 = {g['r2']:.3f}); "
        f"mu2 {summary['sides_first']['mu2']:.3f} -> {summary['sides_last']['mu2']:.3f}",
        f"Lewis slope {lw['slope']:.3f} per side; Aboav-Weaire a = {aw['a']:.3f}",
        str(out / "summary.json"),
    ])  # fmt: skip
