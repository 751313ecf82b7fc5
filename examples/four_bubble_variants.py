"""The four-bubble phase diagram (the paper's Fig. 5g) for each model variant: cooperate or compete per point.

Each run relaxes the four-bubble cluster and drives the left bubble through one sine cycle
(:func:`solvers.models.four_bubble.four_bubble`); both swirl frames (lab, cluster centroid)
come from the same run. Variants:

- ``free``: the free cluster, overdamped (the model's default);
- ``pinned``: the outer vertices held at their relaxed positions;
- ``inertial``: the paper's second-order model by RK4 at the documented masses (1e-7 kg);
  costly (steps of ~2 us), so only at period 1 s and, at ratio 1, periods up to 10 s;
- ``heavy``: the same with masses of 1e-5 kg (a hundred times the documented ones; the paper
  says its paths are robust to large changes of the masses), on the whole grid;
- ``left``: the disorder ratio made by changing the left's gas instead of the top's;
- ``split``: the disorder ratio made by changing both the top's and the left's gas;
- ``swapped``: bottom and right gas asymmetry reversed (bottom 1.15, right 0.85);
- ``mild``: a milder bottom/right asymmetry (bottom 0.95, right 1.05).

By default a quick look (ratios 1 and 0.4 x periods 1 and 5 s; free, pinned and heavy);
``--full`` runs the grid ratio {1, 0.9, 0.7, 0.4, 0.2} x period {1, 2, 5, 10, 20} s and every
variant (about 10 min of one core for the overdamped variants, plus ~1 h for ``inertial``
under load; points already in the table are kept). Writes ``four_bubble_variants.json``
(every point's signed areas) and
``four_bubble_variants.png`` (one panel per variant and frame: red = compete, blue = cooperate,
white = a zero area) to OUTPUT_DIR.

Run: python examples/four_bubble_variants.py [OUTPUT_DIR] [--full] [--only NAME ...]
"""

import argparse
import json
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from solvers.dynamics.params import Params
from solvers.models.four_bubble import four_bubble

RATIOS = (1.0, 0.9, 0.7, 0.4, 0.2)
PERIODS = (1.0, 2.0, 5.0, 10.0, 20.0)
VARIANTS = {
    "free": {},
    "pinned": {"boundary": "pinned"},
    "inertial": {"dynamics": "inertial"},
    "heavy": {"dynamics": "inertial", "params": Params(vertex_mass=1e-5, film_mass=1e-5)},
    "left": {"disorder": "left"},
    "split": {"disorder": "split"},
    "swapped": {"bottom_gas": 1.15, "right_gas": 0.85},
    "mild": {"bottom_gas": 0.95, "right_gas": 1.05},
}


QUICK = ("free", "pinned", "heavy")


def points(name: str, full: bool) -> list[tuple[float, float]]:
    """The grid points a variant runs (the inertial one at the documented masses only a few)."""
    if not full:
        return [(r, p) for r in (1.0, 0.4) for p in (1.0, 5.0)]
    grid = [(r, p) for r in RATIOS for p in PERIODS]
    if name == "inertial":
        return [(r, p) for r, p in grid if p == 1.0 or (r == 1.0 and p <= 10.0)]
    return grid


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="example_output", type=Path)
    ap.add_argument("--full", action="store_true", help="the whole grid and every variant")
    ap.add_argument("--only", nargs="*", default=None, choices=list(VARIANTS), help="these variants only")
    args = ap.parse_args()
    names = args.only if args.only is not None else list(VARIANTS) if args.full else list(QUICK)
    args.out.mkdir(parents=True, exist_ok=True)
    table = args.out / "four_bubble_variants.json"
    rows = json.loads(table.read_text()) if table.exists() else []
    done = {(r["variant"], r["ratio"], r["period"]) for r in rows}
    for name in names:
        for ratio, period in points(name, args.full):
            if (name, ratio, period) in done:
                continue
            t0 = time.perf_counter()
            res = four_bubble(ratio, period, **VARIANTS[name])  # type: ignore[arg-type]
            res.update(variant=name, seconds=time.perf_counter() - t0)
            rows.append(res)
            table.write_text(json.dumps(rows, indent=1))
            print(f"{name:9s} ratio {ratio:4.2f} period {period:5.1f} s: A {res['area_a_lab']:+.2e} "
                  f"B {res['area_b_lab']:+.2e} (lab), A {res['area_a_centroid']:+.2e} B {res['area_b_centroid']:+.2e}"
                  f" (centroid) m^2, {res['seconds']:.1f} s", flush=True)  # fmt: skip
    panels = [(v, f) for v in VARIANTS for f in ("lab", "centroid") if any(r["variant"] == v for r in rows)]
    ncol = 4
    nrow = -(-len(panels) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol, 3.0 * nrow), squeeze=False)
    for ax in axes.flat[len(panels) :]:
        ax.axis("off")
    for ax, (v, frame) in zip(axes.flat, panels, strict=False):
        grid = np.full((len(RATIOS), len(PERIODS)), np.nan)
        for r in rows:
            if r["variant"] == v:
                i, j = RATIOS.index(r["ratio"]), PERIODS.index(r["period"])
                grid[i, j] = np.sign(r[f"area_a_{frame}"]) * np.sign(r[f"area_b_{frame}"])
        ax.imshow(grid, cmap="coolwarm_r", vmin=-1, vmax=1, origin="upper", aspect="auto")
        for i in range(len(RATIOS)):
            for j in range(len(PERIODS)):
                if np.isfinite(grid[i, j]):
                    ax.text(j, i, "coop" if grid[i, j] > 0 else "comp" if grid[i, j] < 0 else "0", ha="center",
                            va="center", fontsize=7)  # fmt: skip
        ax.set_xticks(range(len(PERIODS)), [f"{p:g}" for p in PERIODS])
        ax.set_yticks(range(len(RATIOS)), [f"{r:g}" for r in RATIOS])
        ax.set_xlabel("period (s)")
        ax.set_ylabel("gas ratio top / left")
        ax.set_title(f"{v}, {frame} frame", fontsize=9)
    fig.suptitle("four bubbles: A and B cooperate (blue) or compete (red)")
    fig.tight_layout()
    fig.savefig(args.out / "four_bubble_variants.png", dpi=120)
    print(f"wrote {table} and {args.out / 'four_bubble_variants.png'}")


if __name__ == "__main__":
    main()
