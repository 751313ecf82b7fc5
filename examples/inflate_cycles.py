"""Cyclically inflate and deflate the central bubble of a small free foam; write a ParaView series.

The paper's protocol (ramp, hold, de-ramp, hold; period 32 s) drives the central bubble by half
its volume. The run directory gets trajectory.h5 (every vertex by id), foam.vtkhdf with every
frame (open it in ParaView 5.12 or later), and the script prints the displacement of the vertices.

Run: python examples/inflate_cycles.py [OUTPUT_DIR]
"""

import sys
from pathlib import Path

import numpy as np

import foammesh as fm
import solvers

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example_output") / "inflate"
mesh = fm.voronoi_foam(60, seed=4, shape="disk", boundary="free", lloyd=2)
solvers.relax(mesh)
protocol = solvers.RampHold(period=32.0)
sim = solvers.Simulation(mesh, protocol=protocol, fraction=0.5, out=out, record_every=2.0, progress=False)
traj = sim.run(1)
sim.close()

active = sim.active[0]
site = traj.bubble_xy[0, active]
xy = traj.vertex_xy
r0 = np.hypot(*(xy[0] - site).T)
peak = np.nanmax(np.hypot(*(xy - xy[0]).transpose(2, 0, 1)), axis=0)
near, far = r0 < np.nanmedian(r0), r0 >= np.nanmedian(r0)
print(f"{traj.n_frames} frames over one 32 s cycle, {len(sim.t1_log)} T1s")
a0, a1 = traj.bubble_area[0, active] * 1e6, np.nanmax(traj.bubble_area[:, active]) * 1e6
print(f"active bubble {active}: area {a0:.2f} -> {a1:.2f} mm^2")
d_near, d_far = np.nanmedian(peak[near]) * 1e6, np.nanmedian(peak[far]) * 1e6
print(f"peak vertex displacement: {d_near:.1f} um near the site, {d_far:.1f} um far")
print(f"wrote {out / 'trajectory.h5'} and {out / 'foam.vtkhdf'}")
