"""The frozen-pressure Jacobian's entries film by film: ``J_loc`` and ``U`` of :mod:`solvers.dynamics.stiff`.

Both force models are sums of per-film terms: film ``f`` (ends ``a``, ``b``, height
``h``) adds to the forces on ``a`` and ``b`` and makes its own film force, from its
five degrees of freedom ``(xa, ya, xb, yb, h)`` and its pressure difference ``dP``
alone (:func:`solvers.dynamics.forces.force_pass`). So the Jacobian of the rates at
frozen pressures with the drag taken linear is the sum of 5 x 5 blocks, one a film,
and ``U = d rate / d P`` of 5-vectors ``d rate / d dP``. :func:`film_blocks` takes
them by central differences of that per-film term (10 evaluations of one film's
force instead of ~25 evaluations of the whole foam's by column colouring), in one
numba pass; :class:`FilmAssembly` adds them into the augmented matrix's values at
positions found once per topology.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from foammesh import arcs
from solvers.dynamics.forces import PAPER, len_dc, seg_dc, seg_dh


@njit(cache=True, inline="always")
def _film_rates(q, dp, tension, gap, model, vdrag, fdrag, out):
    """The rates one film makes (drag linear): ``out = (Fa / bv, Fb / bv, F_f / (bf c))``, 5 entries."""
    xa, ya, xb, yb, hh = q[0], q[1], q[2], q[3], q[4]
    c = np.hypot(xb - xa, yb - ya)
    ux, uy = (xb - xa) / c, (yb - ya) / c
    tt = 2.0 * hh / c
    den = 1.0 / (1.0 + tt * tt)
    sn = 2.0 * tt * den
    lg = tension * gap
    if model == PAPER:
        cs = (1.0 - tt * tt) * den
        out[0] = lg * (cs * ux + sn * uy)
        out[1] = lg * (-sn * ux + cs * uy)
        out[2] = lg * (-cs * ux + sn * uy)
        out[3] = lg * (-sn * ux - cs * uy)
        out[4] = gap * (dp * c - 2.0 * tension * sn)
    else:
        th = arcs.half_angle(c, hh)
        ldc = len_dc(th)
        sdc = c * seg_dc(th)
        sdh = c * seg_dh(th)
        gp = gap * dp
        out[0] = lg * ldc * ux + gp * (0.5 * yb - sdc * ux)
        out[1] = lg * ldc * uy + gp * (-0.5 * xb - sdc * uy)
        out[2] = -lg * ldc * ux + gp * (-0.5 * ya + sdc * ux)
        out[3] = -lg * ldc * uy + gp * (0.5 * xa + sdc * uy)
        out[4] = gap * (dp - tension * 2.0 * sn / c) * sdh
    for k in range(4):
        out[k] /= vdrag
    out[4] /= fdrag * c


@njit(cache=True)
def film_blocks(xy, origin, face, height, active_v, pressure, tension, gap, model, vdrag, fdrag, step, loc, u):
    """Per-film blocks of the frozen-pressure, linear-drag rates' Jacobian, in place.

    ``loc (nf, 5, 5)``: ``d rate_i / d q_j`` with rows and columns ordered ``(xa, ya, xb,
    yb, h)`` (1/s; a vertex row zero where the vertex does not move); ``u (nf, 5)``:
    ``d rate_i / d dP`` (m/(s Pa)), ``dP = P[face[2f]] - P[face[2f+1]]``. Central differences
    with absolute step ``step`` (m) in the coordinates; the rates are linear in ``dP``, so a
    1 Pa step there is exact to round-off. Dead films and films of zero chord get zeros.
    """
    q = np.empty(5)
    rp = np.empty(5)
    rm = np.empty(5)
    for f in range(height.shape[0]):
        a = origin[2 * f]
        loc[f] = 0.0
        u[f] = 0.0
        if a < 0:
            continue
        b = origin[2 * f + 1]
        q[0], q[1], q[2], q[3], q[4] = xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], height[f]
        if np.hypot(q[2] - q[0], q[3] - q[1]) == 0.0:
            continue
        dp = pressure[face[2 * f]] - pressure[face[2 * f + 1]]
        for j in range(5):
            qj = q[j]
            q[j] = qj + step
            _film_rates(q, dp, tension, gap, model, vdrag, fdrag, rp)
            q[j] = qj - step
            _film_rates(q, dp, tension, gap, model, vdrag, fdrag, rm)
            q[j] = qj
            for i in range(5):
                loc[f, i, j] = (rp[i] - rm[i]) / (2.0 * step)
        _film_rates(q, dp + 1.0, tension, gap, model, vdrag, fdrag, rp)
        _film_rates(q, dp - 1.0, tension, gap, model, vdrag, fdrag, rm)
        for i in range(5):
            u[f, i] = 0.5 * (rp[i] - rm[i])
        for side in range(2):
            if not active_v[origin[2 * f + side]]:
                for j in range(5):
                    loc[f, 2 * side, j] = 0.0
                    loc[f, 2 * side + 1, j] = 0.0
                u[f, 2 * side] = 0.0
                u[f, 2 * side + 1] = 0.0


class FilmAssembly:
    """Where :func:`film_blocks`' entries go in an augmented layout's values, found once per topology.

    ``layout`` is the :class:`solvers.dynamics.stiff.AugmentedLayout` of ``mesh``'s current
    topology (``nv`` vertex slots, ``nb`` bubble slots); ``paper``: the paper's force model,
    whose vertex rows do not depend on the pressures (no ``U`` entries there).
    """

    def __init__(self, mesh, nv: int, nb: int, layout, paper: bool) -> None:
        nf = mesh.height.shape[0]
        fl = np.flatnonzero(mesh.he_origin[0::2] >= 0)
        a, b = mesh.he_origin[2 * fl], mesh.he_origin[2 * fl + 1]
        idx = np.stack([2 * a, 2 * a + 1, 2 * b, 2 * b + 1, 2 * nv + fl], axis=1)
        rows = np.broadcast_to(idx[:, :, None], (fl.size, 5, 5)).ravel()
        cols = np.broadcast_to(idx[:, None, :], (fl.size, 5, 5)).ravel()
        self.films, self.size = fl, layout.row.size
        self.rows = idx  # each film's five rows (and columns) in the state
        self.pos_loc = self._where(layout, rows, cols)
        n = layout.n
        u_film, u_row, u_col, u_sign = [], [], [], []
        which = [4] if paper else [0, 1, 2, 3, 4]
        for side, sign in ((0, 1.0), (1, -1.0)):
            fc = mesh.he_bubble[2 * fl + side]
            inner = np.flatnonzero(fc < nb)
            for r in which:
                u_film.append(fl[inner])
                u_row.append(idx[inner, r])
                u_col.append(n + fc[inner])
                u_sign.append(np.full(inner.size, sign))
        self.u_film = np.concatenate(u_film)
        self.u_row = np.concatenate([np.full(x.size, r) for x, r in zip(u_film, which * 2, strict=True)])
        self.u_sign = np.concatenate(u_sign)
        self.u_state_row = np.concatenate(u_row)
        self.pos_u = self._where(layout, self.u_state_row, np.concatenate(u_col))
        self.loc = np.zeros((nf, 5, 5))
        self.u = np.zeros((nf, 5))

    @staticmethod
    def _where(layout, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        pos = np.minimum(layout.where(rows, cols), layout.row.size - 1)
        if not (np.array_equal(layout.row[pos], rows) and np.array_equal(layout.indices[pos], cols)):
            raise ValueError("FilmAssembly: a film's Jacobian entry is outside the augmented pattern")
        return pos

    def values(self, scale: np.ndarray) -> np.ndarray:
        """``J_loc``'s and ``U``'s entries summed into the layout's value array (zeros elsewhere).

        ``scale`` (one factor per state row): each entry multiplied by its row's factor as it
        is added, so a row scaling of the result costs no pass of its own over the whole array
        (at 3*10^4 bubbles the array is 23 MB, beyond the cache).
        """
        out = np.zeros(self.size)
        _scatter(self.films, self.loc, self.pos_loc, self.rows, self.u_film, self.u_row, self.u_state_row, self.u_sign,
                 self.u, self.pos_u, np.ascontiguousarray(scale, dtype=np.float64), out)  # fmt: skip
        return out


@njit(cache=True)
def _scatter(films, loc, pos_loc, rows, u_film, u_row, u_state_row, u_sign, u, pos_u, scale, out):
    k = 0
    for i in range(films.size):
        f = films[i]
        for r in range(5):
            s = scale[rows[i, r]]
            for c in range(5):
                out[pos_loc[k]] += s * loc[f, r, c]
                k += 1
    for j in range(pos_u.size):
        out[pos_u[j]] += scale[u_state_row[j]] * (u_sign[j] * u[u_film[j], u_row[j]])
