"""The study of ``docs/active_t1_study.rst``: T1s under cyclic inflation on initial foams of each kind.

Run from the repository root (each run is minutes of CPU on 300 bubbles; they run one after the other)::

    python docs/figures/active_t1_study.py run OUT --bubbles 300 --kinds voronoi,polydisperse --seeds 0,1
    python docs/figures/active_t1_study.py draw OUT      # -> docs/figures/active_t1_study.png

``run`` builds each foam with :func:`solvers.dynamics.initial.initial_foam`, drives its central
bubble through the paper's ramp-hold protocol (32 s cycles, ``--radius-change`` mean diameters,
default 1), analyses the run as ``foam analyze`` does (``OUT/<kind>_<n>_<seed>/summary.json`` and
``figures/``) and appends one JSON line per run to ``OUT/runs.jsonl``: the T1 counts by class and
half cycle, every T1's distance from the site (mean diameters), the film length per area near the
site before and after, the vertex-path shapes, and the short-film statistics
(:func:`solvers.dynamics.initial.short_film_fraction`) before and after. ``draw`` plots them.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def run(out: Path, n: int, kinds: list[str], seeds: list[int], radius_change: float, cycles: int) -> None:
    """Build, drive and analyse every (kind, seed); one JSON line each in ``out / "runs.jsonl"``."""
    import foammesh as fm
    from analysis.measure.pipeline import analyze
    from solvers.dynamics.drive import RampHold
    from solvers.dynamics.initial import initial_foam, short_film_fraction
    from solvers.dynamics.params import Params
    from solvers.dynamics.simulation import Simulation

    out.mkdir(parents=True, exist_ok=True)
    for kind in kinds:
        for seed in seeds:
            d = out / f"{kind}_{n}_{seed}"
            t = time.perf_counter()
            mesh = initial_foam(n, kind, seed=seed)
            build = time.perf_counter() - t
            d.mkdir(parents=True, exist_ok=True)
            fm.save(mesh, d / "initial.foam.npz")
            mesh0 = mesh.copy()
            sim = Simulation(mesh, Params(), RampHold(period=32.0, ramp_fraction=0.25), out=d,
                             radius_change=radius_change, record_every=1.0, vtk=False, progress=False)  # fmt: skip
            t, c = time.perf_counter(), time.process_time()
            try:
                traj = sim.run(cycles)
            finally:
                sim.close()
            wall, cpu = time.perf_counter() - t, time.process_time() - c
            fm.save(mesh, d / "final.foam.npz")
            s = analyze(traj, d, mesh0, mesh, progress=False)
            pos = np.array([r.event.position for r in sim.t1_log], dtype=float).reshape(-1, 2)
            c0 = mesh0.bubble_centroids()[sim.active[0]]
            rec = {"kind": kind, "seed": seed, "bubbles": mesh0.n_bubbles, "radius_change": radius_change,
                   "cycles": cycles, "wall_s": wall, "cpu_s": cpu, "build_s": build,
                   "films_before": short_film_fraction(mesh0), "films_after": short_film_fraction(mesh),
                   "t1_dist": (np.hypot(*(pos - c0).T) / sim.drive.diameter).round(2).tolist(),
                   "t2": len(sim.t2_log),
                   **{k: s.get(k) for k in ("t1_per_cycle", "t1_total", "t1_median_distance_diameters", "t1_paths",
                                            "local_energy_density_near_site", "energy_relative_change")}}  # fmt: skip
            with open(out / "runs.jsonl", "a") as f:
                f.write(json.dumps(rec, default=float) + "\n")
            print(f"{kind} seed {seed}: {len(sim.t1_log)} T1s, {cpu:.0f} s CPU", flush=True)


def draw(jsonl: list[Path], png: Path) -> None:
    """Four panels from the runs' JSON lines: T1s by class per kind, distances, site energy, short films."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    recs = [json.loads(line) for p in jsonl for line in p.read_text().splitlines() if line.strip()]
    kinds = list(dict.fromkeys(r["kind"] for r in recs))
    fig, ax = plt.subplots(1, 4, figsize=(20, 4.4))
    for i, k in enumerate(kinds):
        rs = [r for r in recs if r["kind"] == k]
        for j, r in enumerate(rs):
            x = i + 0.25 * (j - (len(rs) - 1) / 2)
            rev, irr = sum(r["t1_per_cycle"]["reversible"]), sum(r["t1_per_cycle"]["irreversible"])
            late = sum(r["t1_per_cycle"]["irreversible"][1:])
            ax[0].bar(x, irr, 0.2, color="tab:purple", label="irreversible" if i == j == 0 else None)
            ax[0].bar(x, rev, 0.2, bottom=irr, color="tab:green", label="reversible" if i == j == 0 else None)
            ax[0].plot(x, late, "k_", ms=12, label="irreversible after cycle 1" if i == j == 0 else None)
            ax[2].plot([i - 0.1, i + 0.1], [100 * v for v in r["local_energy_density_near_site"]["relative_change"]],
                       "o-", color=f"C{j}")  # fmt: skip
            f0, f1 = r["films_before"], r["films_after"]
            ax[3].plot(f0["lengths_diameters"], 100 * np.array(f0["fraction"]), "o-", color=f"C{i}",
                       label=f"{k}, seed {r['seed']}")  # fmt: skip
            ax[3].plot(f1["lengths_diameters"], 100 * np.array(f1["fraction"]), "x--", color=f"C{i}")
        dist = np.concatenate([np.asarray(r["t1_dist"], dtype=float) for r in rs])
        ax[1].hist(dist, bins=np.arange(0, 10.5, 0.5), histtype="step", lw=2, label=f"{k} ({dist.size} T1s)")
    ax[0].set_xticks(range(len(kinds)), kinds)
    ax[0].set(ylabel="T1s in the run (one bar per seed)", title="T1s by class")
    ax[0].legend(fontsize=8)
    ax[1].axvspan(4, 8, color="0.9", label="paper: 4-8 D")
    ax[1].set(xlabel="distance from the active site / D", ylabel="T1s", title="T1 distances (all seeds)")
    ax[1].legend(fontsize=8)
    ax[2].axhline(0, color="0.5", lw=0.5)
    ax[2].set_xticks(range(len(kinds)), kinds)
    ax[2].set(ylabel="film length per area, end / start - 1 (%)", title="energy near the site (left 3 D, right 6 D)")
    ax[3].set(xlabel="film chord / D", ylabel="interior films shorter (%)", title="short films (o start, x end)")
    ax[3].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(png)
    print(table(recs))


def table(recs: list[dict]) -> str:
    """The runs as an RST list-table: kind, seed, amplitude, T1s per cycle by class, distances,
    site energy change, short films, CPU."""
    rows = [["foam", "seed", "amp. (D)", "reversible / cycle", "irreversible / cycle", "infl. / defl.",
             "median (max) dist. (D)", "energy 3 D, 6 D", "films < 0.05, < 0.1 D: start -> end", "CPU s"]]  # fmt: skip
    for r in recs:
        c = r["t1_per_cycle"]
        d = np.asarray(r["t1_dist"], dtype=float)
        e = r["local_energy_density_near_site"]["relative_change"]
        f0, f1 = r["films_before"]["fraction"], r["films_after"]["fraction"]
        rows.append([r["kind"], str(r["seed"]), f"{r['radius_change']:g}", ",".join(map(str, c["reversible"])),
                     ",".join(map(str, c["irreversible"])), f"{sum(c['inflation'])} / {sum(c['deflation'])}",
                     f"{np.median(d):.2f} ({d.max():.2f})" if d.size else "-",
                     f"{100 * e[0]:+.2f} %, {100 * e[1]:+.2f} %",
                     f"{100 * f0[1]:.2f}, {100 * f0[2]:.2f} -> {100 * f1[1]:.2f}, {100 * f1[2]:.2f} %",
                     f"{r['cpu_s']:.0f}"])  # fmt: skip
    out = [".. list-table::", "   :header-rows: 1", ""]
    for row in rows:
        out.append("   * - " + row[0])
        out += [f"     - {x}" for x in row[1:]]
    return "\n".join(out)


def main() -> None:
    """Command line: ``run OUT [options]`` or ``draw OUT [OUT ...]``."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("out", type=Path)
    r.add_argument("--bubbles", type=int, default=300)
    r.add_argument("--kinds", default="voronoi,polydisperse")
    r.add_argument("--seeds", default="0,1")
    r.add_argument("--radius-change", type=float, default=1.0)
    r.add_argument("--cycles", type=int, default=4)
    d = sub.add_parser("draw")
    d.add_argument("out", type=Path, nargs="+")
    d.add_argument("--png", type=Path, default=HERE / "active_t1_study.png")
    a = p.parse_args()
    if a.cmd == "run":
        run(a.out, a.bubbles, a.kinds.split(","), [int(s) for s in a.seeds.split(",")], a.radius_change, a.cycles)
    else:
        draw([o / "runs.jsonl" if o.is_dir() else o for o in a.out], a.png)


if __name__ == "__main__":
    main()
