"""Build foams three ways, inspect one bubble, do a T1 and undo it, and write VTK files.

Run: python examples/build_and_t1.py [OUTPUT_DIR]
"""

import sys
from pathlib import Path

import numpy as np

import foammesh as fm

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example_output")
out.mkdir(parents=True, exist_ok=True)

# Three builders: a polydisperse Voronoi foam, the hexagonal honeycomb, and polygons.
voronoi = fm.voronoi_foam(400, seed=3, seeds="poisson", lloyd=1, boundary="pinned")
honeycomb = fm.honeycomb(8, 6)
double = fm.from_polygons([[(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (2, 0), (2, 1), (1, 1)]])
for name, mesh in (("voronoi", voronoi), ("honeycomb", honeycomb), ("double bubble", double)):
    mesh.check(geometry=True)
    print(f"{name:14s} {mesh}")

# One bubble, through its handle.
b = voronoi.bubble(int(np.argmax(voronoi.bubble_areas())))
neighbours = [n.id for n in b.neighbors()]
print(f"largest bubble {b.id}: area {b.area * 1e6:.2f} mm^2, {b.n_sides} sides, neighbours {neighbours}")

# A T1 on the shortest film that allows one, then the same T1 again restores the foam.
lengths = voronoi.film_lengths()
film = min((f for f in voronoi.film_ids() if voronoi.can_t1(f)), key=lambda f: lengths[f])
before = voronoi.copy()
event = voronoi.t1(film)
print(f"T1 on film {film}: bubbles {event.lost} lose contact, {event.gained} gain it")
voronoi.check(geometry=True)
fm.write_vtk(voronoi, out / "voronoi_after_t1.vtu")
voronoi.t1(film)
assert np.array_equal(voronoi.he_next, before.he_next), "a second T1 restores the connectivity"
print("second T1 restores the original connectivity")
fm.write_vtk(honeycomb, out / "honeycomb.vtu")
print(f"wrote {out}/voronoi_after_t1.vtu and {out}/honeycomb.vtu")
