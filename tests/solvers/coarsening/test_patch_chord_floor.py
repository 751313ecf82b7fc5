"""The predictor's patch relaxation never shrinks a film below its chord floor, however long it runs.

A bubble that has lost nearly all its gas pulls its films towards zero length; a T1 is due, which the
patch relaxation cannot do (one topology). Its floor is fixed for the call: half the T1 length, or half
a shorter film's chord at the start. A floor of half the current chord let such a film halve at every
iteration (to ~1e-10 of the T1 length in 30), and the whole foam's matrix was then indefinite.
"""

import numpy as np

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics.newton_blocks import ScaledFoam, chords
from solvers.dynamics.patches import relax_patches


def test_patch_relaxation_keeps_every_chord_above_its_floor():
    mesh = fm.voronoi_foam(80, seed=2, boundary="free", shape="disk")
    params = Params(permeability=1e-3)
    relax(mesh, params)
    sides = mesh.bubble_sides()
    inner = np.flatnonzero((sides == 4) & np.isin(np.arange(sides.size), mesh.bubble_ids()))
    b = int(inner[0])
    mesh.gas[b] *= 1e-3  # the bubble wants to shrink to nothing: its films are pressed to their floor
    bub = mesh.bubble_ids()
    l0 = float(np.sqrt(np.nanmean(mesh.bubble_areas()[bub])))
    foam = ScaledFoam(mesh, params, np.nanmean(mesh.xy[mesh.vertex_ids()], axis=0), l0, None)
    lay = foam.lay
    floor = np.minimum(0.5 * params.t1_length / l0, 0.5 * chords(foam))
    verts = {int(mesh.he_origin[h]) for h in mesh.bubble(b).halfedges()}
    ring = {int(v) for f in range(lay.films.size) for v in mesh.he_origin.reshape(-1, 2)[lay.films[f]]
            if verts & set(mesh.he_origin.reshape(-1, 2)[lay.films[f]].tolist())}  # fmt: skip
    hot = np.flatnonzero(np.isin(lay.free, sorted(ring)))
    it = relax_patches(foam, params, hot, np.zeros(lay.nb), iters=30)
    assert it >= 1
    c = chords(foam)
    assert np.all(c >= floor * (1 - 1e-9)), float(np.min(c / floor))
    own = mesh.he_origin.reshape(-1, 2)[lay.films]
    pressed = np.isin(own, sorted(verts)).all(axis=1)
    assert np.any(np.isclose(c[pressed], floor[pressed], rtol=1e-6))  # the bubble's films did reach it
