"""``foam demo``: the main job on a built-in default, end to end.

A polydisperse Voronoi foam (default 300 bubbles from Poisson seeds without Lloyd steps, a free
disk-shaped cluster), relaxed to equilibrium, then the paper's protocol on its central bubble:
ramp-hold-de-ramp-hold over 32 s (ramps of 8 s), 4 cycles, overdamped
(:class:`solvers.dynamics.simulation.Simulation`), recorded every second. The amplitude is the
paper's "of the order of the average bubble diameter" as a displacement of the active bubble's
boundary: its equivalent radius grows by :data:`DEFAULT_RADIUS_CHANGE` = 2 mean bubble diameters.
That default is chosen so that the run shows T1s of both kinds: at 1 D the T1s the drive causes
are almost all irreversible (200 bubbles, seeds 0-4: 14 T1s, none reversible), at 2 D a quarter to
a third are undone on deflation (seeds 0-3: 73 T1s, 20 reversible). The default run's T1s per
cycle: reversible 4, 6, 6, 6 and irreversible 12, 0, 0, 0 (~180 s of CPU). The run directory then holds
``trajectory.h5``, the ParaView series ``foam.vtkhdf`` (or ``foam.pvd`` + one ``.vtu`` per frame), the
relaxed ``initial.foam.npz`` and the ``final.foam.npz`` meshes, and the analysis: ``summary.json`` and
``figures/`` (see :mod:`analysis.measure.pipeline`), exactly as ``foam analyze`` would write them.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

#: The demo's amplitude: growth of the active bubble's equivalent radius, in mean bubble diameters.
DEFAULT_RADIUS_CHANGE = 2.0


def default_foam(n_bubbles: int = 300, seed: int = 0) -> Any:
    """The demo's foam: ``n_bubbles`` Voronoi cells of Poisson seeds (no Lloyd step: the areas
    keep the Poisson-Voronoi polydispersity) in a free disk, bubbles of 5 mm, gas set from
    atmospheric pressure."""
    import foammesh as fm

    if n_bubbles < 10:
        raise ValueError(f"the demo needs at least 10 bubbles, got {n_bubbles}")
    mesh = fm.voronoi_foam(n_bubbles, seed=seed, shape="disk", boundary="free", lloyd=0)
    mesh.set_gas_from_pressure()
    return mesh


def run_demo(
    out: str | Path,
    n_bubbles: int = 300,
    n_cycles: int = 4,
    seed: int = 0,
    fraction: float | None = None,
    record_every: float = 1.0,
    progress: bool = True,
    radius_change: float | None = None,
    vtk_format: str = "vtkhdf",
    initial: str = "voronoi",
) -> dict[str, Any]:
    """Build, relax, drive and analyze the default foam in ``out``; returns the summary
    (with ``timing_s``: wall seconds of the relaxation, the simulation and the analysis).

    The amplitude is ``fraction`` (active-bubble volumes) or ``radius_change`` (growth of the
    active bubble's equivalent radius in mean bubble diameters, see
    :class:`solvers.dynamics.drive.Drive`); with neither, ``radius_change`` =
    :data:`DEFAULT_RADIUS_CHANGE`. ``vtk_format`` is the ParaView series' (``"vtkhdf"`` or ``"pvd"``,
    see :class:`solvers.dynamics.simulation.Simulation`). ``initial`` is the foam's kind, one of
    :data:`solvers.dynamics.initial.KINDS` (default ``"voronoi"``, :func:`default_foam`; see
    :func:`solvers.dynamics.initial.initial_foam`)."""
    import json

    import foammesh as fm
    from analysis.measure.pipeline import analyze
    from solvers.dynamics.drive import RampHold
    from solvers.dynamics.initial import KINDS, initial_foam
    from solvers.dynamics.params import Params
    from solvers.dynamics.relax import relax
    from solvers.dynamics.simulation import Simulation

    if initial not in KINDS:
        raise ValueError(f"the demo's initial foam must be one of {KINDS}, got {initial!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    if initial == "voronoi":
        mesh = default_foam(n_bubbles, seed)
        relax(mesh, method="continuation")
    else:
        mesh = initial_foam(n_bubbles, initial, seed=seed, progress=progress)
    fm.save(mesh, out / "initial.foam.npz")
    mesh0 = mesh.copy()
    t1 = time.perf_counter()
    if fraction is not None and radius_change is not None:
        raise ValueError("give the demo's amplitude as fraction or radius_change, not both")
    if radius_change is None and fraction is None:
        radius_change = DEFAULT_RADIUS_CHANGE
    sim = Simulation(mesh, Params(), RampHold(period=32.0, ramp_fraction=0.25), out=out, fraction=fraction,
                     radius_change=radius_change, record_every=record_every, vtk=True, vtk_format=vtk_format,
                     progress=progress)  # fmt: skip
    try:
        traj = sim.run(n_cycles)
    finally:
        sim.close()
    fm.save(mesh, out / "final.foam.npz")
    t2 = time.perf_counter()
    summary = analyze(traj, out, mesh0, mesh, progress=progress)
    t3 = time.perf_counter()
    summary["timing_s"] = {"relax": t1 - t0, "simulate": t2 - t1, "analyze": t3 - t2}
    summary["demo"] = {
        "bubbles": int(mesh0.n_bubbles),
        "cycles": int(n_cycles),
        "seed": int(seed),
        "initial": initial,
        "fraction": fraction,
        "radius_change": radius_change,
        "active_dV_m3": float(sim.drive.dv[0]),
        "record_every_s": float(record_every),
        "period_s": 32.0,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


def add_demo(subparsers: argparse._SubParsersAction) -> None:
    """Add ``demo`` to the ``foam`` command line."""
    p = subparsers.add_parser("demo", help="the main job: simulate the default foam for 4 cycles and analyze it")
    p.add_argument("--out", default="foam-demo", help="output directory (default ./foam-demo)")
    p.add_argument("--bubbles", type=int, default=300, help="number of bubbles (default 300)")
    p.add_argument("--cycles", type=int, default=4, help="number of 32 s cycles (default 4)")
    p.add_argument("--seed", type=int, default=0, help="foam seed (default 0)")
    amp = p.add_mutually_exclusive_group()
    amp.add_argument("--fraction", type=float, default=None, help="amplitude in active-bubble volumes")
    amp.add_argument("--radius-change", type=float, default=None,
                     help="amplitude: active bubble's radius growth in mean diameters (default 2)")  # fmt: skip
    p.add_argument("--record-every", type=float, default=1.0, help="seconds between recorded frames (default 1)")
    fmt_help = "ParaView series: one foam.vtkhdf (default; ParaView >= 5.12) or foam.pvd + .vtu frames"
    p.add_argument("--vtk-format", choices=("vtkhdf", "pvd"), default="vtkhdf", help=fmt_help)
    p.add_argument("--initial", choices=("lloyd", "voronoi", "polydisperse", "coarsened"), default="voronoi",
                   help="initial foam (default voronoi: Poisson-Voronoi; polydisperse: log-normal areas, CV 0.8; "
                        "coarsened: aged by gas diffusion from twice the bubbles; lloyd: 2 Lloyd steps)")  # fmt: skip
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_demo)


def cmd_demo(args: argparse.Namespace) -> int:
    """``foam demo``: 0 on success; bad options give one line and exit code 2."""
    import sys

    from analysis.measure.pipeline import report

    for name, val, ok in (
        ("--bubbles", args.bubbles, args.bubbles >= 10),
        ("--cycles", args.cycles, args.cycles >= 1),
        ("--fraction", args.fraction, args.fraction is None or args.fraction > 0),
        ("--radius-change", args.radius_change, args.radius_change is None or args.radius_change > 0),
        ("--record-every", args.record_every, 0 < args.record_every <= 8),
    ):
        if not ok:
            print(f"foam demo: {name} {val} is out of range (bubbles >= 10, cycles >= 1, fraction > 0, "
                  "radius-change > 0, 0 < record-every <= 8 s)", file=sys.stderr)  # fmt: skip
            return 2
    t = time.perf_counter()
    s = run_demo(args.out, args.bubbles, args.cycles, args.seed, args.fraction, args.record_every, not args.quiet,
                 radius_change=args.radius_change, vtk_format=args.vtk_format, initial=args.initial)  # fmt: skip
    print(report(s, Path(args.out)))
    tm = s["timing_s"]
    print(f"wall {time.perf_counter() - t:.1f} s (relax {tm['relax']:.1f}, simulate {tm['simulate']:.1f}, "
          f"analyze {tm['analyze']:.1f}); ParaView: {Path(args.out) / ('foam.' + args.vtk_format)}")  # fmt: skip
    return 0
