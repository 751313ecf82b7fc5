"""The reduced-order 0+1-D statistical model of edge-length dynamics (the paper's Fig. 6).

Each edge ``i`` of a foam-like network carries a length ``L_i``, a susceptibility
``chi_i`` (its length change per unit area pumped into the active bubble) and a flip
counter. A discretised drive ``dA_k`` (positive on inflation, negative on deflation)
changes every length by ``chi_j * dA_k``. When an edge reaches ``L_i = 0`` it undergoes
a T1: ``chi_i <- -chi_i``, ``flip_i <- flip_i + 1``, and every edge ``j`` coupled to it
changes length by ``(-1)**flip_i * eta_ij`` (``flip_i`` counted after the increment, so a
flip back undoes the kick of the flip forward).

Units
-----
Lengths are measured in the length unit ``ell`` of the model: for a model built from a
mesh, ``ell`` is the mean bubble diameter ``sqrt(4 <A> / pi)`` (in the mesh's units, m
for a simulated foam). Distances ``d`` in the exponentials, edge lengths ``L`` and the
coupling ``eta`` are in ``ell``; areas (``A0``, the drive ``dA``) are in ``ell**2``; the
susceptibility ``chi`` is in ``1/ell`` (length per area). The paper's constraint
``sum_i chi_i = sqrt(A0 / pi)`` is applied as written, with ``A0`` in ``ell**2`` (it is
the radius of the pumped bubble; the growth of its perimeter per area pumped in would be
``sqrt(pi / A0)`` -- pass ``chi_sum`` to :meth:`EdgeLengthModel.from_mesh` for another
value). The defaults (``decay`` = 2 ell for both exponentials, a drive of 4 ``A0`` in and
out over 100 steps, ``reach`` = 1, coupling strength 1) are this implementation's choice:
the paper gives no numbers.

Injection site
--------------
The centroid of the pumped (active) bubble; by default the live bubble whose centroid
is nearest the centroid of all bubbles. ``d_i`` is the distance from the injection site
to the midpoint of edge ``i``'s chord, and ``dtheta_i`` the angle between the chord and
the ray from the site to that midpoint (both are orientation-free: only ``2 dtheta``
enters). For a pair, ``d_ij`` is the distance between midpoints and ``dtheta_ij`` the
angle between the two chords.

Discretisation of a crossing
----------------------------
Within a step the drive is linear, so an edge that would end the step at ``L < 0`` hit
zero during it, flipped, and grew back with the flipped ``chi`` for the rest of the step:
its new length is ``-L`` (exact for the piecewise-linear drive). Kicks from the coupling
that push edges below zero make them flip in the same step (a cascade, processed in index
order, wave after wave).

Reversible and irreversible flips
---------------------------------
Per cycle and per edge with ``n`` flips in that cycle: if ``n`` is even the edge is back
in its topology of the cycle's start and all ``n`` flips are reversible; if ``n`` is odd,
``n - 1`` are reversible and one is irreversible. Flips are split by the sign of the
edge's initial susceptibility (``chi > 0``: lengthens on inflation, the paper's
catch-like edges; ``chi < 0``: shortens, slip-like).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
from numba import njit

__all__ = [
    "EdgeLengthModel",
    "EdgeModelResult",
    "coupling_matrix",
    "simulate",
    "susceptibility",
    "triangle_drive",
]

#: Default decay length (ell) of chi and eta with distance, and default drive amplitude (units of A0).
DEFAULT_DECAY = 2.0
DEFAULT_AMPLITUDE = 4.0

#: Cascade waves allowed in one step before the run is declared divergent.
MAX_WAVES = 10_000


# ------------------------------------------------------------------ geometry
def _dtheta(orientation: np.ndarray, midpoints: np.ndarray, site: np.ndarray) -> np.ndarray:
    ray = midpoints - site[None, :]
    return orientation - np.arctan2(ray[:, 1], ray[:, 0])


def susceptibility(
    midpoints: np.ndarray,
    orientation: np.ndarray,
    site: np.ndarray,
    chi_sum: float,
    decay: float = DEFAULT_DECAY,
) -> np.ndarray:
    """Initial susceptibilities ``chi_i = (chi_mean - sin 2 dtheta_i) exp(-d_i / decay)``.

    Parameters
    ----------
    midpoints : (n, 2) array
        Edge (chord) midpoints, in the model's length unit ``ell``.
    orientation : (n,) array
        Chord angles (rad, any direction along the chord).
    site : (2,) array
        Injection site, in ``ell``.
    chi_sum : float
        The constraint ``sum_i chi_i`` (1/ell); ``chi_mean`` is solved from it.
    decay : float
        Length (ell) of the exponential decay with the distance ``d_i`` to the site
        (the paper's ``exp(-d_i)`` with ``d_i`` in units of ``decay``).

    Returns
    -------
    (n,) array of ``chi_i`` in 1/ell, whose sum is ``chi_sum``.
    """
    midpoints = np.asarray(midpoints, dtype=np.float64)
    d = np.hypot(*(midpoints - np.asarray(site, dtype=np.float64)[None, :]).T)
    w = np.exp(-d / decay)
    s = np.sin(2.0 * _dtheta(np.asarray(orientation, dtype=np.float64), midpoints, np.asarray(site, float)))
    chi_mean = (chi_sum + float(np.sum(s * w))) / float(np.sum(w))
    return (chi_mean - s) * w


def coupling_matrix(
    ends: np.ndarray,
    midpoints: np.ndarray,
    orientation: np.ndarray,
    *,
    reach: int = 1,
    decay: float = DEFAULT_DECAY,
    strength: float = 1.0,
) -> sp.csr_matrix:
    """Sparse coupling ``eta_ij = -strength cos(2 dtheta_ij) exp(-d_ij / decay)``.

    Parameters
    ----------
    ends : (n, 2) int array
        Vertex ids at the two ends of each edge; edges sharing a vertex are neighbours.
    midpoints : (n, 2) array
        Chord midpoints (ell).
    orientation : (n,) array
        Chord angles (rad).
    reach : int
        Edges ``i != j`` are coupled when at most ``reach`` steps apart in the edge graph
        (1: edges sharing a vertex; 2: also their neighbours; 0: no coupling).
    decay : float
        Length (ell) of the exponential decay with the midpoint distance ``d_ij``.
    strength : float
        Overall factor (1 is the paper's formula).

    Returns
    -------
    (n, n) CSR matrix with a zero diagonal; ``eta[i, j]`` is the kick a flip of ``i``
    gives ``L_j`` (ell), symmetric.
    """
    ends = np.asarray(ends, dtype=np.int64)
    n = ends.shape[0]
    if reach < 0:
        raise ValueError(f"reach must be a non-negative number of edge-graph steps, got {reach}")
    if reach == 0 or n == 0:
        return sp.csr_matrix((n, n))
    _, verts = np.unique(ends, return_inverse=True)
    verts = verts.reshape(n, 2)
    rows = np.repeat(np.arange(n), 2)
    inc = sp.csr_matrix((np.ones(2 * n), (rows, verts.ravel())), shape=(n, int(verts.max()) + 1))
    step = (inc @ inc.T).astype(bool).astype(np.int64)  # includes the diagonal
    reachable = step
    for _ in range(reach - 1):
        reachable = (reachable @ step).astype(bool).astype(np.int64)
    coo = sp.triu(reachable, k=1).tocoo()
    i, j = coo.row, coo.col
    d = np.hypot(*(midpoints[i] - midpoints[j]).T)
    val = -strength * np.cos(2.0 * (orientation[i] - orientation[j])) * np.exp(-d / decay)
    eta = sp.coo_matrix((np.r_[val, val], (np.r_[i, j], np.r_[j, i])), shape=(n, n)).tocsr()
    eta.sort_indices()
    return eta


def triangle_drive(amplitude: float, steps_per_cycle: int) -> np.ndarray:
    """One cycle of the symmetric drive: ``steps/2`` equal steps up, then down.

    Parameters
    ----------
    amplitude : float
        Area pumped in at the peak (ell**2).
    steps_per_cycle : int
        Even number of steps per cycle.

    Returns
    -------
    (steps_per_cycle,) array of ``dA_k`` (ell**2), positive on inflation; sums to zero.
    """
    if steps_per_cycle < 2 or steps_per_cycle % 2:
        raise ValueError(f"steps_per_cycle must be an even number >= 2, got {steps_per_cycle}")
    m = steps_per_cycle // 2
    return np.r_[np.full(m, amplitude / m), np.full(m, -amplitude / m)]


# -------------------------------------------------------------------- kernel
@njit(cache=True)
def _run_kernel(L, chi, flips, cls, indptr, indices, data, dA, n_cycles, max_waves):  # pragma: no cover - numba
    n = L.shape[0]
    nsteps = dA.shape[0]
    rev = np.zeros((n_cycles, 2), np.int64)
    irr = np.zeros((n_cycles, 2), np.int64)
    step_flips = np.zeros((n_cycles * nsteps, 2), np.int64)
    step_net = np.zeros(n_cycles * nsteps, np.int64)
    lengths = np.zeros((n_cycles + 1, n))
    lengths[0] = L
    in_cycle = np.zeros(n, np.int64)
    for c in range(n_cycles):
        in_cycle[:] = 0
        for k in range(nsteps):
            t = c * nsteps + k
            d = dA[k]
            for j in range(n):
                L[j] += chi[j] * d
            wave = 0
            while True:
                found = False
                for i in range(n):
                    # reaching zero by the drive flips; a kick must push strictly below zero
                    if L[i] < 0.0 or (wave == 0 and L[i] == 0.0 and chi[i] * d < 0.0):
                        found = True
                        L[i] = -L[i]
                        chi[i] = -chi[i]
                        flips[i] += 1
                        in_cycle[i] += 1
                        step_flips[t, cls[i]] += 1
                        s = 1.0 if flips[i] % 2 == 0 else -1.0
                        step_net[t] += 1 if flips[i] % 2 == 1 else -1
                        for p in range(indptr[i], indptr[i + 1]):
                            L[indices[p]] += s * data[p]
                if not found:
                    break
                wave += 1
                if wave > max_waves:
                    return rev, irr, step_flips, step_net, lengths, t
        for i in range(n):
            m = in_cycle[i]
            rev[c, cls[i]] += m - m % 2
            irr[c, cls[i]] += m % 2
        lengths[c + 1] = L
    return rev, irr, step_flips, step_net, lengths, -1


# -------------------------------------------------------------------- result
@dataclass
class EdgeModelResult:
    """What :meth:`EdgeLengthModel.run` returns (lengths in ell, areas in ell**2).

    Attributes
    ----------
    reversible_per_cycle, irreversible_per_cycle : (n_cycles,) int arrays
        Reversible and irreversible flips in each cycle (see the module docstring).
    reversible_by_sign, irreversible_by_sign : (n_cycles, 2) int arrays
        The same split by the sign of the edge's initial susceptibility: column 0
        ``chi > 0``, column 1 ``chi <= 0``.
    flips_per_step : (n_steps, 2) int array
        Flips in each step of the drive, split as above.
    net_flips_per_step : (n_steps,) int array
        Flips away from the initial topology (+1) minus flips back to it (-1).
    drive : (n_steps,) array
        The area ``dA_k`` pumped in at each step (ell**2).
    lengths_before, lengths_after : (n,) arrays
        Edge lengths before the first cycle and after the last.
    lengths_per_cycle : (n_cycles + 1, n) array
        Edge lengths at the start of every cycle and at the end.
    chi_before, chi_after : (n,) arrays
        Susceptibilities (1/ell) before and after.
    flips : (n,) int array
        Total flips of each edge.
    """

    reversible_per_cycle: np.ndarray
    irreversible_per_cycle: np.ndarray
    reversible_by_sign: np.ndarray
    irreversible_by_sign: np.ndarray
    flips_per_step: np.ndarray
    net_flips_per_step: np.ndarray
    drive: np.ndarray
    lengths_before: np.ndarray
    lengths_after: np.ndarray
    lengths_per_cycle: np.ndarray
    chi_before: np.ndarray
    chi_after: np.ndarray
    flips: np.ndarray

    @property
    def n_cycles(self) -> int:
        """Number of cycles run."""
        return int(self.reversible_per_cycle.shape[0])

    def summary(self, short: float = 0.1) -> dict[str, float]:
        """Summary figures of the run, as one flat dict of numbers (for sweep tables).

        Parameters
        ----------
        short : float
            Edges shorter than this (ell) count as short.

        Returns
        -------
        dict with total flips, reversible/irreversible flips of the first and last cycle,
        the ratio of irreversible flips in the last three cycles to the first cycle, the
        last cycle (1-based, 0 if none) with an irreversible flip, the fraction of short
        edges and the mean length before and after.
        """
        irr = self.irreversible_per_cycle
        first = int(irr[0]) if irr.size else 0
        late = float(irr[-3:].mean()) if irr.size else 0.0
        return {
            "flips_total": int(self.flips.sum()),
            "reversible_total": int(self.reversible_per_cycle.sum()),
            "irreversible_total": int(irr.sum()),
            "irreversible_first": first,
            "irreversible_last": int(irr[-1]) if irr.size else 0,
            "reversible_last": int(self.reversible_per_cycle[-1]) if irr.size else 0,
            "irreversible_late_ratio": late / first if first else float("nan"),
            "last_irreversible_cycle": int(np.flatnonzero(irr)[-1]) + 1 if irr.any() else 0,
            "short_fraction_before": float(np.mean(self.lengths_before < short)),
            "short_fraction_after": float(np.mean(self.lengths_after < short)),
            "mean_length_before": float(self.lengths_before.mean()),
            "mean_length_after": float(self.lengths_after.mean()),
        }


# --------------------------------------------------------------------- model
@dataclass
class EdgeLengthModel:
    """The network of the statistical model: lengths, susceptibilities, coupling.

    Build one with :meth:`from_mesh` (geometry from a foam) or :meth:`from_arrays`
    (everything given). Lengths are in ell, ``chi`` in 1/ell, ``eta`` in ell (see the
    module docstring for units, the injection site and the flip rule). The model is not
    changed by :meth:`run`.

    Attributes
    ----------
    lengths, chi : (n,) arrays
        Initial edge lengths (> 0) and susceptibilities.
    eta : (n, n) CSR matrix
        Coupling; ``eta[i, j]`` is the kick a flip of ``i`` gives ``L_j``.
    a0 : float
        Area of the pumped bubble (ell**2); the default drive amplitude is in its units.
    ell : float
        The length unit in the source's units (m for a simulated mesh; 1 if given as arrays).
    segments : (n, 2, 2) array or None
        Chord end points (ell), for plotting the network.
    site : (2,) array or None
        Injection site (ell).
    films : (n,) int array or None
        Film ids of the mesh the edges came from.
    """

    lengths: np.ndarray
    chi: np.ndarray
    eta: sp.csr_matrix
    a0: float = 1.0
    ell: float = 1.0
    segments: np.ndarray | None = None
    site: np.ndarray | None = None
    films: np.ndarray | None = None
    params: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.lengths = np.ascontiguousarray(self.lengths, dtype=np.float64)
        self.chi = np.ascontiguousarray(self.chi, dtype=np.float64)
        n = self.lengths.shape[0]
        if self.lengths.ndim != 1 or self.chi.shape != (n,):
            raise ValueError(f"lengths and chi must be 1-D of one size, got {self.lengths.shape} and {self.chi.shape}")
        bad = np.flatnonzero(~(self.lengths > 0) | ~np.isfinite(self.lengths))
        if bad.size:
            raise ValueError(f"edge {bad[0]} has length {self.lengths[bad[0]]!r}; lengths must be finite and > 0")
        if not np.all(np.isfinite(self.chi)):
            raise ValueError(f"edge {np.flatnonzero(~np.isfinite(self.chi))[0]} has a non-finite chi")
        self.eta = sp.csr_matrix(self.eta, dtype=np.float64)
        if self.eta.shape != (n, n):
            raise ValueError(f"eta must be ({n}, {n}), got {self.eta.shape}")
        if self.eta.diagonal().any():
            raise ValueError(f"eta has a non-zero diagonal at edge {np.flatnonzero(self.eta.diagonal())[0]}")
        self.eta.sort_indices()

    @property
    def n_edges(self) -> int:
        """Number of edges."""
        return int(self.lengths.shape[0])

    @classmethod
    def from_arrays(
        cls,
        lengths: np.ndarray,
        chi: np.ndarray,
        eta: sp.spmatrix | np.ndarray | None = None,
        *,
        a0: float = 1.0,
        segments: np.ndarray | None = None,
        site: np.ndarray | None = None,
    ) -> EdgeLengthModel:
        """A model from given lengths (ell), susceptibilities (1/ell) and coupling (ell).

        ``eta=None`` means no coupling. ``a0`` (ell**2) sets the unit of the default drive
        amplitude; ``segments`` and ``site`` are only used for plotting.
        """
        n = np.asarray(lengths).shape[0]
        eta = sp.csr_matrix((n, n)) if eta is None else eta
        seg = None if segments is None else np.asarray(segments, dtype=np.float64)
        return cls(lengths, chi, eta, a0=float(a0), segments=seg, site=None if site is None else np.asarray(site))

    @classmethod
    def from_mesh(
        cls,
        mesh: Any,
        *,
        active: int | None = None,
        chi_sum: float | None = None,
        reach: int = 1,
        decay: float = DEFAULT_DECAY,
        coupling: float = 1.0,
        include_boundary: bool = False,
    ) -> EdgeLengthModel:
        """The model on the films of a :class:`foammesh.FoamMesh`, initialised from its geometry.

        Parameters
        ----------
        mesh : foammesh.FoamMesh
            The foam (e.g. ``fm.voronoi_foam(n, seeds="einstein", disorder=0.2, seed=s)``).
        active : int, optional
            Id of the pumped bubble; default the bubble nearest the centroid of all bubbles.
            Its centroid is the injection site and its area ``A0``.
        chi_sum : float, optional
            ``sum_i chi_i`` (1/ell); default the paper's ``sqrt(A0 / pi)``.
        reach, decay, coupling : see :func:`coupling_matrix`; ``decay`` (ell) also sets the
            decay of ``chi`` with the distance to the site (:func:`susceptibility`). The paper
            writes ``exp(-d)`` without stating the unit of ``d``; the default of 2 bubble
            diameters gives T1s within a few bubbles of the site, as in the experiments.
        include_boundary : bool
            Keep films on the outside of the foam (default: dropped; they cannot T1).

        Returns
        -------
        EdgeLengthModel with lengths = film arc lengths / ell, ell = mean bubble diameter.
        """
        bubbles = mesh.bubble_ids()
        areas = mesh.bubble_areas()
        cents = mesh.bubble_centroids()
        ell = float(np.sqrt(4.0 * np.mean(areas[bubbles]) / np.pi))
        if active is None:
            centre = cents[bubbles].mean(axis=0)
            active = int(bubbles[np.argmin(np.hypot(*(cents[bubbles] - centre).T))])
        elif active not in set(bubbles.tolist()):
            raise ValueError(f"active bubble {active} is not a live bubble of the mesh")
        site = cents[active] / ell
        a0 = float(areas[active]) / ell**2
        ends = mesh.film_ends()
        films = mesh.film_ids()
        if not include_boundary:
            hb = mesh.he_bubble.reshape(-1, 2)[films]
            ext = mesh.exterior
            films = films[~(ext[hb[:, 0]] | ext[hb[:, 1]])]
        ends = ends[films]
        seg = mesh.xy[ends] / ell  # (n, 2, 2)
        mid = seg.mean(axis=1)
        chord = seg[:, 1] - seg[:, 0]
        orient = np.arctan2(chord[:, 1], chord[:, 0])
        lengths = mesh.film_lengths()[films] / ell
        chi_sum = float(np.sqrt(a0 / np.pi)) if chi_sum is None else float(chi_sum)
        chi = susceptibility(mid, orient, site, chi_sum, decay)
        eta = coupling_matrix(ends, mid, orient, reach=reach, decay=decay, strength=coupling)
        params = dict(active=active, chi_sum=chi_sum, reach=reach, decay=decay, coupling=coupling)
        return cls(lengths, chi, eta, a0=a0, ell=ell, segments=seg, site=site, films=films, params=params)

    def run(
        self,
        n_cycles: int = 10,
        *,
        amplitude: float = DEFAULT_AMPLITUDE,
        steps_per_cycle: int = 100,
        drive: np.ndarray | None = None,
    ) -> EdgeModelResult:
        """Drive the network cyclically and record every flip.

        Parameters
        ----------
        n_cycles : int
            Number of cycles.
        amplitude : float
            Peak area pumped in, in units of the pumped bubble's area ``a0`` (so
            ``amplitude * a0`` ell**2); used with the symmetric :func:`triangle_drive`.
        steps_per_cycle : int
            Steps of the triangle drive per cycle (even).
        drive : array, optional
            One cycle of ``dA_k`` (ell**2) to use instead of the triangle drive.

        Returns
        -------
        EdgeModelResult
        """
        if n_cycles < 1:
            raise ValueError(f"n_cycles must be at least 1, got {n_cycles}")
        if drive is None:
            dA = triangle_drive(amplitude * self.a0, steps_per_cycle)
        else:
            dA = np.ascontiguousarray(drive, dtype=np.float64)
            if dA.ndim != 1 or not dA.size or not np.all(np.isfinite(dA)):
                raise ValueError("drive must be a non-empty 1-D array of finite area steps")
        L = self.lengths.copy()
        chi = self.chi.copy()
        flips = np.zeros(self.n_edges, np.int64)
        cls_ = (self.chi <= 0).astype(np.int64)
        eta = self.eta
        rev, irr, step_flips, net, lengths, bad = _run_kernel(
            L, chi, flips, cls_, eta.indptr.astype(np.int64), eta.indices.astype(np.int64), eta.data, dA,
            int(n_cycles), MAX_WAVES,
        )  # fmt: skip
        if bad >= 0:
            raise RuntimeError(
                f"flip cascade did not settle within {MAX_WAVES} waves at step {bad}: the coupling is too strong"
            )
        return EdgeModelResult(
            reversible_per_cycle=rev.sum(axis=1),
            irreversible_per_cycle=irr.sum(axis=1),
            reversible_by_sign=rev,
            irreversible_by_sign=irr,
            flips_per_step=step_flips,
            net_flips_per_step=net,
            drive=np.tile(dA, n_cycles),
            lengths_before=self.lengths.copy(),
            lengths_after=L,
            lengths_per_cycle=lengths,
            chi_before=self.chi.copy(),
            chi_after=chi,
            flips=flips,
        )


def simulate(
    n_bubbles: int = 200,
    disorder: float = 0.2,
    seed: int = 0,
    amplitude: float = DEFAULT_AMPLITUDE,
    reach: int = 1,
    decay: float = DEFAULT_DECAY,
    coupling: float = 1.0,
    n_cycles: int = 10,
    steps_per_cycle: int = 100,
) -> dict[str, float]:
    """One run of the statistical model on an Einstein foam, summarised (a sweep model).

    Builds ``fm.voronoi_foam(n_bubbles, seeds="einstein", disorder=disorder, seed=seed)``,
    the model on it (:meth:`EdgeLengthModel.from_mesh` with ``reach``, ``decay``,
    ``coupling``) and runs ``n_cycles`` of the triangle drive of ``amplitude`` (units of
    the pumped bubble's area). Returns :meth:`EdgeModelResult.summary` plus ``n_edges``.
    """
    import foammesh as fm

    mesh = fm.voronoi_foam(int(n_bubbles), seeds="einstein", disorder=float(disorder), seed=int(seed))
    model = EdgeLengthModel.from_mesh(mesh, reach=int(reach), decay=float(decay), coupling=float(coupling))
    res = model.run(int(n_cycles), amplitude=float(amplitude), steps_per_cycle=int(steps_per_cycle))
    out: dict[str, float] = {"n_edges": model.n_edges}
    out.update(res.summary())
    return out
