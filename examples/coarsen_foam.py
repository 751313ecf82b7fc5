"""Coarsen a Poisson-Voronoi foam by gas diffusion, check von Neumann's law, and draw the scaling-state figures.

Gas crosses the films from small (high-pressure) bubbles to large ones: each bubble's
area changes at dA/dt = kappa (n - 6) (von Neumann), small bubbles shrink to nothing
through T1s and a T2, and the mean area grows. The run is quasi-static
(:func:`solvers.coarsen`), its trajectory goes to OUTPUT_DIR/run (``trajectory.h5``,
``foam.vtkhdf`` for ParaView), and the coarsening measurements and figures to
OUTPUT_DIR/run/figures (as ``foam analyze OUTPUT_DIR/run`` draws them).

Run: python examples/coarsen_foam.py [OUTPUT_DIR] [--full]
(quick look: 60 bubbles, about 10 s; --full: 1000 bubbles coarsened to a fifth, several minutes)
"""

import sys
from pathlib import Path

import numpy as np

import foammesh as fm
import solvers
from analysis.measure.coarsening_figures import analyze_coarsening, report
from foammesh.trajectory import Trajectory
from solvers.dynamics.permeation import interior_bubbles

args = [a for a in sys.argv[1:] if not a.startswith("--")]
full = "--full" in sys.argv
out = Path(args[0] if args else "example_output")
run = out / "run"

mesh = fm.voronoi_foam(1000 if full else 60, seed=1, boundary="free", shape="disk")
params = solvers.Params(permeability=1e-3)  # m/s
kappa = solvers.von_neumann_rate(params)
a0 = float(np.nanmean(mesh.bubble_areas()))
print(f"kappa = {kappa:.3g} m^2/s: a mean bubble's area changes by itself in <A>/kappa = {a0 / kappa:.3g} s per side")

# von Neumann from one short step: the measured dA/dt of every interior bubble against kappa (n - 6).
probe = mesh.copy()
d = 0.002 * a0 / kappa
tr = solvers.coarsen(probe, params, d, record_every=d, progress=False)
rate = (tr.bubble_area[1] - tr.bubble_area[0]) / d
inner = interior_bubbles(probe)
n = probe.bubble_sides()[inner]
print(f"von Neumann: max |dA/dt / kappa - (n - 6)| = {np.max(np.abs(rate[inner] / kappa - (n - 6))):.2e} "
      f"over {inner.sum()} interior bubbles (n = {n.min()}..{n.max()})")  # fmt: skip

duration = (3.0 if full else 0.6) * a0 / kappa
traj = solvers.coarsen(mesh, params, duration, record_every=duration / 10, out=run, progress=full,
                       step_fraction=0.01 if full else 0.02, stop_bubbles=200 if full else None)  # fmt: skip
s = traj.meta["coarsen"]
print(f"{s['bubbles'] + s['t2_count']} -> {s['bubbles']} bubbles, {s['t2_count']} T2s, {s['t1_count']} T1s in "
      f"{s['steps']} steps; gas to the air {s['gas_outside']:.3g} J, drift {s['gas_drift']:.1e}")  # fmt: skip
summary = analyze_coarsening(Trajectory.load(run / "trajectory.h5"), run, run)
print(report(summary, run))
