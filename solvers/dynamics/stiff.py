"""The structured Jacobian of the overdamped foam and its augmented sparse LU, for scipy's BDF.

The gas couples every degree of freedom on a bubble's boundary to every other
one through the bubble's pressure, so the plain Jacobian has a dense block per
bubble and its LU fills in badly. Written out, the Jacobian is

``J = J_loc + U diag(dP/dA) G``

with ``J_loc`` the derivative of the rates at frozen pressures (local: a film
and its two vertices), ``U = d rate / d P`` (``n x nb``), ``G = dA / d state``
(``nb x n``, exact, from the arc geometry) and ``dP/dA = -gamma P / A``. The
implicit step's system ``(I - c J) x = r`` is solved as the augmented sparse
system ``[[I - c J_loc, -c U], [diag(dP/dA) G, -I]] [x; z] = [r; 0]``, whose
factors stay sparse (``z`` is the pressure change). Its pattern is fixed for a
topology (:class:`AugmentedLayout`), so MKL's PARDISO (:mod:`solvers.dynamics.pardiso`)
orders and analyses it once and then only refactors; SuperLU is the fallback
where MKL is absent. Before PARDISO factors, the film heights are eliminated film by
film (their block is diagonal: :mod:`solvers.dynamics.height_schur`), so it factors the
Schur complement over the vertex coordinates and the bubble rows, and a solve
back-substitutes the heights. :func:`install` plugs this into a ``scipy.integrate.BDF``
solver object (:class:`solvers.dynamics.bdf.FoamBDF`).

``J_loc`` and ``U`` are summed film by film from central differences of one film's
force terms (:mod:`solvers.dynamics.film_jacobian`), into the values of the fixed
pattern; the colouring of :class:`ColoredDifference` is kept for other callers. The
film drag's nonlinearity is not differenced: ``J_loc`` and ``U`` are taken
with the drag linear and their film rows scaled by the drag's slope
(:func:`drag_slope`), which :meth:`StructuredFoam.reslope` updates alone (one
force evaluation) when Newton's iteration needs a fresher Jacobian.

The value arrays over the augmented pattern hold ~96 entries a bubble (23 MB at 3*10^4
bubbles, 38 MB at 5*10^4), beyond a 32 MB last-level cache, so the Jacobian passes over
them as few times as it can: the film blocks are summed in with their row's drag slope and
sign already applied (:meth:`solvers.dynamics.film_jacobian.FilmAssembly.values`), ``d0``'s
identity and ``cg G`` entries are set into a zeroed array (``_constant_part``, not a
``bincount`` and a sum), ``d0 + c d1`` and its finiteness check are one pass
(``_combine``), the row scaling walks ``indptr`` instead of an int64 row per entry, and
every such array comes from numpy, which asks the kernel for huge pages (numba's own
allocation of a 38 MB array took 9400 page faults, ~30 ms). Measured on the bench's Voronoi
foam (CPU ms, medians of 3 interleaved on one core, load 5-7): the Jacobian 25.5, 81, 166
before -> 23.7, 66.6, 117 at 10^4, 3*10^4, 5*10^4 bubbles (growth exponent from 10^4 to
5*10^4 1.16 -> 0.99); the step matrix's values 2.0, 6.6, 14.6 -> 1.1, 3.4, 9.7; the drag
slopes' refresh at 5*10^4 54 -> 29.
"""

from __future__ import annotations

import weakref
from typing import Any

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.optimize._numdiff import group_columns
from scipy.sparse.linalg import splu

from solvers.dynamics import krylov, pardiso, reuse
from solvers.dynamics.film_jacobian import FilmAssembly, film_blocks
from solvers.dynamics.forces import PAPER, force_pass, gas_pressures, geometry, seg_dc, seg_dh
from solvers.dynamics.height_schur import HeightSchur, ReducedLU
from solvers.dynamics.system import FoamSystem, overdamped_rate


@njit(cache=True)
def area_gradient(xy, origin, face, height, chord, theta, nv, rows, cols, vals):
    """COO entries of ``dA_face / d state`` (m^2 per m): 10 per film (5 dofs x its 2 faces)."""
    k = 0
    for f in range(height.shape[0]):
        c = chord[f]
        a = origin[2 * f]
        if a < 0 or c == 0.0:
            continue
        b = origin[2 * f + 1]
        xa, ya = xy[a, 0], xy[a, 1]
        xb, yb = xy[b, 0], xy[b, 1]
        ux, uy = (xb - xa) / c, (yb - ya) / c
        sdc = c * seg_dc(theta[f])
        sdh = c * seg_dh(theta[f])
        d = (0.5 * yb - sdc * ux, -0.5 * xb - sdc * uy, -0.5 * ya + sdc * ux, 0.5 * xa + sdc * uy, sdh)
        q = (2 * a, 2 * a + 1, 2 * b, 2 * b + 1, 2 * nv + f)
        for side in range(2):
            fc = face[2 * f + side]
            sg = 1.0 if side == 0 else -1.0
            for j in range(5):
                rows[k] = fc
                cols[k] = q[j]
                vals[k] = sg * d[j]
                k += 1
    return k


@njit(cache=True)
def _scale_rows(data, indptr, top, n, out):
    """``data`` with row ``r < n`` times ``top[r]`` and the rest as it is, into ``out``
    (:meth:`AugmentedLayout.scale_rows`).

    Walks the rows by ``indptr`` rather than reading a row index per entry: the value arrays
    outgrow the cache at 3*10^4 bubbles, and an int64 row array per entry doubled the traffic.
    ``out`` comes from numpy, which asks the kernel for huge pages: numba's own allocation of
    the 38 MB array at 5*10^4 bubbles took 9400 page faults, 34 ms CPU of the 38 MB copy's 7.
    """
    for r in range(n):
        t = top[r]
        for k in range(indptr[r], indptr[r + 1]):
            out[k] = data[k] * t
    for k in range(indptr[n], data.shape[0]):
        out[k] = data[k]


@njit(cache=True)
def _constant_part(out, at_top, at_bottom, g_pos, g_row, cg, g_val):
    """``d0 = [[I, 0], [cg G, -I]]`` into the zeroed ``out``: one pass over the entries set, not the whole array."""
    for k in at_top:
        out[k] = 1.0
    for k in at_bottom:
        out[k] = -1.0
    for j in range(g_pos.size):  # films share (bubble, vertex) entries: summed in order, as bincount does
        out[g_pos[j]] += cg[g_row[j]] * g_val[j]


@njit(cache=True)
def _combine(d0, d1, c, out):
    """``out = d0 + c d1``; False if an entry is not finite (one pass for the sum and the check)."""
    finite = True
    for k in range(d0.shape[0]):
        x = d0[k] + c * d1[k]
        out[k] = x
        if not np.isfinite(x):
            finite = False
    return finite


def drag_slope(x: np.ndarray, expo: float, u0: float) -> np.ndarray:
    """``dw/dx`` of the regularised inverse film drag ``w = x (x^2 + x0^2)^p`` (see ``overdamped_rate``).

    ``x = F / (beta_f c)`` is the rate the drag would give if it were linear (m/s),
    ``x0 = u0^a`` and ``p = (1/a - 1) / 2``; the slope is dimensionless.
    """
    if expo == 1.0:
        return np.ones_like(x)
    p = 0.5 * (1.0 / expo - 1.0)
    q = x * x + u0 ** (2.0 * expo)
    return q**p + 2.0 * p * x * x * q ** (p - 1.0)


def _rows_pattern(rows: np.ndarray, cols: np.ndarray, n: int) -> sp.csr_matrix:
    """The ``n x n`` pattern of ones at ``(rows, cols)`` and on the diagonal."""
    r = np.concatenate([rows, np.arange(n)])
    c = np.concatenate([cols, np.arange(n)])
    m = sp.csr_matrix((np.ones(r.size), (r, c)), shape=(n, n))
    m.data[:] = 1.0
    return m


class ColoredDifference:
    """Forward-difference Jacobian of a vector function with a known sparsity pattern, by column colouring.

    Columns of one colour share no row, so one evaluation per colour gives
    all of their entries; the result is a CSC matrix with the pattern's layout.
    """

    def __init__(self, pattern: sp.spmatrix) -> None:
        pat = sp.csc_matrix(pattern)
        pat.sort_indices()
        self.shape = pat.shape
        self.indptr, self.indices = pat.indptr, pat.indices
        self.cols = np.repeat(np.arange(pat.shape[1]), np.diff(pat.indptr))
        self._pattern = pat
        self._groups: tuple[list[np.ndarray], list[np.ndarray]] | None = None  # coloured at the first call

    def _colour(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        if self._groups is None:
            colour = group_columns(self._pattern)
            cols = self.cols
            order = np.argsort(colour[cols], kind="stable")
            bounds = np.searchsorted(colour[cols][order], np.arange(colour.max() + 2))
            members = [np.flatnonzero(colour == g) for g in range(colour.max() + 1)]
            entries = [order[bounds[g] : bounds[g + 1]] for g in range(colour.max() + 1)]
            self._groups = (members, entries)
        return self._groups

    def __call__(self, fun, x: np.ndarray, f0: np.ndarray, step: float) -> sp.csc_matrix:
        """``d fun / d x`` at ``x`` (``f0 = fun(x)``) with absolute step ``step``."""
        data = np.empty(self.indices.size)
        members, entries = self._colour()
        for cols, ent in zip(members, entries, strict=True):
            xp = x.copy()
            xp[cols] += step
            df = (fun(xp) - f0) / step
            data[ent] = df[self.indices[ent]]
        return sp.csc_matrix((data, self.indices, self.indptr), shape=self.shape)


class AugmentedLayout:
    """The augmented step matrix's pattern, fixed for one topology, and where each block lands in it.

    The pattern (CSR, sorted, structurally symmetric: the transpose's entries are
    stored as zeros) is the union of the identity, ``J_loc``'s and ``U``'s
    colouring patterns and ``G``'s structural pattern, so it does not change
    from step to step and a factorisation's analysis (ordering, symbolic
    factors) is done once per topology. The matrix for the step coefficient
    ``c`` is then ``data0 + c data1`` over this pattern.
    """

    def __init__(self, loc: ColoredDifference, u: ColoredDifference, g_rows: np.ndarray, g_cols: np.ndarray) -> None:
        n, nb = loc.shape[0], u.shape[1]
        self.n, self.nb = n, nb
        size = n + nb
        lr, lc = loc.indices, loc.cols
        ur, uc = u.indices, u.cols + n
        gr, gc = g_rows + n, g_cols
        d = np.arange(size)
        r = np.concatenate([lr, ur, gr, d])
        c = np.concatenate([lc, uc, gc, d])
        pat = sp.coo_matrix((np.ones(2 * r.size), (np.r_[r, c], np.r_[c, r])), shape=(size, size)).tocsr()
        pat.sum_duplicates()
        pat.sort_indices()
        self.indptr, self.indices = pat.indptr, pat.indices
        self.row = np.repeat(np.arange(size), np.diff(pat.indptr))
        self._keys = self.row.astype(np.int64) * size + self.indices
        self.at_loc = self.where(lr, lc)
        self.at_u = self.where(ur, uc)
        self.at_top = self.where(d[:n], d[:n])
        self.at_bottom = self.where(d[n:], d[n:])
        self.loc_pattern = (loc.indices, loc.indptr, loc.shape)
        self.u_pattern = (u.indices, u.indptr, u.shape)
        self.solver: pardiso.Pardiso | None = None  # bound to this pattern, made at the first factorisation
        self.heights: tuple[int, int] | None = None  # the height unknowns' range, eliminated before PARDISO factors
        self.schur: HeightSchur | None = None  # their Schur complement's pattern, made at the first factorisation
        self.perm: np.ndarray | None = None  # a fill-reducing order to use instead of a fresh one

    def where(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Positions in the pattern's data of the entries ``(rows, cols)`` (all must be in the pattern)."""
        keys = rows.astype(np.int64) * (self.n + self.nb) + cols
        # Sorted needles walk the keys in order: 2.4x less CPU than random ones at 2.5M entries.
        order = np.argsort(keys, kind="stable")
        pos = np.empty(keys.size, dtype=np.int64)
        pos[order] = np.searchsorted(self._keys, keys[order])
        return pos

    def scale_rows(self, data: np.ndarray, top: np.ndarray) -> np.ndarray:
        """Values ``data`` over the pattern with the top block's rows scaled by ``top`` (length ``n``) and the
        bottom rows left as they are (a new array)."""
        out = np.empty_like(data)
        _scale_rows(data, self.indptr, top, self.n, out)
        return out

    def matrix(self, data: np.ndarray) -> sp.csr_matrix:
        """The pattern with values ``data`` as a CSR matrix."""
        size = self.n + self.nb
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(size, size))


class StructuredJacobian:
    """``J_loc + U diag(cg) G`` at one state (see the module docstring), laid out for the augmented matrix.

    Only the augmented matrix's data are kept: ``d0 + c d1`` over ``layout``'s pattern,
    ``d0 = [[I, 0], [cg G, -I]]`` and ``d1 = [[-J_loc, -U], 0]``; the blocks
    ``jloc``, ``u`` and ``g`` are read back from them on demand.
    """

    def __init__(
        self, layout: AugmentedLayout, d0: np.ndarray, d1: np.ndarray, cg: np.ndarray, slope: np.ndarray,
        g_entries: tuple[np.ndarray, np.ndarray, np.ndarray],
    ) -> None:  # fmt: skip
        self.layout, self.d0, self.d1 = layout, d0, d1
        self.cg = cg
        self.slope = slope  # drag slopes the film rows carry
        self._g_entries = g_entries  # (bubble rows, state columns, dA/dstate) of G
        self.shape = (layout.n, layout.n)

    @property
    def jloc(self) -> sp.csc_matrix:
        """``J_loc`` (CSC, the colouring pattern's layout)."""
        indices, indptr, shape = self.layout.loc_pattern
        return sp.csc_matrix((-self.d1[self.layout.at_loc], indices, indptr), shape=shape)

    @property
    def u(self) -> sp.csc_matrix:
        """``U = d rate / d P`` (CSC)."""
        indices, indptr, shape = self.layout.u_pattern
        return sp.csc_matrix((-self.d1[self.layout.at_u], indices, indptr), shape=shape)

    @property
    def g(self) -> sp.csc_matrix:
        """``G = dA / d state`` (CSC, bubbles x state)."""
        r, c, v = self._g_entries
        return sp.csc_matrix((v, (r, c)), shape=(self.cg.size, self.layout.n))

    def __rmul__(self, c: float) -> _Scaled:
        return _Scaled(float(c), self)


class _Scaled:
    def __init__(self, c: float, j: StructuredJacobian) -> None:
        self.c, self.j = c, j


class _Identity:
    def __init__(self, n: int) -> None:
        self.n = n

    def __sub__(self, other: _Scaled) -> _Scaled:
        return other


class StructuredFoam:
    """Builds :class:`StructuredJacobian` for a :class:`FoamSystem` (overdamped) at a state.

    ``perm`` (optional): a fill-reducing order of the augmented matrix to factor with
    (e.g. the previous topology's, after a T1) instead of a fresh nested dissection;
    ``inherited`` records that one was given.
    """

    def __init__(self, system: FoamSystem, gas_at=None, perm: np.ndarray | None = None) -> None:
        self.s = system
        self.inherited = perm is not None
        self.gas_at = gas_at
        m = system.mesh
        nv, nf, n = system.nv, system.nf, system.n
        self.n = n
        live = np.flatnonzero(m.he_origin >= 0)
        v = m.he_origin[live]
        w = m.he_origin[live ^ 1]
        f = live >> 1
        # Frozen-pressure rates: a vertex's force depends on it, its films' far ends and their heights;
        # a film's on its two ends and its height (both force models).
        vx, vy = 2 * v, 2 * v + 1
        vrows = np.concatenate([vx] * 5 + [vy] * 5)
        vcols = np.concatenate([vx, vy, 2 * w, 2 * w + 1, 2 * nv + f] * 2)
        fl = np.flatnonzero(m.he_origin[0::2] >= 0)
        a, b = m.he_origin[2 * fl], m.he_origin[2 * fl + 1]
        frows = np.concatenate([2 * nv + fl] * 5)
        fcols = np.concatenate([2 * a, 2 * a + 1, 2 * b, 2 * b + 1, 2 * nv + fl])
        self.d_loc = ColoredDifference(_rows_pattern(np.r_[vrows, frows], np.r_[vcols, fcols], n))
        nb = m.n_bubble_slots
        self.bub = np.flatnonzero(m.b_halfedge[:nb] >= 0)
        # U's pattern: a rate depends on the pressure of every bubble it borders (the paper's vertex
        # force is the tangents' alone: no pressure in it).
        fc = m.he_bubble[live]
        inner = fc < nb
        rows = [2 * nv + f[inner]]
        if system.model != PAPER:
            rows += [2 * v[inner], 2 * v[inner] + 1]
        hb = np.concatenate([fc[inner]] * len(rows))
        hv = np.concatenate(rows)
        sp_u = sp.csc_matrix((np.ones(hv.size), (hv, hb)), shape=(n, nb))
        sp_u.data[:] = 1.0
        self.d_u = ColoredDifference(sp_u)
        self.nb = nb
        g_rows, g_cols = [], []
        for side in range(2):
            fc = m.he_bubble[2 * fl + side]
            inner = fc < nb
            for q in (2 * a, 2 * a + 1, 2 * b, 2 * b + 1, 2 * nv + fl):
                g_rows.append(fc[inner])
                g_cols.append(q[inner])
        self.layout = AugmentedLayout(self.d_loc, self.d_u, np.concatenate(g_rows), np.concatenate(g_cols))
        self.layout.perm = perm
        self.layout.heights = (2 * nv, n)
        self.assembly = FilmAssembly(m, nv, nb, self.layout, system.model == PAPER)
        self._g_at = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
        nfc = m.b_halfedge.shape[0]
        self.p = np.zeros(nfc)
        self.rows = np.zeros(10 * nf, dtype=np.int64)
        self.cols = np.zeros(10 * nf, dtype=np.int64)
        self.vals = np.zeros(10 * nf)

    def _rate_at(self, y: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Rates at frozen pressures ``p`` with the film drag taken linear (``x = F / (beta c)``).

        The film drag's nonlinearity is applied afterwards by the chain rule
        (:func:`drag_slope`): finite differences through the power law near rest
        carry relative errors of ~1e-3, which the stiff pressure modes amplify by
        ``h |lambda|`` (~1e2-1e3) until Newton's iteration stalls.
        """
        s, m, par = self.s, self.s.mesh, self.s.params
        nv, nf = s.nv, s.nf
        xy = y[: 2 * nv].reshape(nv, 2)
        h = y[2 * nv :]
        geometry(xy, m.he_origin, m.he_bubble, h, s.chord, s.theta, s.area)
        force_pass(xy, m.he_origin, m.he_bubble, h, m.pinned, par.tension, par.gap, s.model, p, s.chord, s.theta,
                   s.fxy, s.fh)  # fmt: skip
        out = np.empty(2 * nv + nf)
        overdamped_rate(s.fxy, s.fh, s.chord, s.active_v, s.film_alive, par.vertex_drag, par.film_drag,
                        1.0, par.film_drag_crossover, out)  # fmt: skip
        return out

    def jacobian(self, t: float, y: np.ndarray) -> StructuredJacobian:
        """The structured Jacobian at time ``t`` and state ``y``."""
        s, m, par = self.s, self.s.mesh, self.s.params
        self._pressures_at(t, y)
        nv = s.nv
        xy = y[: 2 * nv].reshape(nv, 2)
        h = y[2 * nv :]
        area = s.area.copy()
        chord, theta = s.chord.copy(), s.theta.copy()
        p0 = self.p.copy()
        r0 = self._rate_at(y, p0)
        nb = self.nb
        fa = self.assembly
        film_blocks(xy, m.he_origin, m.he_bubble, h, s.active_v, p0, par.tension, par.gap, s.model, par.vertex_drag,
                    par.film_drag, 1e-9, fa.loc, fa.u)  # fmt: skip
        k = area_gradient(xy, m.he_origin, m.he_bubble, h, chord, theta, nv, self.rows, self.cols, self.vals)
        r, c, v = self.rows[:k], self.cols[:k], self.vals[:k]
        keep = r < nb
        cg = np.zeros(nb)
        ok = (m.b_halfedge[:nb] >= 0) & (area[:nb] > 0)
        cg[ok] = -par.gamma * p0[:nb][ok] / area[:nb][ok]
        lay = self.layout
        d0 = np.zeros(lay.row.size)
        gr, gc, gv = r[keep], c[keep], v[keep]
        if not (np.array_equal(self._g_at[0], gr) and np.array_equal(self._g_at[1], gc)):
            self._g_at = (gr.copy(), gc.copy(), lay.where(gr + self.n, gc))  # the same until a film's chord is 0
        _constant_part(d0, lay.at_top, lay.at_bottom, self._g_at[2], gr, cg, gv)
        # Film rows: w(x) of the linear rate x, so d w = w'(x) d x (vertex rows are linear in the force);
        # the slopes and the sign are applied as the film blocks are summed in.
        slope = self._slopes(r0)
        d1 = fa.values(-slope)
        return StructuredJacobian(lay, d0, d1, cg, slope, (gr, gc, gv))

    def _pressures_at(self, t: float, y: np.ndarray) -> None:
        """The gas at ``t``, the geometry at ``y`` (into the system's scratch) and the pressures (into ``self.p``)."""
        s, m, par = self.s, self.s.mesh, self.s.params
        if self.gas_at is not None:
            self.gas_at(t, m.gas)
        nv = s.nv
        geometry(y[: 2 * nv].reshape(nv, 2), m.he_origin, m.he_bubble, y[2 * nv :], s.chord, s.theta, s.area)
        gas_pressures(s.area, m.b_halfedge, m.exterior, m.gas, par.gap, par.gamma, par.p_ext, self.p)

    def _slopes(self, rate: np.ndarray) -> np.ndarray:
        """Per-row drag slopes for linear-drag rates ``rate``: 1 on vertex rows, ``w'(x)`` on film rows."""
        par, m = self.s.params, 2 * self.s.nv
        slope = np.ones(self.n)
        slope[m:] = drag_slope(rate[m:], par.film_drag_exponent, par.film_drag_crossover)
        return slope

    def reslope(self, t: float, y: np.ndarray, jac: StructuredJacobian) -> StructuredJacobian:
        """``jac`` with its film rows rescaled to the drag slopes at ``(t, y)``: a cheap Jacobian refresh.

        Within a Newton iteration the geometry barely moves but the power-law drag's
        slope ``w'(x)`` can change by a factor of a few on the fast films; this
        updates just that factor (one force evaluation instead of a full colouring).
        """
        self._pressures_at(t, y)
        slope = self._slopes(self._rate_at(y, self.p))
        d1 = jac.layout.scale_rows(jac.d1, slope / jac.slope)
        return StructuredJacobian(jac.layout, jac.d0, d1, jac.cg, slope, jac._g_entries)


def _lu(a: _Scaled, backend: str = "auto"):
    """Factor the augmented matrix of ``I - c J``: by PARDISO where MKL is installed, else by SuperLU.

    ``backend`` is ``"auto"``, ``"pardiso"`` or ``"superlu"`` (a complete LU), or
    ``"iterative"`` (GMRES on an incomplete LU, :class:`solvers.dynamics.krylov.IterativeLU`).
    """
    return _factor(a.j.layout, _step_data(a), backend)


def _step_data(a: _Scaled) -> np.ndarray:
    """The augmented matrix's values over its layout's pattern for ``I - c J``; raises if one is not finite."""
    data = np.empty_like(a.j.d0)
    if not _combine(a.j.d0, a.j.d1, float(a.c), data):
        raise RuntimeError("non-finite entries in the implicit step's matrix")
    return data


def _factor(lay: AugmentedLayout, data: np.ndarray, backend: str = "auto"):
    """Factor the augmented matrix with values ``data`` over ``lay``'s pattern (see :func:`_lu`)."""
    if backend == "iterative":
        return krylov.IterativeLU(lay.matrix(data)), lay.n, lay.nb
    if backend == "pardiso" or (backend == "auto" and pardiso.available()):
        if lay.heights is not None:  # the heights eliminated first: a smaller matrix, less fill
            if lay.schur is None:
                lay.schur = HeightSchur(lay.indptr, lay.indices, *lay.heights)
            schur = lay.schur
            sdata, *parts = schur.reduce(data)
            if lay.solver is None:
                lay.solver = pardiso.Pardiso(schur.indptr, schur.indices, threads=pardiso.threads_for(lay.n + lay.nb),
                                             perm=lay.perm)  # fmt: skip
            try:
                return ReducedLU(schur, lay.solver.factor(sdata), tuple(parts)), lay.n, lay.nb
            except pardiso.PardisoError as err:
                raise RuntimeError(str(err)) from err
        if lay.solver is None:
            lay.solver = pardiso.Pardiso(lay.indptr, lay.indices, threads=pardiso.threads_for(lay.n + lay.nb),
                                         perm=lay.perm)  # fmt: skip
        try:
            return lay.solver.factor(data), lay.n, lay.nb
        except pardiso.PardisoError as err:
            raise RuntimeError(str(err)) from err
    k = lay.matrix(data).tocsc()
    k.eliminate_zeros()  # the pattern's stored zeros would only add fill
    # Diagonal pivots keep the fill-reducing order of the symmetric pattern (both diagonal blocks are
    # nonzero at any sensible state); a Newton iterate far off can still hit a zero pivot, then pivot.
    try:
        # SymmetricMode: the pattern is symmetric; SuperLU's column etree handling is then ~7x faster.
        lu = splu(k, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options=dict(SymmetricMode=True))
        return lu, lay.n, lay.nb
    except RuntimeError:
        return splu(k, permc_spec="COLAMD"), lay.n, lay.nb


def _solve(lu, b: np.ndarray) -> np.ndarray:
    f, n, nb = lu
    return f.solve(np.concatenate([b, np.zeros(nb)]))[:n]


def install(solver, foam: StructuredFoam) -> None:
    """Make a ``scipy.integrate.BDF`` solver use the structured Jacobian and the augmented LU.

    The linear solve is the one ``Params.linear_solver`` of the foam's system chooses
    (:func:`solvers.dynamics.krylov.choose`): with ``"reuse"`` the step matrices are factored
    only when GMRES on the solver's last factorisation does not converge
    (:mod:`solvers.dynamics.reuse`). ``solver.nlu`` counts the factorisations made,
    ``solver.nsolve`` the linear solves, ``solver.ngmres`` the GMRES iterations.
    """

    choice = krylov.choose(foam.s.params.linear_solver, foam.n + foam.nb)
    backend = "iterative" if choice == "iterative" else "auto"
    # The solver holds these closures; a strong reference back would make a cycle that keeps every
    # restarted solver's arrays until the cyclic collector runs (measured: RSS +2.8 MB a cycle at 10^3).
    counts: Any = weakref.proxy(solver)

    def jac(t: float, y: np.ndarray) -> StructuredJacobian:
        counts.njev += 1
        return foam.jacobian(t, y)

    if choice == "reuse":
        lay = foam.layout

        factors = reuse.Factors(lambda data: _factor(lay, data), counts)

        def lu(a: _Scaled):
            data = _step_data(a)
            return factors.matrix(data, lay.matrix(data), lay.n)

        solver.solve_lu = _solve_stale
        solver.factors = factors
    else:

        def lu(a: _Scaled):
            counts.nlu += 1
            return _lu(a, backend)

        def solve_lu(lu, b: np.ndarray) -> np.ndarray:
            counts.nsolve = getattr(counts, "nsolve", 0) + 1
            return _solve(lu, b)

        solver.solve_lu = solve_lu

    solver.jac = jac
    solver.jac_update = foam.reslope
    solver.J = jac(solver.t, solver.y)
    solver.lu = lu
    solver.I = _Identity(foam.n)


def _solve_stale(lu: reuse.StaleLU, b: np.ndarray) -> np.ndarray:
    return lu.solve(b)
