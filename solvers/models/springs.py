"""The linear spring network of the paper's SI (for comparison with the foam).

Nodes are a foam's vertices, springs its films (rest length = the initial chord,
one spring constant ``k`` for all), plate drag ``beta`` on every node and no
bubble volume constraint: ``beta dx/dt = sum k (|d| - L0) d/|d| + F_drive``. The
drive is a radial force ``F0 s(t)`` on the nodes of the active bubble (away from
its centroid), ``s(t) = sin(2 pi t / period)`` for one cycle. Pinned vertices stay put.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

import foammesh as fm
from solvers.dynamics.simulation import central_bubble
from solvers.models.three_film import loop_area


@njit(cache=True)
def spring_forces(xy, ends, rest, k, out):
    """Hookean forces (N) of springs ``ends (ns, 2)`` with rest lengths ``rest`` into ``out (nv, 2)``."""
    out[:, :] = 0.0
    for s in range(ends.shape[0]):
        a, b = ends[s, 0], ends[s, 1]
        dx, dy = xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1]
        d = np.hypot(dx, dy)
        if d == 0.0:
            continue
        f = k * (d - rest[s]) / d
        out[a, 0] += f * dx
        out[a, 1] += f * dy
        out[b, 0] -= f * dx
        out[b, 1] -= f * dy


def spring_network(
    n_bubbles: int = 200,
    *,
    seed: int = 0,
    k: float = 0.017,
    drag: float = 5e-3,
    force: float = 2e-6,
    period: float = 10.0,
    samples: int = 200,
    boundary: str = "pinned",
) -> dict[str, float]:
    """Drive a spring network built from a Voronoi foam through one sine cycle; summarise the swirl.

    Parameters
    ----------
    n_bubbles, seed, boundary :
        The Voronoi foam (a box) whose vertices and films become nodes and springs.
    k : float
        Spring constant (N/m); the default is ``lambda g / 3 mm`` of the foam's films.
    drag : float
        Node drag (N s/m).
    force : float
        Amplitude F0 (N) of the radial force on the active bubble's nodes.
    period : float
        Sine period (s).
    samples : int
        Frames over the cycle.

    Returns
    -------
    dict
        ``fraction_ccw`` of the moving nodes, ``neighbour_agreement`` (fraction of springs whose ends
        swirl the same way; 0.5 is no correlation), ``decay_exponent`` (slope of log max displacement
        against log distance), ``max_displacement`` (m), ``n_nodes``.
    """
    mesh = fm.voronoi_foam(n_bubbles, seed=seed, boundary=boundary)
    b = central_bubble(mesh)
    centre = mesh.bubble_centroids()[b]
    fids = mesh.film_ids()
    ends = mesh.film_ends()[fids].astype(np.int64)
    xy0 = mesh.xy.copy()
    rest = np.hypot(*(xy0[ends[:, 1]] - xy0[ends[:, 0]]).T)
    moving = (mesh.v_halfedge >= 0) & ~mesh.pinned
    hs = [int(mesh.b_halfedge[b])]
    while int(mesh.he_next[hs[-1]]) != hs[0]:
        hs.append(int(mesh.he_next[hs[-1]]))
    active = np.unique(mesh.he_origin[hs])
    radial = xy0[active] - centre
    radial /= np.hypot(*radial.T)[:, None]
    nv = xy0.shape[0]
    buf = np.zeros((nv, 2))

    def rate(t: float, y: np.ndarray) -> np.ndarray:
        xy = y.reshape(nv, 2)
        spring_forces(xy, ends, rest, k, buf)
        buf[active] += force * np.sin(2 * np.pi * t / period) * radial
        buf[~moving] = 0.0
        return (buf / drag).ravel()

    ts = np.linspace(0.0, period, samples + 1)
    sol = solve_ivp(rate, (0.0, period), xy0.ravel(), t_eval=ts, rtol=1e-8, atol=1e-12)
    path = sol.y.T.reshape(-1, nv, 2)
    ids = np.flatnonzero(moving)
    areas = np.array([loop_area(path[:, v, 0], path[:, v, 1]) for v in ids])
    sign = np.zeros(nv)
    sign[ids] = np.sign(areas)
    both = moving[ends[:, 0]] & moving[ends[:, 1]]
    agree = float(np.mean(sign[ends[both, 0]] == sign[ends[both, 1]]))
    disp = np.hypot(*(path[:, ids] - xy0[ids]).transpose(2, 0, 1)).max(axis=0)
    r = np.hypot(*(xy0[ids] - centre).T)
    far = r > 1.5 * np.sqrt(mesh.bubble_areas()[b] / np.pi)
    slope = float(np.polyfit(np.log(r[far]), np.log(disp[far] + 1e-30), 1)[0]) if far.sum() > 2 else float("nan")
    return {
        "fraction_ccw": float(np.mean(areas > 0)),
        "neighbour_agreement": agree,
        "decay_exponent": slope,
        "max_displacement": float(disp.max()),
        "n_nodes": float(ids.size),
    }
