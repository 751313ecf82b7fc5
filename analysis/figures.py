"""The paper's figures from :func:`analysis.pipeline.measure`'s results (matplotlib, Agg; PNG + SVG).

Laid out as the paper's figures where the data allow: Fig. 2 (displacement field: pathlines,
drive, ``|u|`` vs r with the power-law fit and the potential-flow prediction, path classes,
non-closing and 1/AR vs r per cycle), SI Fig. 7 (potential-flow pathlines over the measured
ones), Fig. 4 (T1s: tangential field with events, density vs distance, counts vs time, reversible
vs irreversible per cycle), Fig. 5 (swirl maps over the foam, flip map, flips per cycle, flips vs
distance, sign correlation), Fig. 6 (global energy vs time and per cycle, local energy maps over
the foam), and the SI's MSD, structure and stroboscopic figures. All maps are drawn y up (image
data mirrored), distances in mean bubble diameters D.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from tqdm import tqdm  # noqa: E402

from analysis import hysteresis, swirl  # noqa: E402
from analysis.displacement import polar_parts, to_y_up  # noqa: E402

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
    ax.add_collection(LineCollection(seg, colors=color, linewidths=lw, zorder=0, rasterized=len(seg) > 2000))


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


def fig2_displacement(res: dict[str, Any], out: Path) -> list[Path]:
    """The paper's Fig. 2 (b-g)."""
    from analysis.pipeline import fit_range

    D, c, spans, disp = res["diameter"], res["center"], res["spans"], res["disp"]
    nc = len(spans)
    cols = _cmap_cycles(nc)
    fig, ax = plt.subplots(2, 3, figsize=(15, 9.5))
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
    if res["drive"] is not None:
        a.plot(t, res["drive"] / res["drive"][0], "k-")
        for k, col in ((0, "tab:orange"), (2, "tab:cyan")):
            m = res["phase"] == k
            a.fill_between(t, 0, 1, where=m, transform=a.get_xaxis_transform(), color=col, alpha=0.2, lw=0)
        a.set(xlabel="time (s)", ylabel="active area / initial", title="(c) drive (inflation / deflation shaded)")
    a = ax[0, 2]
    lo, hi = fit_range(res)
    for i in (0, nc - 1):
        a.loglog(disp.r0[i] / D, disp.peak[i] / D, ".", ms=2, color=cols[i], label=f"cycle {disp.cycles[i]}")
    from analysis.displacement import power_law_fit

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
    t1, raw = res["t1"], res["t1_raw"]
    cand = np.flatnonzero(t1["reversible"] == reversible)
    ax.set(aspect="equal", title=f"{label} T1: nearby vertex paths")
    spans = {s.cycle: s for s in res["spans"]}
    cand = [e for e in cand if int(raw["cycle"][e]) in spans]
    if not cand:
        ax.text(0.5, 0.5, "no such event", transform=ax.transAxes, ha="center")
        return
    e = cand[0]
    s = spans[int(raw["cycle"][e])]
    xy = to_y_up(np.asarray(raw["xy"][e], dtype=float), res["meta"].get("y_axis", "up"))
    p = res["xy"][s.start : s.stop]
    d = np.hypot(*(p[0] - xy).T)
    d[~np.all(np.isfinite(p), axis=(0, 2))] = np.inf
    near = np.argsort(d)[:6]
    for v in near:
        ax.plot(*p[:, v].T, "-", lw=1.2)
        ax.plot(*p[0, v], "ko", ms=3)
    ax.plot(*xy, "bx", ms=8)
    ax.set_xlabel(f"cycle {s.cycle}; dots: start of the cycle, x: the event")


def fig4_t1(res: dict[str, Any], out: Path) -> list[Path]:
    """The paper's Fig. 4 (a, c, e, f, h) and reversible vs irreversible T1s per cycle."""
    D, c, s0, t1 = res["diameter"], res["center"], res["spans"][0], res["t1"]
    raw = res["t1_raw"]
    fig, ax = plt.subplots(2, 3, figsize=(18, 10))
    for a, rev, label in ((ax[0, 2], True, "(e) reversible"), (ax[1, 2], False, "(f) irreversible")):
        _t1_paths(a, res, rev, label)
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
        m = sw == val
        ax.scatter(*p[m].T, s=5, color=col, label=lab)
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


def _energy_map(ax: plt.Axes, fig: plt.Figure, res: dict[str, Any], key: str, title: str) -> None:
    from analysis.energy_series import map_arrays

    x, y, e = map_arrays(res[key], res["meta"].get("y_axis", "up"))
    im = ax.imshow(e, origin="lower", extent=(x[0], x[-1], y[0], y[-1]), cmap="magma", vmin=0, vmax=1)
    _frame_foam(ax, res, which=int(key.endswith("1")))
    fig.colorbar(im, ax=ax, label="local energy, min-max normalised (r = 3 D)")
    ax.plot(*res["center"], "c+", ms=12)
    ax.set(aspect="equal", title=title)


def fig6_energy(res: dict[str, Any], out: Path) -> list[Path]:
    """The paper's Fig. 6 (f-i): global energy vs time and per cycle, local energy maps."""
    e = res["energy"]
    maps = [k for k in ("energy_map0", "energy_map1") if res.get(k) is not None]
    fig, ax = plt.subplots(1, 2 + len(maps), figsize=(6 * (2 + len(maps)), 5))
    ax[0].plot(e["time"], e["normalised"], "k-", lw=0.8)
    for s in res["spans"]:
        ax[0].axvline(res["time"][s.start], color="0.8", lw=0.5)
    ax[0].set(xlabel="time (s)", ylabel="total film length / initial", title="(f) global energy")
    ax[1].plot(np.arange(len(e["per_cycle"])), e["per_cycle"] / e["per_cycle"][0], "ko-")
    ax[1].set(xlabel="cycle (first frame; last point: end)", ylabel="energy / initial", title="(g) energy per cycle")
    for a, k in zip(ax[2:], maps, strict=True):
        _energy_map(a, fig, res, k, "(h) local energy, start" if k.endswith("0") else "(i) local energy, end")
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
    from analysis.structure import pdf_cdf, side_distribution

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


def draw_all(res: dict[str, Any], out: Path, progress: bool = True, strobe: np.ndarray | None = None) -> list[Path]:
    """Every figure into ``out``; returns the files written."""
    jobs = [fig2_displacement, fig_potential_flow, fig4_t1, fig5_swirl, fig6_energy, fig_msd, fig_structure]
    files: list[Path] = []
    for f in tqdm(jobs, desc="figures", disable=not progress, leave=False):
        files += f(res, out)
    if strobe is not None and len(strobe):
        files += fig_strobe(strobe[-1], out)
    return files
