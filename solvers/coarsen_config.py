"""The ``[coarsen]`` table of ``foam simulate``: a quasi-static coarsening run (:func:`solvers.coarsen`).

Keys: ``permeability`` (m/s; overrides ``[params]``), ``duration`` (s), ``record_every``
(s, default ``duration / 20``), and optionally ``step_fraction`` and ``vanish_fraction``
(see :func:`solvers.dynamics.coarsen.coarsen`). The run directory gets ``trajectory.h5``
(with its ``t2`` group), ``foam.vtkhdf`` (or ``foam.pvd``, ``[run] vtk_format``) and
``coarsening.json``; ``foam analyze DIR`` draws the coarsening figures.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

from foammesh import FoamMesh
from solvers.dynamics.coarsen import check_coarsen_args, coarsen
from solvers.dynamics.params import Params

EXAMPLE = """\
# foam simulate coarsen.toml --out run/   (SI units), then: foam analyze run/
[foam]
builder = "voronoi"
n_bubbles = 300
seed = 0
boundary = "pinned"      # a container closed to the gas ("free": the cluster also loses gas to the air)

[coarsen]
permeability = 1e-3      # m/s: gas flux per film area per pressure difference
duration = 2e5           # s (kappa = 5.2e-10 m^2/s here: <A> / kappa = 3.8e4 s for 5 mm bubbles)
record_every = 1e4       # s between frames
# step_fraction = 0.01   # gas step, in units of <A> / kappa
# vanish_fraction = 0.03 # a bubble below this fraction of <A> vanishes (T1s, then T2)
"""

_KEYS = {"permeability", "duration", "record_every", "step_fraction", "vanish_fraction"}


def coarsen_settings(table: dict[str, Any], params: Params) -> tuple[Params, float, dict[str, Any]]:
    """Check a ``[coarsen]`` table: ``(params with its permeability, duration (s), coarsen's keywords)``.

    Raises ``ValueError`` naming the key for an unknown key or a bad value.
    """
    bad = sorted(set(table) - _KEYS)
    if bad:
        raise ValueError(f"unknown key {bad[0]!r} (known: {', '.join(sorted(_KEYS))})")
    if "duration" not in table:
        raise ValueError("needs duration (s)")
    try:
        p = replace(params, permeability=float(table.get("permeability", params.permeability)))
        kw: dict[str, Any] = {
            k: float(table[k]) for k in ("record_every", "step_fraction", "vanish_fraction") if k in table
        }
        duration = float(table["duration"])
    except (TypeError, ValueError) as e:
        raise ValueError(str(e)) from None
    check_coarsen_args(p, duration, **kw)
    return p, duration, kw


def run_coarsen(
    mesh: FoamMesh,
    params: Params,
    table: dict[str, Any],
    out: Path,
    *,
    vtk: bool = True,
    vtk_format: str = "vtkhdf",
    progress: bool = True,
) -> dict[str, Any]:
    """Run the ``[coarsen]`` table on ``mesh`` into ``out``; returns the run's summary (JSON-ready).

    Raises ``ValueError`` naming the key for an unknown key or a bad value.
    """
    p, duration, kw = coarsen_settings(table, params)
    traj = coarsen(mesh, p, duration, out=out, vtk=vtk, vtk_format=vtk_format, progress=progress, **kw)
    return {"out": str(out), "frames": traj.n_frames, **traj.meta["coarsen"]}
