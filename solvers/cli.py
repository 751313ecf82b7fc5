"""``foam simulate CONFIG.toml [--out DIR] [--resume]`` and ``foam simulate --example [coarsen]``.

A configuration with a ``[coarsen]`` table (instead of ``[drive]``) is a quasi-static
coarsening run (:mod:`solvers.coarsen_config`).
"""

from __future__ import annotations

import argparse
import json
import tomllib
from pathlib import Path
from typing import Any

EXAMPLE = """\
# foam simulate example.toml --out run/   (SI units)
[foam]
builder = "voronoi"      # "voronoi", "honeycomb" or "file"
n_bubbles = 100          # voronoi: number of bubbles
seed = 0
shape = "disk"           # voronoi: "disk" or "box"
boundary = "free"        # "free" cluster in air or "pinned" container
lloyd = 2                # voronoi: Lloyd steps (less polydisperse)
bubble_diameter = 5e-3   # m
# nx = 10, ny = 10       # honeycomb
# path = "mesh.npz"      # file: a mesh saved with foammesh.save (e.g. by foam reconstruct)
# scale = 2e-5           # file: metres per mesh unit (pixel size) for a reconstructed mesh;
#                          its picture rows become y up, so the foam is the image's mirror

[params]                 # any field of solvers.Params; defaults are the paper's
tension = 0.05           # N/m
gap = 1e-3               # m

[drive]
protocol = "ramp_hold"   # "ramp_hold" or "sine"
period = 32.0            # s
ramp_fraction = 0.25     # ramp_hold: each ramp's share of the period
fraction = 1.0           # amplitude / active bubble volume (or: volume = 2e-8, m^3; or: radius_change = 1.0,
#                          the active bubble's equivalent radius grows by that many mean bubble diameters)
active = "center"        # "center" or a list of bubble ids

[run]
cycles = 2
record_every = 1.0       # s between frames
relax = true             # relax to equilibrium before driving: true (= "newton"), "flow", "continuation", false
vtk = true               # also write a ParaView series
vtk_format = "vtkhdf"    # "vtkhdf": one foam.vtkhdf (ParaView >= 5.12); "pvd": foam.pvd + a .vtu per frame
"""

_SECTIONS = {"foam", "params", "drive", "run", "coarsen"}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``simulate`` to ``foam``."""
    p = subparsers.add_parser("simulate", help="drive a foam with a protocol (TOML config), record HDF5 + ParaView")
    p.add_argument("config", nargs="?", type=Path, help="TOML configuration (see --example)")
    p.add_argument("--out", type=Path, default=None, help="output directory (default: CONFIG without .toml)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    p.add_argument("--example", nargs="?", const="drive", choices=("drive", "coarsen"), default=None,
                   help="print an example configuration (a driven run, or a coarsening run) and exit")  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    fmt_help = "ParaView series: one foam.vtkhdf (default) or foam.pvd + .vtu frames; overrides [run] vtk_format"
    p.add_argument("--vtk-format", choices=("vtkhdf", "pvd"), default=None, help=fmt_help)
    p.set_defaults(func=simulate)


def _fail(msg: str) -> SystemExit:
    return SystemExit(f"foam simulate: {msg}")


def load_config(path: Path) -> dict[str, Any]:
    """Read and check a configuration file; unknown sections are refused by name."""
    try:
        cfg = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise _fail(f"{path}: not valid TOML ({e})") from None
    bad = sorted(set(cfg) - _SECTIONS)
    if bad:
        raise _fail(f"{path}: unknown section [{bad[0]}] (known: {', '.join(sorted(_SECTIONS))})")
    return cfg


def build_mesh(foam: dict[str, Any], base: Path, gap: float = 1e-3):
    """The mesh a ``[foam]`` section describes (``gap``, m, for a rescaled mesh from a file)."""
    import foammesh as fm

    d = dict(foam)
    kind = d.pop("builder", "voronoi")
    if kind == "voronoi":
        n = d.pop("n_bubbles", 100)
        return fm.voronoi_foam(int(n), **d)
    if kind == "honeycomb":
        return fm.honeycomb(int(d.pop("nx", 10)), int(d.pop("ny", 10)), **d)
    if kind == "file":
        from foammesh.io import load

        mesh = load(base / d.pop("path"))
        scale = d.pop("scale", None)
        if scale is not None:
            # A reconstructed mesh is in pixels with gap 1: put it in metres at the
            # experiment's plate gap and atmospheric pressure before simulating it.
            if not float(scale) > 0:
                raise _fail(f"[foam] scale must be positive (m per mesh unit), got {scale!r}")
            mesh.xy *= float(scale)
            mesh.height *= float(scale)
            mesh.gap = float(gap)
            mesh.set_gas_from_pressure(mesh.p_ext)
        if d:
            raise _fail(f"[foam] unknown key {sorted(d)[0]!r} for builder 'file' (path, scale)")
        return mesh
    raise _fail(f"[foam] builder {kind!r} unknown (voronoi, honeycomb, file)")


def _coarsen(cfg: dict[str, Any], args: argparse.Namespace, mesh: Any, params: Any, out: Path,
             run: dict[str, Any], fmt: str) -> int:  # fmt: skip
    """The ``[coarsen]`` run of a configuration; prints its JSON summary as the last line."""
    from foammesh.io import save as fm_save
    from solvers.coarsen_config import run_coarsen

    out.mkdir(parents=True, exist_ok=True)
    fm_save(mesh, out / "initial.foam.npz")
    try:
        summary = run_coarsen(mesh, params, cfg["coarsen"], out, vtk=bool(run.get("vtk", True)), vtk_format=fmt,
                              progress=not args.no_progress)  # fmt: skip
    except ValueError as e:
        raise _fail(f"{args.config}: [coarsen] {e}") from None
    fm_save(mesh, out / "final.foam.npz")
    print(json.dumps(summary))
    return 0


def simulate(args: argparse.Namespace) -> int:
    """Run (or resume) a simulation from a configuration; prints a JSON summary as the last line."""
    if args.example:
        from solvers.coarsen_config import EXAMPLE as COARSEN_EXAMPLE

        print(COARSEN_EXAMPLE if args.example == "coarsen" else EXAMPLE, end="")
        return 0
    from foammesh.io import save as fm_save
    from solvers.dynamics.params import Params
    from solvers.dynamics.relax import relax
    from solvers.dynamics.simulation import Simulation, central_bubble, protocol_from_spec

    if args.resume:
        out = args.out or (args.config.with_suffix("") if args.config else None)
        if out is None:
            raise _fail("--resume needs --out DIR (or the CONFIG it was started from)")
        if (Path(out) / "coarsening.json").is_file():
            raise _fail(f"{out} is a coarsening run, which cannot be resumed (run it again with a longer duration)")
        sim = Simulation.resume(out, progress=not args.no_progress)
        cycles = None
        if args.config is not None:
            cycles = int(load_config(args.config).get("run", {}).get("cycles", 0))
        remaining = max(0, (cycles if cycles else sim.cycles_done) - sim.cycles_done)
    else:
        if args.config is None:
            raise _fail("give a CONFIG.toml (or --example)")
        cfg = load_config(args.config)
        out = args.out or args.config.with_suffix("")
        try:
            params = Params.from_dict(cfg.get("params", {}))
        except (TypeError, ValueError) as e:
            raise _fail(f"{args.config}: [params] {e}") from None
        if "coarsen" in cfg:
            from solvers.coarsen_config import coarsen_settings

            if "drive" in cfg:
                raise _fail(f"{args.config}: [coarsen] is quasi-static and takes no [drive]; for gas diffusion "
                            "under a drive, set [params] permeability (m/s) with [drive] instead")  # fmt: skip
            try:
                coarsen_settings(cfg["coarsen"], params)  # refuse bad input before building anything
            except ValueError as e:
                raise _fail(f"{args.config}: [coarsen] {e}") from None
        mesh = build_mesh(cfg.get("foam", {}), args.config.parent, gap=params.gap)
        run = cfg.get("run", {})
        fmt = args.vtk_format or run.get("vtk_format", "vtkhdf")
        if fmt not in ("vtkhdf", "pvd"):
            raise _fail(f'{args.config}: [run] vtk_format must be "vtkhdf" or "pvd", got {fmt!r}')
        how = run.get("relax", True)
        if how not in (True, False, "newton", "flow", "continuation"):
            msg = f'relax must be true, false, "newton", "flow" or "continuation", got {how!r}'
            raise _fail(f"{args.config}: [run] {msg}")
        if how:
            relax(mesh, params, method="newton" if how is True else how)
        if "coarsen" in cfg:
            return _coarsen(cfg, args, mesh, params, Path(out), run, fmt)
        drive = dict(cfg.get("drive", {}))
        active = drive.pop("active", "center")
        active = [central_bubble(mesh)] if active == "center" else [int(b) for b in active]
        amp = {k: drive.pop(k) for k in ("fraction", "volume", "radius_change") if k in drive}
        start = mesh.copy()  # the relaxed start, for foam analyze: written once the run is accepted
        try:
            proto = protocol_from_spec({"kind": drive.pop("protocol", "ramp_hold"), **drive})
            sim = Simulation(mesh, params, proto, active=active, out=out,
                             record_every=float(run.get("record_every", 1.0)), vtk=bool(run.get("vtk", True)),
                             vtk_format=fmt, progress=not args.no_progress, **amp)  # fmt: skip
        except (TypeError, ValueError) as e:
            raise _fail(f"{args.config}: [drive] {e}") from None
        fm_save(start, Path(out) / "initial.foam.npz")
        remaining = int(run.get("cycles", 1))
    traj = sim.run(remaining)
    sim.close()
    fm_save(sim.mesh, Path(out) / "final.foam.npz")
    summary = {"out": str(out), "cycles": sim.cycles_done, "time_s": sim.t, "frames": traj.n_frames,
               "t1_count": len(traj.t1["film"]), "steps": sim.evolver.stats.steps}  # fmt: skip
    print(json.dumps(summary))
    return 0
