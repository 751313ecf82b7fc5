"""The paper's figures from :func:`analysis.measure.pipeline.measure`'s results (matplotlib, Agg; PNG + SVG).

Laid out as the paper's figures where the data allow: Fig. 2 (displacement field: the segmented
foam with its vertices, over the first photograph for a reconstruction; pathlines, drive, ``|u|``
vs r with the power-law fit and the potential-flow prediction, path classes, non-closing and 1/AR
vs r per cycle), SI Fig. 7 (potential-flow pathlines over the measured ones), Fig. 4 (T1s:
tangential field with events, density vs distance, an example event's four bubbles before and
after, the paths near a reversible and an irreversible one, counts vs time, reversible vs
irreversible per cycle), Fig. 5 (swirl maps over the foam, flip map, flips per cycle, flips vs
distance, sign correlation), Fig. 6 (global energy vs time and per cycle, local energy maps over
the foam), and the SI's MSD, structure and stroboscopic figures (Fig. 1d: the rendered vertices
and, for a reconstruction, the photographs). All maps are drawn y up (image data mirrored),
distances in mean bubble diameters D. Fig. 3 (the three-film vertex model), Fig. 5g-h (the
four-bubble model) and Fig. 6a-e (the statistical edge model) are models, not trajectory data.
"""

from __future__ import annotations

import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from tqdm import tqdm  # noqa: E402

from analysis.measure import hysteresis, swirl  # noqa: E402
from analysis.measure.displacement import polar_parts, to_y_up  # noqa: E402

CW_COLOR, CCW_COLOR = "tab:blue", "tab:red"  # the paper's Fig. 5: CW blue, CCW red


def save(fig: plt.Figure, out: Path, name: str) -> list[Path]:
    """Write ``fig`` as ``out/name.png`` and ``out/name.svg``, close it, return both paths."""
    paths = [out / f"{name}.png", out / f"{name}.svg"]
    fig.savefig(paths[0], dpi=110)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths


def draw_foam(ax: plt.Axes, mesh: Any, y_axis: str = "up", color: str = "0.6", lw: float = 0.5) -> None:
    """Draw the films of ``mesh`` (sampled arcs) on ``ax``, converted to y up."""
    seg = to_y_up(mesh.sample_films(8), y_axis)
    seg = seg[np.all(np.isfinite(seg), axis=(1, 2))]
    ax.add_collection(LineCollection(list(seg), colors=color, linewidths=lw, zorder=0, rasterized=len(seg) > 2000))


def binned(x: np.ndarray, y: np.ndarray, bins: np.ndarray, stat: str = "median") -> np.ndarray:
    """Median (or mean) of ``y`` in each bin of ``x``; NaN for empty bins."""
    x, y = np.ravel(x), np.ravel(y)
    ok = np.isfinite(x) & np.isfinite(y)
    idx = np.digitize(x[ok], bins) - 1
    f = np.median if stat == "median" else np.mean
    return np.array([f(y[ok][idx == j]) if np.any(idx == j) else np.nan for j in range(len(bins) - 1)])


def _cmap_cycles(n: int) -> list[Any]:
    return [plt.cm.viridis(i / max(n - 1, 1)) for i in range(n)]


def _near(res: dict[str, Any], frame: int, radius_d: float) -> np.ndarray:
    p = res["xy"][frame]
    r = np.hypot(*(p - res["center"]).T) / res["diameter"]
    return np.flatnonzero(np.isfinite(r) & (r < radius_d))


def _frame_foam(ax: plt.Axes, res: dict[str, Any], which: int = 0) -> None:
    first, last = res.get("mesh0"), res.get("mesh1")
    mesh = (last if last is not None else first) if which else (first if first is not None else last)
    if mesh is not None:
        draw_foam(ax, mesh, res["meta"].get("y_axis", "up"))


def _panel_segmentation(ax: plt.Axes, res: dict[str, Any]) -> None:
    """Fig. 2a: the first frame as segmented and tracked: films (the first mesh), vertices (red)
    and bubble centroids (blue), over the first photograph (``res["photo0"]``) when the run is a
    reconstruction in pixels with image rows downwards."""
    y_axis = res["meta"].get("y_axis", "up")
    traj = res.get("traj")
    photo = res.get("photo0")
    over = photo is not None and res["meta"].get("units") == "px" and y_axis == "down"
    if over and photo is not None:
        h, w = photo.shape[:2]  # pixel (row, col) has its centre at (x, y) = (col, row): y up is -row
        ax.imshow(photo, cmap="gray", extent=(-0.5, w - 0.5, -(h - 0.5), 0.5), interpolation="nearest", zorder=-1)
    mesh = res.get("mesh0") if res.get("mesh0") is not None else res.get("mesh1")
    if mesh is not None:
        draw_foam(ax, mesh, y_axis, color="tab:cyan" if over else "0.35", lw=0.6)
    v = to_y_up(traj.vertex_xy[0], y_axis) if traj is not None else res["xy"][0]
    b = to_y_up(traj.bubble_xy[0], y_axis) if traj is not None else np.empty((0, 2))
    ms = 2.0 if len(v) < 5000 else 1.0
    ax.plot(*v.T, ".", color="red", ms=ms, label="vertices")
    ax.plot(*b.T, "+", color="tab:blue", ms=ms + 1, mew=0.6, label="bubble centroids")
    ax.plot(*res["center"], "k+" if not over else "y+", ms=14, mew=1.5)
    ax.set(aspect="equal", xticks=[], yticks=[])
    ax.set_title("(a) segmented foam, first frame" + (" (over the photograph)" if over else ""))
    ax.legend(fontsize=8, loc="upper right", markerscale=2)


def _shade_phases(ax: plt.Axes, t: np.ndarray, phase: np.ndarray) -> None:
    """Shade inflation (orange) and deflation (cyan) frames, each from its time to the next frame's."""
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    ends = np.r_[t[1:], t[-1] + dt]
    for k, col in ((0, "tab:orange"), (2, "tab:cyan")):
        m = np.r_[False, np.asarray(phase) == k, False].astype(np.int8)
        for i, j in zip(np.flatnonzero(np.diff(m) == 1), np.flatnonzero(np.diff(m) == -1), strict=True):
            ax.axvspan(t[i], ends[j - 1], color=col, alpha=0.2, lw=0)


def fig2_displacement(res: dict[str, Any], out: Path) -> list[Path]:
    """The paper's Fig. 2 (a-g)."""
    from analysis.measure.displacement import fit_range

    D, c, spans, disp = res["diameter"], res["center"], res["spans"], res["disp"]
    nc = len(spans)
    cols = _cmap_cycles(nc)
    fig = plt.figure(figsize=(21, 9.5))
    gs = fig.add_gridspec(2, 4, width_ratios=(1.4, 1, 1, 1))
    _panel_segmentation(fig.add_subplot(gs[:, 0]), res)
    ax = np.array([[fig.add_subplot(gs[r, k + 1]) for k in range(3)] for r in range(2)])
    s0 = spans[0]
    a = ax[0, 0]
    sel = _near(res, s0.start, 3.0)
    _frame_foam(a, res)
    segs = [res["xy"][s0.start : s0.stop, v] for v in sel]
    a.add_collection(LineCollection(segs, colors="tab:red", linewidths=1.2))
    a.plot(*c, "k+", ms=12)
    a.set(xlim=(c[0] - 3 * D, c[0] + 3 * D), ylim=(c[1] - 3 * D, c[1] + 3 * D), aspect="equal")
    a.set_title(f"(b) vertex pathlines, cycle {s0.cycle}")
    a = ax[0, 1]
    t = res["time"]
    _shade_phases(a, t, res["phase"])
    if res["drive"] is not None:
        a.plot(t, res["drive"] / res["drive"][0], "k-")
        a.set(xlabel="time (s)", ylabel="active area / initial", title="(c) drive (inflation / deflation shaded)")
    else:  # e.g. a reconstruction: the phases come from the period, no active bubble is tracked
        a.set(xlabel="time (s)", yticks=[], title="(c) drive phases (no drive recorded)")
    a = ax[0, 2]
    lo, hi = fit_range(res)
    for i in (0, nc - 1):
        a.loglog(disp.r0[i] / D, disp.peak[i] / D, ".", ms=2, color=cols[i], label=f"cycle {disp.cycles[i]}")
    from analysis.measure.displacement import power_law_fit

    rr = np.geomspace(lo, hi, 20)
    try:
        p, k, err = power_law_fit(disp.r0, disp.peak, lo, hi)
        a.loglog(rr / D, k * rr**p / D, "k-", label=f"fit: exponent {p:.2f} ± {err:.2f}")
    except ValueError:
        pass
    if res["drive"] is not None:
        ar = np.sqrt(res["drive"][s0.start : s0.stop] / np.pi)
        pred = np.sqrt(rr**2 + ar.max() ** 2 - ar[0] ** 2) - rr
        a.loglog(rr / D, pred / D, "k--", label="potential flow")
    a.set(xlabel="r / D", ylabel="peak |u| / D", title="(d) displacement vs distance")
    a.legend(fontsize=8)
    a = ax[1, 0]
    h = res["hyst"]
    x0 = 0.0
    for k, name in hysteresis.PATH_CLASSES.items():
        cand = np.flatnonzero(h["path_class"][0] == k)
        if len(cand) == 0:
            continue
        v = cand[np.argmax(disp.peak[0, cand])]
        p = res["xy"][s0.start : s0.stop, v]
        q = (p - p[0]) / max(disp.peak[0, v], 1e-300)
        a.plot(q[:, 0] + x0, q[:, 1], "-", lw=1.2)
        a.plot(x0, 0, "ko", ms=3)
        a.text(x0, 1.3, f"{name}\n1/AR={h['inv_ar'][0, v]:.2f}", ha="center", fontsize=8)
        x0 += 3.0
    a.set(xlim=(-1.5, max(x0, 3.0) - 1.5), ylim=(-1.6, 2.0), aspect="equal", xticks=[], yticks=[])
    a.set_title("(e) path classes (largest, scaled)")
    bins = np.arange(0, np.nanmax(disp.r0) / D + 2, 2.0)
    bc = 0.5 * (bins[1:] + bins[:-1])
    for i in range(nc):
        ax[1, 1].semilogy(bc, binned(disp.r0[i] / D, disp.non_closing[i] / D, bins), "-o", ms=3, color=cols[i])
        ax[1, 2].plot(bc, binned(disp.r0[i] / D, h["inv_ar"][i], bins), "-o", ms=3, color=cols[i])
    ax[1, 1].set(xlabel="r / D", ylabel="non-closing distance / D (median)", title="(f) non-closing, per cycle")
    ax[1, 2].set(xlabel="r / D", ylabel="1 / aspect ratio (median)", title="(g) hysteresis, per cycle")
    sm = plt.cm.ScalarMappable(cmap="viridis", norm=plt.Normalize(disp.cycles[0], disp.cycles[-1]))
    fig.colorbar(sm, ax=ax[1, 2], label="cycle")
    fig.tight_layout()
    return save(fig, out, "fig2_displacement")


def fig_potential_flow(res: dict[str, Any], out: Path) -> list[Path]:
    """SI Fig. 7: potential-flow source/sink pathlines (black) over the measured ones (colour)."""
    if "flow" not in res:
        return []
    D, c, s0 = res["diameter"], res["center"], res["spans"][0]
    ok = np.flatnonzero(res["flow_ok"])
    near = np.isin(ok, _near(res, s0.start, 6.0))
    fig, ax = plt.subplots(1, 2, figsize=(11, 5.5))
    pred = [res["flow"][:, j] for j in np.flatnonzero(near)]
    meas = [res["xy"][s0.start : s0.stop, ok[j]] for j in np.flatnonzero(near)]
    ax[0].add_collection(LineCollection(pred, colors="k", linewidths=1))
    ax[0].set_title("potential-flow pathlines")
    r = np.hypot(*(res["xy"][s0.start, ok[near]] - c).T)
    ax[1].add_collection(LineCollection(meas, cmap="plasma", array=r / D, linewidths=1))
    ax[1].add_collection(LineCollection(pred, colors="k", linewidths=0.6))
    ax[1].set_title(f"measured (colour: r/D) and predicted (black), cycle {s0.cycle}")
    for a in ax:
        _frame_foam(a, res)
        a.plot(*c, "r+", ms=10)
        a.set(xlim=(c[0] - 6 * D, c[0] + 6 * D), ylim=(c[1] - 6 * D, c[1] + 6 * D), aspect="equal")
    fig.tight_layout()
    return save(fig, out, "figS_potential_flow")


def _t1_paths(ax: plt.Axes, res: dict[str, Any], reversible: bool, label: str) -> None:
    """Paths, over the event's cycle, of the 6 vertices nearest the first (reversible or not) T1."""
    ax.set(aspect="equal", title=f"{label} T1: nearby vertex paths")
    ev = res["t1_paths"]["reversible" if reversible else "irreversible"]
    if ev is None:
        ax.text(0.5, 0.5, "no such event", transform=ax.transAxes, ha="center")
        return
    p = ev["paths"]
    for k in range(p.shape[1]):
        ax.plot(*p[:, k].T, "-", lw=1.2)
        ax.plot(*p[0, k], "ko", ms=3)
    xy = to_y_up(np.asarray(res["t1_raw"]["xy"][ev["event"]], dtype=float), res["meta"].get("y_axis", "up"))
    ax.plot(*xy, "bx", ms=8)
    ax.set_xlabel(f"cycle {ev['cycle']}; dots: start of the cycle, x: the event; "
                  f"median 1/AR {np.nanmedian(ev['inverse_aspect_ratio']):.2f}, "
                  f"closure {np.nanmedian(ev['closure']):.2f}")  # fmt: skip


def _bubble_column(traj: Any, ids: np.ndarray) -> np.ndarray:
    """Columns of bubble ``ids`` in the trajectory's bubble arrays, -1 for an id not in it (or -1)."""
    bid = np.asarray(traj.bubble_ids)
    col = np.minimum(np.searchsorted(bid, ids), len(bid) - 1)
    return np.where((np.asarray(ids) >= 0) & (bid[col] == ids), col, -1)


def t1_example(res: dict[str, Any], radius_d: float = 3.0) -> dict[str, Any] | None:
    """The T1 drawn as Fig. 4d: the first event whose four bubbles (lost pair, then gained pair)
    are inside the foam with finite centroids in the frames just before and at/after it.

    Returns None if there is none, else ``event`` (index in ``t1``), ``frames`` (before, after:
    the last frame earlier than the event and the first frame at or after it), ``ids`` (4,),
    ``xy`` (2, 4, 2) the four centroids in those frames (y up), ``at`` (2,) the event (y up) and
    ``others`` the indices of the other events of the same after-frame within ``radius_d`` D."""
    traj, raw = res.get("traj"), res["t1_raw"]
    if traj is None or len(raw["time"]) == 0:
        return None
    y_axis = res["meta"].get("y_axis", "up")
    time = res["time"]
    t = np.asarray(raw["time"], dtype=float)
    after = np.minimum(np.searchsorted(time, t, side="left"), len(time) - 1)
    at = to_y_up(np.asarray(raw["xy"], dtype=float).reshape(-1, 2), y_axis)
    for e in range(len(t)):
        k1 = int(after[e])
        if k1 == 0:
            continue
        ids = np.r_[np.asarray(raw["lost"][e]), np.asarray(raw["gained"][e])].astype(np.int64)
        col = _bubble_column(traj, ids)
        if np.any(col < 0):
            continue
        xy = to_y_up(traj.bubble_xy[[k1 - 1, k1]][:, col], y_axis)
        if not np.all(np.isfinite(xy)):
            continue
        near = np.hypot(*(at - at[e]).T) <= radius_d * res["diameter"]
        others = np.flatnonzero((after == k1) & near & (np.arange(len(t)) != e))
        return {"event": e, "frames": (k1 - 1, k1), "ids": ids, "xy": xy, "at": at[e], "others": others}
    return None


def _t1_neighbourhood(ax: plt.Axes, res: dict[str, Any], ex: dict[str, Any], which: int) -> None:
    """One side (0 before, 1 after) of Fig. 4d: the bubble adjacency (centroid links) around the
    four bubbles, the lost (red) or gained (blue) contact, the four bubbles and the event (x)."""
    traj, D = res["traj"], res["diameter"]
    y_axis = res["meta"].get("y_axis", "up")
    k = ex["frames"][which]
    c = to_y_up(traj.bubble_xy[k], y_axis)
    pairs, _ = traj.films(k)
    cols = _bubble_column(traj, np.asarray(pairs).ravel()).reshape(-1, 2)
    cols = cols[np.all(cols >= 0, axis=1)]
    p = ex["xy"][which]
    a0 = p.mean(axis=0)  # the view: the four bubbles and a diameter around them
    half = max(2.0 * D, float(np.max(np.hypot(*(p - a0).T))) + D)
    seg = c[cols]
    mid = seg.mean(axis=1)
    keep = np.all(np.isfinite(seg), axis=(1, 2)) & (np.hypot(*(mid - a0).T) < 1.5 * half)
    ax.add_collection(LineCollection(seg[keep], colors="0.6", linewidths=0.8, zorder=0))
    pair, col, name = (p[:2], "tab:red", "lost") if which == 0 else (p[2:], "tab:blue", "gained")
    ax.plot(*pair.T, "-", color=col, lw=3, label=f"contact {name} in the T1")
    ax.plot(*p[:2].T, "o", color="tab:red", ms=7)
    ax.plot(*p[2:].T, "s", color="tab:blue", ms=7)
    for q, i in zip(p, ex["ids"], strict=True):
        ax.annotate(str(int(i)), q, textcoords="offset points", xytext=(5, 5), fontsize=8)
    raw = res["t1_raw"]
    if which == 1 and len(ex["others"]):
        o = to_y_up(np.asarray(raw["xy"], dtype=float).reshape(-1, 2)[ex["others"]], y_axis)
        ax.plot(*o.T, "o", mfc="none", mec="magenta", ms=14, mew=1.5, label="other T1s, same frame")
    ax.plot(*ex["at"], "x", color="k", ms=9)
    ax.set(xlim=(a0[0] - half, a0[0] + half), ylim=(a0[1] - half, a0[1] + half), aspect="equal")
    side = "before" if which == 0 else "after"
    ax.set_title(f"(d) T1 at t = {float(raw['time'][ex['event']]):.4g} s: {side} (frame {k})")
    ax.legend(fontsize=8, loc="upper right")


def fig4_t1(res: dict[str, Any], out: Path) -> list[Path]:
    """The paper's Fig. 4 (a, c, d, e, f, h) and reversible vs irreversible T1s per cycle."""
    D, c, s0, t1 = res["diameter"], res["center"], res["spans"][0], res["t1"]
    raw = res["t1_raw"]
    fig, ax = plt.subplots(2, 4, figsize=(24, 10))
    for a, rev, label in ((ax[0, 2], True, "(e) reversible"), (ax[1, 2], False, "(f) irreversible")):
        _t1_paths(a, res, rev, label)
    ex = t1_example(res)
    for which, a in enumerate(ax[:, 3]):
        if ex is None:
            a.text(0.5, 0.5, "no T1 with four tracked bubbles", transform=a.transAxes, ha="center")
            a.set_title("(d) a T1: the four bubbles")
        else:
            _t1_neighbourhood(a, res, ex, which)
    ax = ax[:, :2]
    a = ax[0, 0]
    p = res["xy"][s0.start : s0.stop]
    u = p - p[0]
    ur, ut = polar_parts(u, p[0], c)
    kmax = np.nanargmax(np.where(np.isfinite(ut), np.hypot(ur, ut), -1), axis=0)
    utk = ut[kmax, np.arange(ut.shape[1])]
    _frame_foam(a, res)
    lim = np.nanpercentile(np.abs(utk / D), 98) or 1.0
    sc = a.scatter(*p[0].T, c=utk / D, s=4, cmap="coolwarm", vmin=-lim, vmax=lim)
    fig.colorbar(sc, ax=a, label="tangential displacement / D (CCW > 0), at peak |u|")
    xy = to_y_up(np.asarray(raw["xy"], dtype=float).reshape(-1, 2), res["meta"].get("y_axis", "up"))
    a.plot(*xy.T, "o", mfc="none", mec="tab:blue", ms=5, label="T1")
    a.plot(*c, "k+", ms=12)
    a.set(aspect="equal", title="(a) tangential displacement and T1 events")
    a.legend(fontsize=8, loc="upper right")
    a = ax[0, 1]
    dist = t1["distance"]
    first5 = np.asarray(raw["cycle"]) < (res["spans"][0].cycle + 5)
    bins = np.arange(0, max(np.nanmax(res["disp"].r0) / D, 1) + 1, 1.0)
    if len(dist):
        cnt, _ = np.histogram(dist[first5], bins=bins)
        dens = cnt / (np.pi * (bins[1:] ** 2 - bins[:-1] ** 2))
        a.bar(bins[:-1], dens, width=1, align="edge", color="tab:blue")
        a.axvline(t1["region_of_influence"], color="k", ls="--", label="80 % of events within")
        a.legend(fontsize=8)
    a.set(xlabel="distance from active site / D", ylabel="T1s per D² (first 5 cycles)", title="(c) T1 spatial density")
    a = ax[1, 0]
    t = np.asarray(raw["time"], dtype=float)
    ph = np.asarray(raw["phase"])
    tb = np.linspace(res["time"][0], res["time"][-1], max(8 * len(res["spans"]), 10) + 1)
    infl, defl = (ph == 0) | (ph == 1), (ph == 2) | (ph == 3)
    a.hist(
        [t[infl], t[defl]], bins=tb, stacked=True, color=["tab:orange", "tab:cyan"], label=["inflation", "deflation"]
    )
    a.set(xlabel="time (s)", ylabel="T1 events", title="(h) T1s vs time")
    a.legend(fontsize=8)
    a = ax[1, 1]
    cc = t1["counts"]
    x = np.asarray(cc["cycles"])
    a.bar(x - 0.2, cc["reversible"], width=0.4, label="reversible", color="tab:green")
    a.bar(x + 0.2, cc["irreversible"], width=0.4, label="irreversible", color="tab:purple")
    a.set(xlabel="cycle", ylabel="T1 events", title="reversible (undone in the cycle) vs irreversible")
    a.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, out, "fig4_t1")


def _swirl_map(ax: plt.Axes, res: dict[str, Any], i: int, title: str) -> None:
    s = res["spans"][i]
    sw = res["swirl"]["swirl"][i]
    p = res["xy"][s.start]
    _frame_foam(ax, res, which=int(i == len(res["spans"]) - 1))
    for val, col, lab in ((swirl.CW, CW_COLOR, "CW"), (swirl.CCW, CCW_COLOR, "CCW")):
        x, y = p[sw == val].T
        ax.scatter(x, y, s=5, color=col, label=lab)
    ax.plot(*res["center"], "k+", ms=12)
    ax.set(aspect="equal", title=title)
    ax.legend(fontsize=8, loc="upper right", markerscale=2)


def fig5_swirl(res: dict[str, Any], out: Path) -> list[Path]:
    """The paper's Fig. 5 (a-f) and the swirl-sign correlation."""
    spans, D = res["spans"], res["diameter"]
    sw = res["swirl"]["swirl"]
    nc = len(spans)
    fig, ax = plt.subplots(2, 3, figsize=(16, 10))
    _swirl_map(ax[0, 0], res, 0, f"(a) swirl, cycle {spans[0].cycle}")
    _swirl_map(ax[0, 1], res, nc - 1, f"(b) swirl, cycle {spans[-1].cycle}")
    counts, mask = swirl.swirl_flips(sw)
    a = ax[0, 2]
    if nc > 1:
        p = res["xy"][spans[-1].start]
        _frame_foam(a, res, which=1)
        a.scatter(*p[~mask[-1]].T, s=2, color="0.8")
        a.scatter(*p[mask[-1]].T, s=6, color="k", label="flipped")
        a.legend(fontsize=8, loc="upper right")
    a.plot(*res["center"], "r+", ms=12)
    a.set(aspect="equal", title=f"(d) swirl flips, cycle {spans[-1].cycle} vs previous")
    a = ax[1, 0]
    if nc > 1:
        a.plot(res["swirl"]["cycles"][1:], counts, "ko-")
    a.set(xlabel="cycle", ylabel="vertices that flipped", title="(e) swirl flips per cycle")
    a = ax[1, 1]
    r = np.hypot(*(res["xy"][spans[0].start] - res["center"]).T) / D
    bins = np.arange(0, np.nanmax(r) + 2, 2.0)
    if nc > 1:
        decided = (sw[1:] != 0) & (sw[:-1] != 0)
        fr = swirl.flips_by_distance(mask, decided, r, bins)
        cols = _cmap_cycles(nc - 1)
        for k in range(nc - 1):
            a.plot(0.5 * (bins[1:] + bins[:-1]), fr[k], "-o", ms=3, color=cols[k], label=f"{spans[k + 1].cycle}")
        a.legend(fontsize=7, title="cycle", ncol=2)
    a.set(xlabel="r / D", ylabel="fraction flipped", title="(f) flips vs distance")
    a = ax[1, 2]
    cb = np.arange(0.0, 15.0 + 1e-9, 0.5) * D
    cols = _cmap_cycles(nc)
    for i, s in enumerate(spans):
        cr = swirl.sign_correlation(res["xy"][s.start], sw[i], cb)
        a.plot(0.5 * (cb[1:] + cb[:-1]) / D, cr, "-", color=cols[i])
    a.axhline(np.exp(-1), color="k", ls=":", lw=0.8)
    a.axhline(0, color="k", lw=0.5)
    a.set(xlabel="separation / D", ylabel="swirl-sign correlation", title="size of coherent CW/CCW regions")
    fig.tight_layout()
    return save(fig, out, "fig5_swirl")


def fig5c_swirl_cycles(res: dict[str, Any], out: Path) -> list[Path]:
    """The paper's Fig. 5c: the swirl map in each of the first five cycles, and in the last one."""
    spans = res["spans"]
    nc = len(spans)
    ks = list(range(min(5, nc))) + ([nc - 1] if nc > 5 else [])
    fig, ax = plt.subplots(1, len(ks), figsize=(4.2 * len(ks), 4.6), squeeze=False)
    for a, k in zip(ax[0], ks, strict=True):
        _swirl_map(a, res, k, f"cycle {spans[k].cycle}")
    fig.suptitle("(c) swirl per cycle: CW and CCW regions and their boundaries")
    fig.tight_layout()
    return save(fig, out, "fig5c_swirl_cycles")


def _energy_map(ax: plt.Axes, fig: plt.Figure, res: dict[str, Any], key: str, title: str) -> None:
    from analysis.measure.energy_series import map_arrays

    x, y, e = map_arrays(res[key], res["meta"].get("y_axis", "up"))
    im = ax.imshow(e, origin="lower", extent=(x[0], x[-1], y[0], y[-1]), cmap="magma", vmin=0, vmax=1)
    _frame_foam(ax, res, which=int(key.endswith("1")))
    fig.colorbar(im, ax=ax, label="local energy, min-max normalised (r = 3 D)")
    ax.plot(*res["center"], "c+", ms=12)
    ax.set(aspect="equal", title=title)


def fig6_energy(res: dict[str, Any], out: Path) -> list[Path]:
    """The paper's Fig. 6 (f-i): global energy vs time and per cycle, local energy maps (each min-max
    normalised, as the paper's) and (j) their relative change on one scale."""
    e = res["energy"]
    maps = [k for k in ("energy_map0", "energy_map1") if res.get(k) is not None]
    nmap = len(maps) + int(res.get("energy_change_map") is not None)
    fig, ax = plt.subplots(1, 2 + nmap, figsize=(6 * (2 + nmap), 5))
    ax[0].plot(e["time"], e["normalised"], "k-", lw=0.8)
    for s in res["spans"]:
        ax[0].axvline(res["time"][s.start], color="0.8", lw=0.5)
    ax[0].set(xlabel="time (s)", ylabel="total film length / initial", title="(f) global energy")
    ax[1].plot(np.arange(len(e["per_cycle"])), e["per_cycle"] / e["per_cycle"][0], "ko-")
    ax[1].set(xlabel="cycle (first frame; last point: end)", ylabel="energy / initial", title="(g) energy per cycle")
    for a, k in zip(ax[2 : 2 + len(maps)], maps, strict=True):
        _energy_map(a, fig, res, k, "(h) local energy, start" if k.endswith("0") else "(i) local energy, end")
    if res.get("energy_change_map") is not None:  # on one scale: the maps above are each min-max normalised
        from analysis.measure.energy_series import map_arrays

        x, y, _ = map_arrays(res["energy_map1"], res["meta"].get("y_axis", "up"))
        d = res["energy_change_map"][:: -1 if res["meta"].get("y_axis", "up") == "down" else 1]
        lim = max(float(np.nanmax(np.abs(d))), 1e-12) if np.isfinite(d).any() else 1.0
        im = ax[-1].imshow(100 * d, origin="lower", extent=(x[0], x[-1], y[0], y[-1]), cmap="RdBu_r",
                           vmin=-100 * lim, vmax=100 * lim)  # fmt: skip
        _frame_foam(ax[-1], res, which=1)
        fig.colorbar(im, ax=ax[-1], label="film length within 3 D: end / start - 1 (%)")
        ax[-1].plot(*res["center"], "k+", ms=12)
        ax[-1].set(aspect="equal", title="(j) local energy change (blue: annealed)")
    fig.tight_layout()
    return save(fig, out, "fig6_energy")


def fig_msd(res: dict[str, Any], out: Path) -> list[Path]:
    """SI Fig. 9: stroboscopic drift-corrected MSD, all bubbles and in radial bins."""
    m, D = res["msd"], res["diameter"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    lag = m["lag"][1:]
    if not np.any(m["msd"][1:] > 0):  # nothing moved: a log plot would be empty
        for a in ax:
            a.set_xscale("log")
    ax[0].plot(lag, m["msd"][1:] / D**2, "ko-")
    if np.any(m["msd"][1:] > 0):
        for a in ax:
            a.set(xscale="log", yscale="log")
    ax[0].set(xlabel="lag (cycles)", ylabel="MSD / D²", title="MSD of centroids (stroboscopic, drift corrected)")
    b = m["bins"] / D
    for j in range(len(b) - 1):
        ax[1].plot(lag, m["radial"][j, 1:] / D**2, "o-", ms=3, label=f"{b[j]:.0f}-{b[j + 1]:.0f} D")
    ax[1].set(xlabel="lag (cycles)", ylabel="MSD / D²", title="MSD in radial bins")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    return save(fig, out, "figS_msd")


def fig_structure(res: dict[str, Any], out: Path) -> list[Path]:
    """SI: area distribution, side numbers, film-length PDF and CDF, short films per cycle."""
    from analysis.measure.structure import pdf_cdf, side_distribution

    st = res["structure"]
    fig, ax = plt.subplots(1, 4, figsize=(18, 4.2))
    ax[0].hist(st["area_norm"], bins=30, density=True, color="0.5")
    ax[0].set(xlabel="A / <A>", ylabel="PDF", title=f"areas (polydispersity {st['polydispersity']:.2f})")
    n, pn = side_distribution(st["sides"])
    ax[1].bar(n, pn, color="0.5")
    ax[1].set(xlabel="number of sides", ylabel="fraction", title=f"sides (mean {np.mean(st['sides']):.2f})")
    pc = pdf_cdf(st["film_norm"])
    ax[2].plot(pc["centers"], pc["pdf"], "k-", label="PDF")
    a2 = ax[2].twinx()
    a2.plot(pc["sorted"], pc["cdf"], "b-", label="CDF")
    a2.set_ylabel("CDF", color="b")
    ax[2].set(xlabel="film length / mean", ylabel="PDF", title="film lengths")
    ax[3].plot(np.arange(len(st["short_fraction"])), st["short_fraction"], "ko-")
    ax[3].set(xlabel="cycle (first frame)", ylabel="fraction of short films", title="films < 0.25 mean length")
    fig.tight_layout()
    return save(fig, out, "figS_structure")


def fig_strobe(image: np.ndarray, out: Path) -> list[Path]:
    """The stroboscopic forward average (Fig. 1d style) of the last window."""
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.imshow(image, cmap="gray_r", interpolation="nearest")
    ax.set(title="stroboscopic forward average (vertices, first frame of each cycle)", xticks=[], yticks=[])
    fig.tight_layout()
    return save(fig, out, "figS_strobe")


def fig_frames_strobe(windows: list[Any], out: Path) -> list[Path]:
    """Fig. 1d for an experiment: the stroboscopic forward average of its own frames (the first
    frame of successive cycles), one panel per window (:class:`analysis.measure.strobe.StrobeWindow`)."""
    if not windows:
        return []
    lo = min(float(w.image.min()) for w in windows)
    hi = max(float(w.image.max()) for w in windows)
    fig, ax = plt.subplots(1, len(windows), figsize=(6.5 * len(windows), 6.5), squeeze=False)
    for a, w in zip(ax[0], windows, strict=True):
        a.imshow(w.image, cmap="gray", vmin=lo, vmax=max(hi, lo + 1e-12), interpolation="nearest")
        a.set(xticks=[], yticks=[])
        frames = ", ".join(str(int(k)) for k in w.frames)
        a.set_title(f"start of cycles {w.cycles[0]}-{w.cycles[-1]}: mean of frames {frames}", fontsize=10)
    fig.suptitle("stroboscopic forward average of the frames (first frame of successive cycles)")
    fig.tight_layout()
    return save(fig, out, "figS_strobe_frames")


def draw_all(
    res: dict[str, Any],
    out: Path,
    progress: bool = True,
    strobe: np.ndarray | None = None,
    frames_strobe: list[Any] | None = None,
    workers: int = 1,
) -> list[Path]:
    """Every figure into ``out``; returns the files written. ``strobe`` is the rendered-vertex
    forward average (:func:`analysis.measure.strobe.trajectory_strobe`), ``frames_strobe`` the windows of
    the experiment's own frames (:func:`analysis.measure.strobe.frames_strobe`). ``workers`` > 1 draws the
    figures in that many forked processes (matplotlib is single-threaded; ~2x on two cores)."""
    jobs = [fig2_displacement, fig_potential_flow, fig4_t1, fig5_swirl, fig5c_swirl_cycles, fig6_energy, fig_msd,
            fig_structure]  # fmt: skip
    files: list[Path] = []
    if workers > 1 and "fork" in mp.get_all_start_methods():
        with ProcessPoolExecutor(workers, mp_context=mp.get_context("fork")) as pool:
            futures = [pool.submit(f, res, out) for f in jobs]
            for fut in tqdm(futures, desc="figures", disable=not progress, leave=False):
                files += fut.result()
    else:
        for f in tqdm(jobs, desc="figures", disable=not progress, leave=False):
            files += f(res, out)
    if strobe is not None and len(strobe):
        files += fig_strobe(strobe[-1], out)
    if frames_strobe:
        files += fig_frames_strobe(frames_strobe, out)
    return files
