"""The coarsening record in a run's trajectory file: the T2 log (group ``t2``) and the run's summary.

:func:`solvers.dynamics.coarsen.coarsen` writes them beside the frames of its HDF5
trajectory; :func:`read_t2` reads them back for the measurements and figures.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np


def write_t2(path: Path, t2: dict[str, np.ndarray], summary: dict[str, Any]) -> None:
    """Add the T2 log (group ``t2``) and the summary (attribute ``coarsen``, JSON) to a trajectory file."""
    import h5py

    with h5py.File(path, "a") as f:
        if "t2" in f:
            del f["t2"]
        g = f.create_group("t2")
        for k, v in t2.items():
            g.create_dataset(k, data=v)
        f.attrs["coarsen"] = json.dumps(summary)


def read_t2(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The T2 log and the summary :func:`write_t2` stored in a trajectory file (empty if none)."""
    import h5py

    with h5py.File(path, "r") as f:
        t2 = {k: f["t2"][k][()] for k in f["t2"]} if "t2" in f else {}
        summary = json.loads(f.attrs["coarsen"]) if "coarsen" in f.attrs else {}
    return t2, summary
