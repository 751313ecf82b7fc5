"""Relax a foam with Surface Evolver as its users do, for side-by-side checks of :func:`solvers.relax`.

:func:`run_evolver` writes the foam with :func:`foammesh.evolver.write_evolver` (films
split into two straight edges, lengths in mean bubble diameters, body volumes the
target areas, tension 1: Evolver's energy is the total length in that unit) and runs
``evolver`` on a script of the usual kind: conjugate gradient (``U``), iterations
(``g``) interleaved with the deletion of edges shorter than ``pop_length`` and the
pop of the four-fold vertices this leaves (``t``; ``o``: Evolver's T1), then
``hessian_seek`` to converge; then ``refinements`` times: refine (``r``, doubling
the edges), iterate, pop, converge. The energy after every refinement is printed
with Evolver's CPU clock. Straight edges approximate the arcs with an energy error
``~ 1/m^2`` for ``m`` edges per film, so the last two levels extrapolate it to
infinitely many segments: ``E_inf = E_k + (E_k - E_(k-1)) / 3``.

The final topology is read from Evolver's edges: every edge prints the two bodies
(or the outside) on its sides, which gives the pairs of bubbles that share a film.
:func:`compare` runs it on a foam's starting state and sets its result beside a
relaxed mesh: times, the relative energy difference, and the films whose
neighbour pairs differ between the two final topologies.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from foammesh import FoamMesh
from foammesh.evolver import write_evolver


def available() -> bool:
    """Whether the ``evolver`` executable is on the path."""
    return shutil.which("evolver") is not None


@dataclass
class EvolverRun:
    """What :func:`run_evolver` measured.

    Attributes
    ----------
    energies : list of float
        Total film length (mesh units) after the first relaxation and after every refinement.
    segments : list of int
        Edges per film at those levels (2, 4, 8, ...).
    cpu_s : list of float
        Evolver's CPU clock (s) at the end of every level.
    wall_s : float
        Wall time of the whole run (s), the datafile's loading included.
    extrapolated : float
        Energy (mesh units of length) extrapolated to infinitely many segments.
    pairs : set of tuple
        Bubble id pairs ``(i, j)``, ``i < j``, sharing a film at the end (-1 for the outside).
    unit : float
        Evolver's length unit in mesh units (the mean bubble diameter).
    """

    energies: list[float] = field(default_factory=list)
    segments: list[int] = field(default_factory=list)
    cpu_s: list[float] = field(default_factory=list)
    wall_s: float = float("nan")
    extrapolated: float = float("nan")
    pairs: set[tuple[int, int]] = field(default_factory=set)
    unit: float = 1.0


def script(refinements: int, pop_length: float, sweeps: int = 4, dump: str | None = None) -> str:
    """The Evolver command script (see the module docstring); lengths in Evolver's unit; ``dump``: a file
    to write the final state to (Evolver's ``dump``)."""
    pop = f"t {pop_length:.6g}\no\n"
    lines = ["U"] + [f"g 100\n{pop}"] * sweeps + ["g 100", "hessian_seek", "hessian_seek"]
    lines.append('printf "LEVEL %.17g %g\\n", total_energy, clock')
    for _ in range(refinements):
        lines += ["r"] + [f"g 50\n{pop}"] * 2 + ["g 50", "hessian_seek", "hessian_seek"]
        lines.append('printf "LEVEL %.17g %g\\n", total_energy, clock')
    lines.append('foreach edge ee do { printf "EDGE"; foreach ee.facet ff do printf " %d", ff.id; printf "\\n" }')
    if dump is not None:
        lines.append(f'dump "{dump}"')
    lines += ["q", "q", ""]
    return "\n".join(lines)


def run_evolver(mesh: FoamMesh, targets: np.ndarray, *, refinements: int = 3, pop_length: float = 0.01,
                timeout: float = 3600.0, dump: str | Path | None = None) -> EvolverRun:  # fmt: skip
    """Relax ``mesh`` (not changed) at areas ``targets`` (per bubble slot, mesh units^2) with Surface Evolver.

    ``pop_length`` is in mean bubble diameters; ``dump``, a path for Evolver's final
    state (a datafile, in the unit of :attr:`EvolverRun.unit`). Raises
    ``RuntimeError`` if ``evolver`` is absent, fails or prints no energy.
    """
    if not available():
        raise RuntimeError("Surface Evolver ('evolver') is not installed")
    bids = mesh.bubble_ids()
    unit = float(np.sqrt(4.0 * np.nanmean(mesh.bubble_areas()[bids]) / np.pi))
    with tempfile.TemporaryDirectory() as tmp:
        fe = write_evolver(mesh, Path(tmp) / "foam.fe", segments_per_film=2, unit=unit, volumes=targets)
        cmd = Path(tmp) / "relax.cmd"
        cmd.write_text(script(refinements, pop_length, dump=None if dump is None else str(Path(dump).resolve())))
        t0 = time.perf_counter()
        proc = subprocess.run(["evolver", "-x", "-f", str(cmd), str(fe)], stdin=subprocess.DEVNULL,
                              capture_output=True, text=True, timeout=timeout)  # fmt: skip
        wall = time.perf_counter() - t0
    levels = re.findall(r"^LEVEL (\S+) (\S+)$", proc.stdout, flags=re.M)
    if not levels:
        raise RuntimeError(
            f"evolver printed no energy (exit {proc.returncode}): {proc.stdout[-500:]}{proc.stderr[-500:]}"
        )
    run = EvolverRun(wall_s=wall, unit=unit)
    run.energies = [float(e) * unit for e, _ in levels]
    run.cpu_s = [float(c) for _, c in levels]
    run.segments = [2 * 2**k for k in range(len(levels))]
    e = run.energies
    run.extrapolated = e[-1] + (e[-1] - e[-2]) / 3.0 if len(e) > 1 else e[-1]
    for line in re.findall(r"^EDGE(.*)$", proc.stdout, flags=re.M):
        faces = [abs(int(x)) - 1 for x in line.split()]
        if not faces or len(faces) > 2:
            continue
        a = int(bids[faces[0]])
        b = int(bids[faces[1]]) if len(faces) == 2 else -1
        run.pairs.add((min(a, b), max(a, b)))
    return run


def neighbour_pairs(mesh: FoamMesh) -> dict[tuple[int, int], int]:
    """``{(i, j): film}`` for every live film: the bubble ids on its sides (``i < j``; -1 for the outside)."""
    nb = mesh.n_bubble_slots
    out = {}
    for f in mesh.film_ids():
        a, b = (int(x) if x < nb else -1 for x in mesh.he_bubble[2 * f : 2 * f + 2])
        out[(min(a, b), max(a, b))] = int(f)
    return out


def compare(start: FoamMesh, relaxed: FoamMesh, targets: np.ndarray, cpu_s: float, *,
            refinements: int = 3) -> dict:  # fmt: skip
    """Run Evolver on ``start`` at ``targets`` and on ``relaxed`` (relaxed by foammesh in ``cpu_s`` s of CPU), and
    compare.

    Returns a dict: ``evolver_wall_s``, ``evolver_cpu_s`` (CPU clock per level),
    ``evolver_refined_twice_s`` (CPU clock at the second refinement), ``evolver_energy``
    (per level, mesh units of length), ``evolver_extrapolated``, ``energy_rel_diff``
    (foammesh's film length over Evolver's extrapolated one from the same start,
    minus 1), ``speedup_vs_refined_twice`` (Evolver's CPU time refined twice over
    foammesh's: CPU against CPU, as a shared machine's load makes wall times
    meaningless; Evolver runs on one core), ``topology_differs`` (the relaxed mesh's
    films whose bubble pair Evolver's final state lacks, and Evolver's pairs the mesh
    lacks), and, from Evolver started at foammesh's equilibrium,
    ``same_topology_kept`` and ``energy_rel_diff_same_topology``.
    """
    run = run_evolver(start, targets, refinements=refinements)
    check = run_evolver(relaxed, targets, refinements=refinements)
    ours = neighbour_pairs(relaxed)
    length = relaxed.total_film_length()
    twice = run.cpu_s[2] if len(run.cpu_s) > 2 else float("nan")
    only_ours = sorted(ours[p] for p in set(ours) - run.pairs)
    only_evolver = sorted(run.pairs - set(ours))
    return {
        "evolver_wall_s": run.wall_s,
        "evolver_cpu_s": run.cpu_s,
        "evolver_refined_twice_s": twice,
        "evolver_energy": run.energies,
        "evolver_segments": run.segments,
        "evolver_extrapolated": run.extrapolated,
        "energy_rel_diff": length / run.extrapolated - 1.0,
        "speedup_vs_refined_twice": twice / cpu_s,
        "topology_differs": {"films_only_foammesh": only_ours, "pairs_only_evolver": [list(p) for p in only_evolver]},
        "same_topology_kept": check.pairs == set(ours),
        "energy_rel_diff_same_topology": length / check.extrapolated - 1.0,
    }
