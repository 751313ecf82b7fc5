"""The ``coarsening`` sweep model: a quasi-static coarsening run as one sweep point."""

from __future__ import annotations

import numpy as np


def coarsening_run(
    n_bubbles: int = 100,
    permeability: float = 1e-3,
    disorder: float = 0.3,
    seed: int = 0,
    duration: float = 1.0,
    boundary: str = "pinned",
) -> dict[str, float]:
    """Coarsen a perturbed-lattice (Einstein) foam; ``disorder`` sets its initial polydispersity.

    Builds ``fm.voronoi_foam(n_bubbles, seeds="einstein", disorder=disorder, seed=seed,
    boundary=boundary)`` (displacements of ``disorder`` lattice spacings: 0 is a honeycomb,
    ~1 a Poisson foam), and coarsens it with :func:`solvers.coarsen` for ``duration`` times
    the foam's own ``<A> / kappa`` (so runs of different ``permeability`` cover the same
    stretch of their evolution; ``kappa`` from :func:`solvers.von_neumann_rate`).

    Returns
    -------
    dict with ``polydispersity`` (initial std/mean of the areas), ``kappa`` (m^2/s),
    ``time_s`` (s), ``bubbles_left``, ``t2_count``, ``t1_count``, ``mu2_start`` and ``mu2_end``
    (side-number variance of the bubbles off the boundary), ``area_growth`` (final over
    initial mean area) and ``gas_drift``.
    """
    import foammesh as fm
    from solvers.dynamics.bench_coarsen import interior_mu2
    from solvers.dynamics.coarsen import coarsen
    from solvers.dynamics.params import Params
    from solvers.dynamics.permeation import von_neumann_rate

    mesh = fm.voronoi_foam(int(n_bubbles), seeds="einstein", disorder=float(disorder), seed=int(seed),
                           boundary=str(boundary))  # fmt: skip
    params = Params(permeability=float(permeability))
    a = mesh.bubble_areas()
    a = a[np.isfinite(a)]
    kappa = von_neumann_rate(params)
    mu2_start = interior_mu2(mesh)
    t = float(duration) * float(a.mean()) / kappa
    traj = coarsen(mesh, params, t, record_every=t, progress=False)
    s = traj.meta["coarsen"]
    return {
        "polydispersity": float(a.std() / a.mean()),
        "kappa": kappa,
        "time_s": t,
        "bubbles_left": float(mesh.n_bubbles),
        "t2_count": float(s["t2_count"]),
        "t1_count": float(s["t1_count"]),
        "mu2_start": mu2_start,
        "mu2_end": interior_mu2(mesh),
        "area_growth": float(np.nanmean(traj.bubble_area[-1]) / a.mean()),
        "gas_drift": float(s["gas_drift"]),
    }
