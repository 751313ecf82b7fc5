"""Relax two adjacent 5 mm squares into the standard double bubble and compare with the closed form.

For two equal areas A the standard double bubble (Foisy et al. 1993) is two arcs of radius
r = sqrt(A / (2 pi / 3 + sqrt(3) / 4)) joined by a straight film, all meeting at 120 degrees;
its total length is r (8 pi / 3 + sqrt(3)).

Run: python examples/relax_double_bubble.py [OUTPUT_DIR]
"""

import sys
from pathlib import Path

import numpy as np

import foammesh as fm
import solvers

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example_output")
out.mkdir(parents=True, exist_ok=True)

s = 5e-3
mesh = fm.from_polygons([[(0, 0), (s, 0), (s, s), (0, s)], [(s, 0), (2 * s, 0), (2 * s, s), (s, s)]])
params = solvers.Params()
report = solvers.relax(mesh, params)
print(report)

areas = mesh.bubble_areas()
r = np.sqrt(areas.mean() / (2 * np.pi / 3 + np.sqrt(3) / 4))
closed = r * (8 * np.pi / 3 + np.sqrt(3))
length = mesh.total_film_length()
print(f"bubble areas {areas * 1e6} mm^2 (gas compressed them by {1 - areas.mean() / s**2:.2e})")
print(
    f"total film length {length * 1e3:.6f} mm, closed form {closed * 1e3:.6f} mm, rel. error {length / closed - 1:.1e}"
)
print(f"angles at the vertices (deg): {np.degrees(mesh.vertex_angles()).round(4).tolist()}")
p = mesh.bubble_pressures()
k = mesh.film_curvatures()
outer = [f.id for f in mesh.films() if f.on_boundary]
laplace = params.tension * abs(k[outer[0]])
print(f"Laplace on an outer film: P - P0 = {p[0] - mesh.p_ext:.4f} Pa, tension x curvature = {laplace:.4f} Pa")
fm.write_vtk(mesh, out / "double_bubble.vtu")
print(f"wrote {out / 'double_bubble.vtu'}")
