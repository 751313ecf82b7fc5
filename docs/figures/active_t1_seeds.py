"""Pool per-seed ``foam bench cycles`` runs into a study file like ``active_t1_seeds_1d.json``.

Run from the repository root, after one ``foam bench cycles ... --seed S > S.out`` per seed::

    python docs/figures/active_t1_seeds.py OUT.json "STUDY TEXT" "COMMAND" PLANNED 0.out 1.out ...

``PLANNED`` is the comma-separated list of seeds planned. Each ``.out`` file's last line is the
bench's JSON object; the runs are pooled by :func:`solvers.dynamics.bench_cycles.pooled`. Runs
already in ``OUT.json`` are kept (a seed's newer run replaces its older one), so seeds can be added
as they finish; ``complete`` says whether every planned seed is in.

The Lloyd-foam studies (``active_t1_seeds_1d.json``) were relaxed by the continuation, the
bench's only relaxation then: a seed added to them must be run with ``--relax continuation``
(``foam bench cycles`` relaxes by Newton's method by default, which reaches another equilibrium
of the same foam). Runs from before the option have no ``relax_method`` and count as
``continuation``; runs relaxed differently are not pooled together (an error names the seeds).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path


def main() -> None:
    """Read the runs, pool them and write ``OUT.json``."""
    from solvers.dynamics.bench_cycles import pooled

    out, study, command, planned, *files = sys.argv[1:]
    seeds = [int(s) for s in planned.split(",")]
    old = json.loads(Path(out).read_text()) if Path(out).exists() else {}
    runs = {r["seed"]: r for r in old.get("runs", [])}
    for f in files:
        r = json.loads(Path(f).read_text().strip().splitlines()[-1])
        runs[r["seed"]] = r
    done = sorted(s for s in runs if s in seeds)
    methods = {s: runs[s].get("relax_method", "continuation") for s in done}
    if len(set(methods.values())) > 1:
        raise SystemExit(f"runs relaxed differently cannot be pooled (seed: relax_method): {methods}")
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    doc = {
        "study": study,
        "complete": done == sorted(seeds),
        "seeds_planned": seeds,
        "seeds_finished": done,
        "made_by": sorted({*old.get("made_by", []), command}),
        "code_commit": old.get("code_commit", commit),
        "pooled_over_finished_seeds": pooled([runs[s] for s in done]),
        "runs": [runs[s] for s in done],
    }
    text = json.dumps({k: v for k, v in doc.items() if k != "runs"}, indent=1)
    rows = ",\n".join("  " + json.dumps(r) for r in doc["runs"])
    Path(out).write_text(text[:-2] + f',\n "runs": [\n{rows}\n ]\n}}\n')


if __name__ == "__main__":
    main()
