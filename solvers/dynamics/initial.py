"""Relaxed initial foams of the kinds an experiment starts from, and their short-film statistics.

:func:`initial_foam` builds ``n_bubbles`` bubbles of 5 mm mean diameter (1 mm gap, atmospheric
gas) in a free disk-shaped cluster (or a pinned container) and relaxes them to mechanical
equilibrium through T1s. A ``"polydisperse"`` foam in a container is built and relaxed free, then
its outer vertices are pinned where they stand (:func:`pin_outline`) and it is relaxed again: a
container shaped like the relaxed foam's outline. Its ``kind`` is how the structure was made:

``"lloyd"``
    Voronoi cells of Poisson seeds after two Lloyd steps: near-monodisperse (area coefficient of
    variation ~0.2), few short films (``foam bench cycles``' default foam).
``"voronoi"``
    Poisson-Voronoi cells without Lloyd steps (area CV ~0.5; ``foam demo``'s foam).
``"polydisperse"``
    A fresh, hand-made foam: every bubble of a Poisson-Voronoi foam given an independent
    log-normal target area (``area_cv``, the area's coefficient of variation, mean kept), then
    relaxed at those areas through T1s and its gas set to match. Neighbouring bubbles' sizes are
    uncorrelated, as when bubbles are blown one by one with a needle (the paper's preparation:
    polydisperse, frustrated, far from the energy minimum of an annealed foam).
``"coarsened"``
    An aged foam: a ``coarsen_factor`` times larger Poisson-Voronoi foam coarsened by gas
    diffusion (:func:`solvers.dynamics.coarsen.coarsen`, a gas-tight raft for a free cluster)
    until ``n_bubbles`` are left: the scaling state's broad size distribution, sizes correlated
    with the number of sides (Lewis's law) and ``mu2`` well below Poisson-Voronoi's 1.78.

:func:`short_film_fraction` measures what decides how many films a small strain can flip: the
fraction of interior films whose chord is below a few per cent of a bubble diameter.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

import foammesh as fm
from foammesh import FoamMesh
from solvers.dynamics.params import Params
from solvers.dynamics.permeation import interior_bubbles
from solvers.dynamics.relax import relax

#: The kinds :func:`initial_foam` builds.
KINDS = ("lloyd", "voronoi", "polydisperse", "coarsened")


def initial_foam(
    n_bubbles: int,
    kind: str = "voronoi",
    *,
    seed: int = 0,
    boundary: str = "free",
    area_cv: float = 0.8,
    coarsen_factor: float = 2.0,
    params: Params | None = None,
    progress: bool = False,
) -> FoamMesh:
    """A relaxed foam of about ``n_bubbles`` bubbles of the given ``kind`` (see the module docstring).

    Parameters
    ----------
    n_bubbles : int
        Bubbles of the returned foam (>= 10). Exact except for ``"coarsened"``, which stops at the
        first recorded state with at most ``n_bubbles`` left.
    kind : {"lloyd", "voronoi", "polydisperse", "coarsened"}
        How the structure is made.
    seed : int
        Random seed of the Voronoi seeds (and of the target areas).
    boundary : {"free", "pinned"}
        A free cluster in air or a container of pinned outer vertices (``"polydisperse"``: the
        free cluster's outline after its relaxation, :func:`pin_outline`).
    area_cv : float
        ``"polydisperse"``: coefficient of variation (std / mean, > 0) of the log-normal bubble
        areas. Hand-made 2D foams are typically 0.5-1.
    coarsen_factor : float
        ``"coarsened"``: the foam starts with ``coarsen_factor * n_bubbles`` bubbles (> 1).
    params : Params, optional
        Tension, gap, T1 lengths of the relaxations (and ``permeability`` of the coarsening;
        default ``Params(permeability=1e-3)`` m/s, the rate only sets the time unit).
    progress : bool
        Show the coarsening's progress bar.

    Returns
    -------
    FoamMesh
        At equilibrium (Plateau's and Laplace's laws), gas set from atmospheric pressure for
        ``"lloyd"`` / ``"voronoi"``, from the relaxed pressures otherwise.

    Raises
    ------
    ValueError
        For an unknown ``kind`` or ``boundary``, or ``n_bubbles``, ``area_cv``,
        ``coarsen_factor`` out of range; nothing is built.
    """
    if kind not in KINDS:
        raise ValueError(f"initial foam kind must be one of {KINDS}, got {kind!r}")
    if boundary not in ("free", "pinned"):
        raise ValueError(f"boundary must be 'free' or 'pinned', got {boundary!r}")
    if n_bubbles < 10:
        raise ValueError(f"an initial foam needs at least 10 bubbles, got {n_bubbles}")
    if not (np.isfinite(area_cv) and area_cv > 0):
        raise ValueError(f"area_cv must be positive and finite, got {area_cv}")
    if not (np.isfinite(coarsen_factor) and coarsen_factor > 1):
        raise ValueError(f"coarsen_factor must exceed 1, got {coarsen_factor}")
    p = params or Params()
    if kind in ("lloyd", "voronoi"):
        mesh = fm.voronoi_foam(n_bubbles, seed=seed, shape="disk", boundary=boundary, lloyd=2 if kind == "lloyd" else 0)
        mesh.set_gas_from_pressure()
        relax(mesh, p, method="continuation")
        return mesh
    if kind == "polydisperse":
        # Built free even in a container: reaching the log-normal areas takes T1s of films on the
        # outline, which a pinned wall refuses. The container is then the relaxed foam's outline.
        mesh = fm.voronoi_foam(n_bubbles, seed=seed, shape="disk", boundary="free", lloyd=0, numbering="seeds")
        mesh.set_gas_from_pressure()
        s2 = np.log1p(area_cv**2)
        # The areas drawn in the seeds' order, bubble i the i-th draw, then renumbered along the Hilbert
        # curve with the foam: the same foam for a seed as before the renumbering.
        w = np.random.default_rng([seed, 1]).lognormal(-s2 / 2, np.sqrt(s2), mesh.n_bubbles)
        seeds_order = mesh.bubble_ids()
        maps = fm.order.renumber(mesh)
        target = np.empty(mesh.n_bubbles)
        target[maps["bubble"][seeds_order]] = w
        area = mesh.bubble_areas()[mesh.bubble_ids()]
        relax(mesh, p, areas=area.sum() * target / target.sum())
        relax(mesh, p, method="continuation")
        if boundary == "pinned":
            pin_outline(mesh)
            relax(mesh, p, method="continuation")
        return mesh
    return _coarsened(n_bubbles, seed, boundary, coarsen_factor, p, progress)


def pin_outline(mesh: FoamMesh) -> np.ndarray:
    """Make a free cluster a container: pin every vertex on its outside where it stands.

    The wall holds the outer films' ends where the cluster put them, as plates and walls hold a
    foam that was made in them: the container is the cluster's outline. The outer films stay
    films (their arcs bound the outside, at ``p_ext``); their ends no longer move, and no film
    ending on them T1s (:mod:`foammesh.topology`, walls). A cluster at equilibrium stays at
    equilibrium: the forces on the other vertices and films do not change.

    Parameters
    ----------
    mesh : FoamMesh
        A free cluster (``boundary == "free"``, no pinned vertex); changed in place
        (``pinned``, ``boundary = "pinned"``).

    Returns
    -------
    numpy.ndarray
        The ids of the vertices pinned (on an exterior face), ascending.

    Raises
    ------
    ValueError
        If ``mesh`` is already a container or has pinned vertices, or has no outside; nothing changed.
    """
    if mesh.boundary != "free" or mesh.pinned.any():
        raise ValueError(f"pin_outline: needs a free cluster without pinned vertices, got boundary "
                         f"{mesh.boundary!r} with {int(mesh.pinned.sum())} pinned vertices")  # fmt: skip
    live = mesh.he_origin >= 0
    outer = live & mesh.exterior[np.maximum(mesh.he_bubble, 0)]
    if not outer.any():
        raise ValueError("pin_outline: the foam has no film on an outside to pin")
    vids = np.unique(mesh.he_origin[outer])
    mesh.pinned[vids] = True
    mesh.boundary = "pinned"
    return vids


def _coarsened(n_bubbles: int, seed: int, boundary: str, factor: float, p: Params, progress: bool) -> FoamMesh:
    """``factor * n_bubbles`` Poisson-Voronoi bubbles coarsened until ``n_bubbles`` are left, relaxed."""
    from solvers.dynamics.coarsen import coarsen
    from solvers.dynamics.permeation import von_neumann_rate

    if not p.permeability > 0:
        p = dataclasses.replace(p, permeability=1e-3)
    mesh = fm.voronoi_foam(int(round(factor * n_bubbles)), seed=seed, shape="disk", boundary=boundary, lloyd=0)
    mesh.set_gas_from_pressure()
    a0 = float(np.nanmean(mesh.bubble_areas()))
    # <A> grows linearly in the scaling state at ~kappa per unit time; n0 / n times the area takes
    # about (factor - 1) <A0> / kappa, more while the Poisson-Voronoi start is still transient.
    span = 4.0 * factor * a0 / von_neumann_rate(p)
    coarsen(mesh, p, span, record_every=span / 400, vtk=False, progress=progress, stop_bubbles=n_bubbles,
            relax_method="continuation", open_outside=False if boundary == "free" else None)  # fmt: skip
    relax(mesh, p, method="continuation")
    return mesh


def short_film_fraction(mesh: FoamMesh, lengths: Any = (0.02, 0.05, 0.1)) -> dict[str, Any]:
    """Fraction of the interior films whose chord is below each of ``lengths`` mean bubble diameters.

    Interior films are those between two bubbles (not on the cluster's outside). The mean
    diameter is ``mean sqrt(4 A / pi)`` over the bubbles.

    Parameters
    ----------
    mesh : FoamMesh
        The foam.
    lengths : sequence of float
        Chord thresholds, in mean bubble diameters.

    Returns
    -------
    dict
        ``lengths_diameters``, ``fraction`` (one per threshold), ``films`` (interior films counted),
        ``diameter_m``, ``median_chord_diameters``, ``area_cv`` (std / mean of the bubble areas)
        and ``mu2`` (the variance of the number of sides of the interior bubbles: no film on the
        outside, no pinned vertex).
    """
    bub = mesh.bubble_ids()
    a = mesh.bubble_areas()[bub]
    d = float(np.mean(np.sqrt(4 * a / np.pi)))
    fid = mesh.film_ids()
    ext = mesh.exterior
    left = mesh.he_bubble[2 * fid]
    right = mesh.he_bubble[2 * fid + 1]
    inner = ~ext[left] & ~ext[right]
    ends = mesh.film_ends()[fid][inner]
    xy = mesh.xy
    chord = np.hypot(*(xy[ends[:, 0]] - xy[ends[:, 1]]).T) / d
    interior = interior_bubbles(mesh)
    n = mesh.bubble_sides()[interior]
    thr = [float(x) for x in lengths]
    return {
        "lengths_diameters": thr,
        "fraction": [float(np.mean(chord < x)) for x in thr],
        "films": int(chord.size),
        "diameter_m": d,
        "median_chord_diameters": float(np.median(chord)),
        "area_cv": float(np.std(a) / np.mean(a)),
        "mu2": float(np.var(n)) if n.size else float("nan"),
    }
