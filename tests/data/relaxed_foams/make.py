"""Write the relaxed foams of this folder (see README.md): ``python tests/data/relaxed_foams/make.py``."""

from pathlib import Path

import foammesh as fm
from analysis.reconstruction.synth import relaxed_foam

HERE = Path(__file__).parent
FOAMS = {
    "poly120_pinned": {"areas": 0.3, "boundary": "pinned", "seed": 1},
    "bidisperse120_free": {"areas": "bidisperse", "boundary": "free", "seed": 1},
    "bidisperse120_free_seed3": {"areas": "bidisperse", "boundary": "free", "seed": 3},
    "bidisperse120_free_seed4": {"areas": "bidisperse", "boundary": "free", "seed": 4},
    "bidisperse120_free_seed15": {"areas": "bidisperse", "boundary": "free", "seed": 15},
    "bidisperse120_free_seed25": {"areas": "bidisperse", "boundary": "free", "seed": 25},
}

if __name__ == "__main__":
    for name, kw in FOAMS.items():
        fm.io.save(relaxed_foam(120, progress=True, **kw), HERE / f"{name}.foam.npz")
