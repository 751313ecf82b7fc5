"""All the paper's measurements on one trajectory, their summary and their figures.

:func:`measure` runs every measurement of :mod:`analysis` on a
:class:`~foammesh.trajectory.Trajectory` (simulated or reconstructed) and returns the raw
results; :func:`summarize` turns them into a JSON-able summary; :func:`analyze` does both,
draws the figures and writes ``summary.json``. Distances in the summary are in mean bubble
diameters D (the first frame's passive bubbles) unless the key says otherwise; lengths in the
trajectory's units (``meta["units"]``).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from analysis.measure import displacement as dsp
from analysis.measure import energy_series, hysteresis, msd, structure, swirl, t1stats
from analysis.measure.cycles import complete_spans, cycle_spans, drive_signal, label_trajectory
from analysis.measure.displacement import fit_range

#: Displacement power-law fit range, in mean diameters from the active site, and as a fraction
#: of the largest vertex distance (keeps the pinned container wall out of the fit).


def measure(traj: Any, mesh0: Any = None, mesh1: Any = None, progress: bool = True) -> dict[str, Any]:
    """Every measurement of the trajectory; ``mesh0``/``mesh1`` (first/last frame meshes, optional)
    give the local energy maps and the foam drawn under the maps."""
    steps = ["cycles", "displacement", "hysteresis", "swirl", "t1", "msd", "structure", "energy"]
    bar = tqdm(steps, desc="analysis", disable=not progress, leave=False)
    res: dict[str, Any] = {"meta": dict(traj.meta), "mesh0": mesh0, "mesh1": mesh1, "traj": traj}
    for step in bar:
        bar.set_postfix_str(step)
        if step == "cycles":
            cyc, ph = label_trajectory(traj)
            spans = complete_spans(cycle_spans(cyc))
            if not spans:
                raise ValueError("trajectory has no complete cycle to measure")
            y_axis = traj.meta.get("y_axis", "up")
            res.update(cycle=cyc, phase=ph, spans=spans, xy=dsp.to_y_up(traj.vertex_xy, y_axis))
            res["center"] = dsp.active_center(traj)
            act = np.searchsorted(traj.bubble_ids, list(traj.meta.get("active_bubbles", [])))
            res["diameter"] = t1stats.mean_bubble_diameter(traj.bubble_area[0], act)
            res["time"] = np.asarray(traj.time, dtype=float)
            try:
                res["drive"] = drive_signal(traj)
            except ValueError:
                res["drive"] = None
        elif step == "displacement":
            res["disp"] = dsp.cycle_displacements(res["xy"], spans, res["center"])
            static = _static_vertices(res["disp"].peak, res["diameter"], mesh0, res["xy"].shape[1])
            res["static"] = static
            res["xy"][:, static] = np.nan  # pinned or motionless: no path to measure
            for name in ("r0", "peak", "peak_radial", "peak_tangential", "non_closing"):
                getattr(res["disp"], name)[:, static] = np.nan
            if res["drive"] is not None:
                s0 = spans[0]
                a = np.sqrt(res["drive"][s0.start : s0.stop] / np.pi)
                ok = np.all(np.isfinite(res["xy"][s0.start : s0.stop]), axis=(0, 2))
                res["flow_ok"] = ok
                res["flow"] = dsp.potential_flow_pathlines(res["xy"][s0.start, ok], res["center"], a)
        elif step == "hysteresis":
            res["hyst"] = hysteresis.cycle_hysteresis(res["xy"], spans)
        elif step == "swirl":
            period = float(traj.meta.get("period") or 0.0) or None
            res["swirl"] = swirl.cycle_swirl(res["time"], res["xy"], spans, period)
        elif step == "t1":
            res["t1"] = t1stats.trajectory_t1_stats(traj, n_cycles=None)
            res["t1"]["counts"] = t1stats.t1_counts_per_cycle(traj.t1, np.array([s.cycle for s in spans]))
            res["t1_raw"] = traj.t1
            ev = dict(traj.t1, xy=dsp.to_y_up(np.asarray(traj.t1["xy"], dtype=float).reshape(-1, 2), y_axis))
            rev = res["t1"]["reversible"]
            res["t1_paths"] = {"reversible": t1stats.event_paths(res["xy"], spans, ev, rev, True, last_cycle=True),
                               "irreversible": t1stats.event_paths(res["xy"], spans, ev, rev, False)}  # fmt: skip
        elif step == "msd":
            res["msd"] = msd.trajectory_msd(traj, n_bins=4)
        elif step == "structure":
            res["structure"] = structure.trajectory_structure(traj)
        elif step == "energy":
            res["energy"] = energy_series.trajectory_energy(traj)
            if mesh0 is not None and energy_series.local_energy_available():
                res["energy_map0"] = energy_series.local_energy(mesh0, 3 * res["diameter"])
            if mesh1 is not None and energy_series.local_energy_available():
                m0 = res.get("energy_map0")
                grid = None if m0 is None else (m0.x, m0.y)
                res["energy_map1"] = energy_series.local_energy(mesh1, 3 * res["diameter"], grid=grid)
                if m0 is not None:
                    res["energy_change_map"] = energy_series.local_energy_change(m0, res["energy_map1"])
            if mesh0 is not None and mesh1 is not None and energy_series.local_energy_available():
                res["site_energy"] = energy_series.site_energy(mesh0, mesh1, res["center"], res["diameter"],
                                                               res["meta"].get("y_axis", "up"))  # fmt: skip
    return res


#: A vertex whose peak displacement stays below this fraction of D in every cycle is motionless.
STATIC_FRACTION = 1e-9


def _static_vertices(peak: np.ndarray, diameter: float, mesh0: Any, nv: int) -> np.ndarray:
    """Vertices left out of the path measures: pinned in ``mesh0`` (the container wall), or
    moving less than ``STATIC_FRACTION`` x D in every cycle."""
    with np.errstate(invalid="ignore"):
        static = ~np.any(peak > STATIC_FRACTION * diameter, axis=0)
    if mesh0 is not None:
        pin = np.zeros(nv, dtype=bool)
        n = min(nv, len(mesh0.pinned))
        pin[:n] = mesh0.pinned[:n]
        static |= pin
    return static


def _fit(r: np.ndarray, y: np.ndarray, lo: float, hi: float) -> dict[str, float]:
    try:
        p, k, err = dsp.power_law_fit(r, y, lo, hi)
    except ValueError:
        return {"exponent": float("nan"), "prefactor": float("nan"), "stderr": float("nan")}
    return {"exponent": p, "prefactor": k, "stderr": err}


def _f(x: Any) -> Any:
    """JSON-able: arrays to lists, NaN/inf to None."""
    if isinstance(x, dict):
        return {str(k): _f(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_f(v) for v in x]
    if isinstance(x, np.ndarray):
        return _f(x.tolist())
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


def _distance_histogram(dist: np.ndarray, rev: np.ndarray) -> dict[str, Any]:
    """T1 counts per 1-D-wide distance bin (mean diameters from the site), all and by class."""
    d = np.asarray(dist, dtype=float)
    edges = np.arange(0.0, max(np.nanmax(d) if len(d) else 0.0, 1.0) + 1.0 + 1e-9, 1.0)
    rev = np.asarray(rev, dtype=bool)
    return {"edges": edges, "all": np.histogram(d, edges)[0], "reversible": np.histogram(d[rev], edges)[0],
            "irreversible": np.histogram(d[~rev], edges)[0]}  # fmt: skip


def _paths_summary(ev: dict[str, Any] | None) -> dict[str, Any] | None:
    """The JSON part of :func:`analysis.measure.t1stats.event_paths`: event, cycle, vertices, medians."""
    if ev is None:
        return None
    return {"event": ev["event"], "cycle": ev["cycle"], "vertices": ev["vertices"],
            "inverse_aspect_ratio_median": float(np.nanmedian(ev["inverse_aspect_ratio"])),
            "closure_median": float(np.nanmedian(ev["closure"]))}  # fmt: skip


def summarize(res: dict[str, Any]) -> dict[str, Any]:
    """The JSON-able summary of :func:`measure`'s results (see the module docstring for units)."""
    d, disp, D = res["disp"], res["disp"], res["diameter"]
    lo, hi = fit_range(res)
    cycles = [int(c) for c in disp.cycles]
    pooled = _fit(d.r0, d.peak, lo, hi)
    per_cycle = [_fit(d.r0[i], d.peak[i], lo, hi)["exponent"] for i in range(len(cycles))]
    nc_fit = [_fit(d.r0[i], d.non_closing[i], lo, hi)["exponent"] for i in range(len(cycles))]
    h = res["hyst"]
    classes = {
        name: [float(np.mean(h["path_class"][i][h["path_class"][i] >= 0] == k)) for i in range(len(cycles))]
        for k, name in hysteresis.PATH_CLASSES.items()
    }
    sw = res["swirl"]["swirl"]
    flips, mask = swirl.swirl_flips(sw)
    decided = (sw[1:] != 0) & (sw[:-1] != 0)
    agree = (np.sign(res["hyst"]["area"]) == -sw) & (sw != 0)
    corr_bins = np.arange(0.0, 15.0 + 1e-9, 0.5) * D
    ctr = 0.5 * (corr_bins[1:] + corr_bins[:-1])
    corr_len = []
    for i, s in enumerate(res["spans"]):
        c = swirl.sign_correlation(res["xy"][s.start], sw[i], corr_bins)
        corr_len.append(swirl.correlation_length(ctr, c) / D)
    t1 = res["t1"]
    cnt = t1["counts"]
    e = res["energy"]
    st = res["structure"]
    m = res["msd"]
    summary = {
        "n_frames": int(len(res["time"])),
        "n_cycles": len(cycles),
        "n_vertices": int(np.sum(np.any(np.isfinite(res["xy"][:, :, 0]), axis=0))),
        "n_static_vertices": int(np.sum(res["static"])),
        "units": res["meta"].get("units", "m"),
        "y_axis_input": res["meta"].get("y_axis", "up"),
        "swirl_convention": "CW = +1, CCW = -1, y up (image data mirrored before measuring)",
        "source": res["meta"].get("source", ""),
        "mean_bubble_diameter": D,
        "cycles": cycles,
        "t1_per_cycle": {k: v for k, v in cnt.items() if k != "cycles"},
        "t1_total": int(len(t1["distance"])),
        "t1_region_of_influence_diameters": t1["region_of_influence"],
        "t1_median_distance_diameters": float(np.median(t1["distance"])) if len(t1["distance"]) else None,
        "t1_distance_histogram_diameters": _distance_histogram(t1["distance"], t1["reversible"]),
        "t1_paths": {k: _paths_summary(v) for k, v in res["t1_paths"].items()},
        "local_energy_density_near_site": res.get("site_energy"),
        "displacement_exponent": pooled["exponent"],
        "displacement_exponent_stderr": pooled["stderr"],
        "displacement_prefactor": pooled["prefactor"],
        "displacement_exponent_per_cycle": per_cycle,
        "displacement_fit_range_diameters": [lo / D, hi / D],
        "non_closing_exponent_per_cycle": nc_fit,
        "non_closing_median_per_cycle": [float(np.nanmedian(d.non_closing[i])) for i in range(len(cycles))],
        "inverse_aspect_ratio_median_per_cycle": [float(np.nanmedian(h["inv_ar"][i])) for i in range(len(cycles))],
        "path_class_fraction_per_cycle": classes,
        "swirl_cw_fraction_per_cycle": [float(np.mean(sw[i][sw[i] != 0] > 0)) for i in range(len(cycles))],
        "swirl_flips_per_cycle": [int(x) for x in flips],
        "swirl_flip_fraction_per_cycle": [float(flips[i] / max(decided[i].sum(), 1)) for i in range(len(flips))],
        "swirl_area_sign_agreement": float(agree.sum() / max((sw != 0).sum(), 1)),
        "swirl_correlation_length_diameters_per_cycle": corr_len,
        "energy_per_cycle": e["per_cycle"],
        "total_film_length_per_cycle": e["length_per_cycle"],
        "energy_unit": e["unit"],
        "energy_relative_change": e["relative_change"],
        "polydispersity": st["polydispersity"],
        "mean_sides": float(np.mean(st["sides"])),
        "short_film_fraction_per_cycle": st["short_fraction"],
        "msd_lag_cycles": m["lag"],
        "msd": m["msd"],
        "msd_radial_bins": m["bins"],
        "msd_radial": m["radial"],
    }
    return _f(summary)


def analyze(
    traj: Any,
    out_dir: str | Path,
    mesh0: Any = None,
    mesh1: Any = None,
    progress: bool = True,
    frames: Sequence[Any] | None = None,
) -> dict[str, Any]:
    """Measure ``traj``, draw all figures into ``out_dir/figures`` and write ``out_dir/summary.json``;
    returns the summary (with the list of figure files under ``"figures"``).

    ``frames`` are the experiment's source frames, one :class:`~analysis.reconstruction.frames.FrameRef` per
    trajectory frame (a reconstructed run's ``frames.csv``): their stroboscopic forward average
    (:func:`analysis.measure.strobe.frames_strobe`, the first and the last window of
    :data:`~analysis.measure.strobe.FRAMES_WINDOW` cycles) is drawn as ``figS_strobe_frames``, listed in
    the summary under ``"frames_strobe"``, and the first frame is drawn under the segmented foam
    of Fig. 2a. They are read before anything is measured, so an unreadable frame fails at once
    with a :class:`~analysis.reconstruction.frames.FrameError` naming its file."""
    from analysis.measure import figures
    from analysis.measure.strobe import frames_strobe, trajectory_strobe

    out = Path(out_dir)
    windows = photo = None
    if frames is not None:
        from analysis.reconstruction.frames import read_frame

        cyc, _ = label_trajectory(traj)
        windows = frames_strobe(frames, cyc)
        photo = read_frame(frames[0])
    out.mkdir(parents=True, exist_ok=True)
    res = measure(traj, mesh0, mesh1, progress)
    res["photo0"] = photo
    summary = summarize(res)
    if windows is not None:
        summary["frames_strobe"] = [
            {"frames": w.frames.tolist(), "cycles": w.cycles.tolist(), "mode": "mean"} for w in windows
        ]
    fig_dir = out / "figures"
    fig_dir.mkdir(exist_ok=True)
    files = figures.draw_all(res, fig_dir, progress=progress, strobe=trajectory_strobe(traj), frames_strobe=windows,
                             workers=min(2, os.cpu_count() or 1))  # fmt: skip
    summary["figures"] = sorted(f"figures/{Path(f).name}" for f in files)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


def report(s: dict[str, Any], out: Path) -> str:
    """A few lines summarising ``summary.json`` for the terminal."""
    t1 = s["t1_per_cycle"]
    return "\n".join(
        [
            f"{s['n_cycles']} cycles, {s['n_frames']} frames, {s['n_vertices']} vertices, "
            f"D = {s['mean_bubble_diameter']:.4g} {s['units']}",
            "displacement exponent "
            + (
                f"{s['displacement_exponent']:.3f} +- {s['displacement_exponent_stderr']:.3f}"
                if s.get("displacement_exponent") is not None
                else "not fitted (too few vertices in the far field)"
            ),
            f"T1 per cycle: reversible {t1['reversible']}, irreversible {t1['irreversible']}",
            f"  inflation {t1['inflation']}, deflation {t1['deflation']}",
            f"swirl flips per cycle {s['swirl_flips_per_cycle']}",
            f"energy per cycle ({s['energy_unit']}): {', '.join(f'{x:.6g}' for x in s['energy_per_cycle'])}"
            f" (last vs first {s['energy_relative_change']:+.3g})",
            f"wrote summary.json and {len(s['figures'])} figure files in figures/ to {out}",
        ]
    )
