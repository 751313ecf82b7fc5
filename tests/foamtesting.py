"""Helpers shared by the test files (on the test path through ``[tool.pytest.ini_options] pythonpath``)."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

import foammesh as fm

#: Relaxed foams stored for the tests.
FOAMS = Path(__file__).resolve().parent / "data" / "relaxed_foams"


def snapshot(m: fm.FoamMesh) -> dict[str, np.ndarray]:
    """Copies of every array of the mesh, to compare after an operation that must change nothing."""
    return {name: getattr(m, name).copy() for name in fm.FoamMesh.ARRAYS}


def assert_unchanged(m: fm.FoamMesh, snap: dict[str, np.ndarray]) -> None:
    """Every array of ``m`` equals its copy in ``snap`` bit for bit (NaN equal to NaN)."""
    for name, arr in snap.items():
        assert np.array_equal(getattr(m, name), arr, equal_nan=True), name


def bidisperse_targets(m: fm.FoamMesh, ratio: float = 10.0, seed: int = 0) -> np.ndarray:
    """Target areas (m², by bubble slot, NaN elsewhere): half the bubbles at random ``ratio`` times the
    other half's area, the total area kept."""
    bub = m.bubble_ids()
    a = m.bubble_areas()
    w = np.ones(bub.size)
    w[np.random.default_rng(seed).permutation(bub.size)[: bub.size // 2]] = ratio
    target = np.full(m.n_bubble_slots, np.nan)
    target[bub] = w * a[bub].sum() / w.sum()
    return target


def three_sided(m: fm.FoamMesh, b: int) -> fm.FoamMesh:
    """A copy of ``m`` in which one T1 of a film of bubble ``b`` (areas restored around it) leaves ``b``
    three-sided, about to vanish in a T2; ``check(geometry=True)`` holds on it."""
    from solvers.dynamics.conserve import restore_areas  # only the dynamics tests call this

    nb = m.n_bubble_slots
    for h in list(m.bubble(b).halfedges()):
        f = int(h) >> 1
        if m.he_bubble[h ^ 1] < nb and m.can_t1(f):
            trial = m.copy()
            ev = trial.t1(f, length=3e-4)
            faces = [k for k in (*ev.lost, *ev.gained) if k < nb]
            restore_areas(trial, faces, m.bubble_areas()[faces], within=(*ev.lost, *ev.gained))
            if trial.bubble(b).n_sides == 3:
                trial.check(geometry=True)
                return trial
    raise AssertionError("no T1 makes the bubble three-sided")


@functools.cache
def foam_in_a_box(out: int, wall: int, seed: int, turn: float, outward: bool = False):
    """A rendered relaxed foam of 120 bubbles (34 px) in a box of dark (0.25) sides ``wall`` px thick, with
    ``out`` px of a Voronoi foam of smaller bubbles (0.8 of the size) all round it, the frame turned by
    ``turn`` degrees about its centre. The sides are centred on the foam's outline, or (``outward``) drawn
    out from the outer films' inner edge. Returns the image, the true bubbles' centroids (px, after the
    turn), the box ``(x0, y0, x1, y1)`` before the turn and the turn as ``(centre, matrix)``."""
    from scipy import ndimage

    from analysis.reconstruction.synth import pixel_foam, render_foam, to_pixels  # only reconstruction tests

    d = 34.0
    mesh, size = to_pixels(fm.io.load(FOAMS / "poly120_pinned.foam.npz"), d, 0.0)
    mesh.xy += out
    side = size + 2 * out
    xy = mesh.xy[mesh.vertex_ids()]
    x0, y0 = np.round(xy.min(axis=0)).astype(int)
    x1, y1 = np.round(xy.max(axis=0)).astype(int)
    n_out = int(1.7 * (side / (0.8 * d)) ** 2)  # enough cells to fill the frame
    outer, _ = pixel_foam(n_out, bubble_diameter=0.8 * d, margin=-20.0, seed=seed)
    img = render_foam(outer, (side, side), noise=0.03, gradient=0.0, seed=seed)
    inner = render_foam(mesh, (side, side), noise=0.03, gradient=0.0, seed=seed + 1)
    img[y0 : y1 + 1, x0 : x1 + 1] = inner[y0 : y1 + 1, x0 : x1 + 1]
    if outward:  # the wall's inner face on the outer films' inner edge (their half width, 1 px, inside the box line)
        a0, a1, b0, b1 = x0 + 1 - wall, x1 - 1 + wall, y0 + 1 - wall, y1 - 1 + wall
        img[b0 : b1 + 1, a0 : x0 + 2] = img[b0 : b1 + 1, x1 - 1 : a1 + 1] = 0.25
        img[b0 : y0 + 2, a0 : a1 + 1] = img[y1 - 1 : b1 + 1, a0 : a1 + 1] = 0.25
    else:
        h = wall // 2
        for a, b in ((x0 - h, x0 + h), (x1 - h, x1 + h)):
            img[y0 - h : y1 + h + 1, a : b + 1] = 0.25
        for a, b in ((y0 - h, y0 + h), (y1 - h, y1 + h)):
            img[a : b + 1, x0 - h : x1 + h + 1] = 0.25
    # scipy turns the array's (x, y) about its centre by r below
    centre, t = np.array([side, side]) / 2.0 - 0.5, np.radians(turn)
    r = np.array([[np.cos(t), np.sin(t)], [-np.sin(t), np.cos(t)]])
    img = ndimage.rotate(img, turn, reshape=False, order=1, mode="nearest") if turn else img
    truth = (mesh.bubble_centroids()[mesh.bubble_ids()] - centre) @ r.T + centre
    return img, truth, (x0, y0, x1, y1), (centre, r)


#: A linear stiff law with a known solution, y' = A (y - g(t)) + g'(t), A symmetric with eigenvalues ``-STIFF_LAM``
#: (s^-1: slow vertex-like modes to fast pressure-like ones): from y(0) = g(0) its solution is y = g(t).
STIFF_LAM = np.array([1.0, 30.0, 1e3, 1e4, 1e5])
STIFF_OMEGA = np.array([0.3, 0.7, 1.1, 0.5, 0.9])  # rad/s of the solution's components


def stiff_g(t: float) -> np.ndarray:
    """The linear stiff law's solution g(t) (dimensionless)."""
    return 2.0 + np.sin(STIFF_OMEGA * t) + 0.1 * t


def stiff_dg(t: float) -> np.ndarray:
    """g'(t) of :func:`stiff_g` (s^-1)."""
    return STIFF_OMEGA * np.cos(STIFF_OMEGA * t) + 0.1


def stiff_basis(seed: int) -> np.ndarray:
    """A random orthogonal basis for the stiff law's A = -(Q diag(lambda) Q^T)."""
    q, _ = np.linalg.qr(np.random.default_rng(seed).standard_normal((STIFF_LAM.size, STIFF_LAM.size)))
    return q


def follow_to_the_end(s, rtol: float, atol: float) -> tuple[int, float]:  # type: ignore[no-untyped-def]
    """Step the solver ``s`` (scipy's ``OdeSolver`` interface) to its end on the stiff law; returns the steps
    taken and the largest error against g in units of ``atol + rtol |g|``."""
    steps, worst = 0, 0.0
    while s.status == "running":
        s.step()
        steps += 1
        exact = stiff_g(s.t)
        worst = max(worst, float(np.max(np.abs(s.y - exact) / (atol + rtol * np.abs(exact)))))
    assert s.status == "finished"
    return steps, worst


def side_by_side(a: fm.FoamMesh, b: fm.FoamMesh, shift: tuple[float, float]) -> fm.FoamMesh:
    """One mesh holding ``a`` and ``b`` moved by ``shift`` (mesh units) as separate foams: ``a``'s
    arrays then ``b``'s, ids offset, bubbles before exterior faces (``a``'s first in each), each
    foam keeping its own exterior faces. Both must be compact (no dead elements)."""
    for m in (a, b):
        assert (m.v_halfedge >= 0).all() and (m.he_origin >= 0).all() and (m.b_halfedge >= 0).all()
    nba, nbb = a.n_bubble_slots, b.n_bubble_slots
    nea, neb = a.b_halfedge.size - nba, b.b_halfedge.size - nbb
    fa = np.where(a.exterior, np.arange(a.b_halfedge.size) + nbb, np.arange(a.b_halfedge.size))
    fb = np.where(b.exterior, np.arange(b.b_halfedge.size) + nba + nea, np.arange(b.b_halfedge.size) + nba)
    nva, nha = a.xy.shape[0], a.he_origin.size
    face = np.empty(nba + nbb + nea + neb, dtype=np.int64)
    face[fa], face[fb] = a.b_halfedge, b.b_halfedge + nha
    gas = np.zeros(face.size)
    gas[fa], gas[fb] = a.gas, b.gas
    return fm.FoamMesh(
        np.concatenate([a.xy, b.xy + np.asarray(shift, dtype=float)]),
        np.concatenate([a.pinned, b.pinned]),
        np.concatenate([a.v_halfedge, b.v_halfedge + nha]),
        np.concatenate([a.he_origin, b.he_origin + nva]),
        np.concatenate([a.he_next, b.he_next + nha]),
        np.concatenate([a.he_prev, b.he_prev + nha]),
        np.concatenate([fa[a.he_bubble], fb[b.he_bubble]]),
        np.concatenate([a.height, b.height]),
        face,
        gas,
        np.r_[np.zeros(nba + nbb, dtype=bool), np.ones(nea + neb, dtype=bool)],
        gap=a.gap,
        p_ext=a.p_ext,
        boundary=a.boundary,
    )


def _segment(r: float, alpha: float) -> float:
    return r * r * (alpha - np.sin(alpha) * np.cos(alpha))


def standard_double_bubble(a1: float, a2: float) -> tuple[float, float]:
    """Closed form (Foisy et al. 1993): perimeter and middle curvature of the double bubble of areas a1 >= a2.

    Common chord d; at each vertex the arcs make 120 degrees, so the outer arcs
    have half-angles 120 - delta and 120 + delta and the middle one delta; the
    area ratio fixes delta, the scale fixes d.
    """

    def parts(delta, d):
        al1, al2 = 2 * np.pi / 3 - delta, 2 * np.pi / 3 + delta
        r1, r2 = d / 2 / np.sin(al1), d / 2 / np.sin(al2)
        s3 = 0.0 if delta == 0 else np.sign(delta) * _segment(d / 2 / np.sin(abs(delta)), abs(delta))
        area1, area2 = _segment(r1, al1) + s3, _segment(r2, al2) - s3
        l3 = d if delta == 0 else d / np.sin(abs(delta)) * abs(delta)
        return area1, area2, 2 * r1 * al1 + 2 * r2 * al2 + l3, 2 * np.sin(delta) / d

    if abs(a1 / a2 - 1) < 1e-12:
        delta = 0.0
    else:
        delta = brentq(
            lambda dl: (lambda p: p[0] / p[1])(parts(dl, 1.0)) - a1 / a2, -np.pi / 3 + 1e-6, np.pi / 3 - 1e-6
        )
    p = parts(delta, 1.0)
    d = np.sqrt(a1 / p[0])
    q = parts(delta, d)
    return q[2], q[3]
