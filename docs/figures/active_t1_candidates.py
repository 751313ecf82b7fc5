"""Compare ``foam bench cycles`` runs of candidate ingredients for the reversible T1s (``docs/active_t1_study.rst``).

Run from the repository root, after one ``foam bench cycles ... --seeds K > NAME.out`` per candidate::

    python docs/figures/active_t1_candidates.py OUT.json NAME=FILE.out[=ARGS] ...

Each ``.out`` file holds the bench's JSON lines (one per seed as it finishes, the pooled line last)
or is a study file of ``active_t1_seeds.py``; every seed's line is read, so a run stopped part-way
still counts its finished seeds. ``ARGS`` is the candidate's bench arguments, recorded as given.
For each candidate the file holds :func:`solvers.dynamics.bench_cycles.pooled` over its seeds and
the comparison figures:

``seeds_with_reversible_late``
    Seeds with a reversible T1 in cycles 8-10, and ``reversible_late`` their count per seed.
``irreversible_first``, ``irreversible_late``
    Irreversible T1s in cycle 1 and in cycles 8-10, summed over the seeds.
``median_distance_diameters``
    Median of the seeds' median T1 distances from the active bubble (mean diameters).
``distance_median_reversible``, ``distance_median_irreversible``, ``distance_fraction_4_to_8``
    Pooled over the seeds whose runs list each T1's distance (``distance_seeds``): the median
    distance of each class, and the fraction of T1s 4-8 D from the site (the paper's region).
``inflation``, ``deflation``
    T1s in the inflating (ramp and hold) and deflating halves of the cycles, summed.
``new_film_deflated_over_t1_length``, ``new_film_deflated_diameters``
    Median over all irreversible T1s of their new film's shortest length at a cycle's end
    (``t1_irreversible_new_film_deflated_m``), over ``t1_length`` and over the mean diameter:
    how far the deflation leaves the film that a reverse T1 would have to shrink below ``t1_length``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np


def runs_of(path: str) -> list[dict[str, Any]]:
    """The per-seed JSON objects of one ``.out`` file (the last of each seed), or the ``runs`` of a study
    file (``active_t1_seeds_*.json``)."""
    seen: dict[int, dict[str, Any]] = {}
    text = Path(path).read_text()
    lines = [text] if text.startswith("{\n") else [ln for ln in text.splitlines() if ln.startswith("{")]
    for line in lines:
        r = json.loads(line)
        for one in r.get("runs", [r]):
            seen[one["seed"]] = one
    return [seen[s] for s in sorted(seen)]


def compare(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The comparison figures of one candidate's seeds (module docstring)."""
    from solvers.dynamics.bench_cycles import pooled

    late_rev = [sum(r["t1_reversible_per_cycle"][7:10]) for r in runs]
    margins = [(m, r["t1_length_m"], r["initial_diameter_m"]) for r in runs
               for m in r.get("t1_irreversible_new_film_deflated_m") or [] if m is not None]  # fmt: skip
    med = [r["t1_median_distance_diameters"] for r in runs if r["t1_median_distance_diameters"] is not None]
    return {
        "seeds": [r["seed"] for r in runs],
        "reversible_late": late_rev,
        "seeds_with_reversible_late": int(sum(x > 0 for x in late_rev)),
        "reversible_per_cycle": [r["t1_reversible_per_cycle"] for r in runs],
        "irreversible_per_cycle": [r["t1_irreversible_per_cycle"] for r in runs],
        "irreversible_first": int(sum(r["t1_irreversible_per_cycle"][0] for r in runs)),
        "irreversible_late": int(sum(sum(r["t1_irreversible_per_cycle"][7:10]) for r in runs)),
        "median_distance_diameters": float(np.median(med)) if med else None,
        "median_distance_diameters_per_seed": med,
        **_distances(runs),
        "inflation": int(sum(sum(r["t1_inflation_per_cycle"]) for r in runs)),
        "deflation": int(sum(sum(r["t1_deflation_per_cycle"]) for r in runs)),
        "new_film_deflated_over_t1_length": float(np.median([m / lc for m, lc, _ in margins])) if margins else None,
        "new_film_deflated_diameters": float(np.median([m / d for m, _, d in margins])) if margins else None,
        "new_film_deflated_below_3_t1_lengths": int(sum(m < 3 * lc for m, lc, _ in margins)),
        "new_film_deflated_count": len(margins),
        "cpu_s": [r["cpu_s"] for r in runs],
        "load_1min": [r["load_1min"] for r in runs],
        "pooled": pooled(runs),
    }


def _distances(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Pooled per-T1 distances (mean diameters) by class, from runs that list them (``t1_distance_diameters``)."""
    have = [r for r in runs if "t1_distance_diameters" in r]
    d = np.array([x for r in have for x in r["t1_distance_diameters"]], dtype=float)
    rev = np.array([x for r in have for x in r["t1_is_reversible"]], dtype=bool)

    def med(x: np.ndarray) -> float | None:
        return float(np.median(x)) if x.size else None

    return {
        "distance_seeds": [r["seed"] for r in have],
        "distance_median_reversible": med(d[rev]),
        "distance_median_irreversible": med(d[~rev]),
        "distance_fraction_4_to_8": float(np.mean((d >= 4) & (d <= 8))) if d.size else None,
        "distance_max": float(d.max()) if d.size else None,
    }


def main() -> None:
    """Read the candidates' runs and write ``OUT.json``."""
    out, *specs = sys.argv[1:]
    doc: dict[str, Any] = {"candidates": {}}
    for spec in specs:
        name, path, *args = spec.split("=", 2)
        runs = runs_of(path)
        doc["candidates"][name] = {"args": args[0] if args else "", **compare(runs), "runs": runs}
    Path(out).write_text(json.dumps(doc, indent=1) + "\n")
    for name, c in doc["candidates"].items():
        print(f"{name:10s} seeds {c['seeds']} rev-late {c['reversible_late']} irr first/late "
              f"{c['irreversible_first']}/{c['irreversible_late']} dist {c['median_distance_diameters']} "
              f"infl/defl {c['inflation']}/{c['deflation']} newfilm/lc {c['new_film_deflated_over_t1_length']} "
              f"(D {c['new_film_deflated_diameters']})")  # fmt: skip


if __name__ == "__main__":
    main()
