"""The paper's four-bubble swirl-cooperation model (Fig. 5g,h).

Four bubbles: ``left``, ``top``, ``bottom``, ``right``; top and bottom share the
central film whose two ends are vertices A (left end) and B (right end). The
cluster floats free in air. The bottom and right bubbles' gas is set unequal
and kept (``bottom_gas``, ``right_gas``, relative to equal pressures); the top
bubble's gas relative to the left's is the disorder ``ratio``. After relaxation
the left bubble is driven through one sine cycle of ``period`` seconds, and A
and B are classified clockwise (-1) or counter-clockwise (+1) by the sign of
the area their paths enclose; they cooperate when the signs agree.
"""

from __future__ import annotations

import numpy as np

import foammesh as fm
from solvers.dynamics.drive import Sine
from solvers.dynamics.params import Params
from solvers.dynamics.relax import relax
from solvers.dynamics.simulation import Simulation
from solvers.models.three_film import loop_area

LEFT, TOP, BOTTOM, RIGHT = 0, 1, 2, 3


def four_bubble_mesh(ratio: float = 1.0, *, size: float = 2.5e-3, bottom_gas: float = 0.85,
                     right_gas: float = 1.15) -> fm.FoamMesh:  # fmt: skip
    """The four-bubble cluster (unrelaxed), gas contents set; ``size`` (m) is the unit of the layout."""
    s = size
    polys = [
        [(0, 0), (s, 0), (s, 2 * s), (0, 2 * s)],
        [(s, s), (3 * s, s), (3 * s, 2 * s), (s, 2 * s)],
        [(s, 0), (3 * s, 0), (3 * s, s), (s, s)],
        [(3 * s, 0), (4 * s, 0), (4 * s, 2 * s), (3 * s, 2 * s)],
    ]
    m = fm.from_polygons(polys, boundary="free")
    m.gas[TOP] = ratio * m.gas[LEFT] * (m.face_areas()[TOP] / m.face_areas()[LEFT])
    m.gas[BOTTOM] *= bottom_gas
    m.gas[RIGHT] *= right_gas
    return m


def central_vertices(mesh: fm.FoamMesh) -> tuple[int, int]:
    """Vertices A (left) and B (right): the two whose three faces are all bubbles."""
    inner = [
        v
        for v in mesh.vertex_ids()
        if not any(mesh.exterior[mesh.he_bubble[h]] for h in np.flatnonzero(mesh.he_origin == v))
    ]
    if len(inner) != 2:
        raise ValueError(f"expected two central vertices, found {len(inner)}")
    a, b = sorted(inner, key=lambda v: mesh.xy[v, 0])
    return int(a), int(b)


def four_bubble(
    ratio: float = 1.0,
    period: float = 10.0,
    *,
    amplitude: float = 0.3,
    bottom_gas: float = 0.85,
    right_gas: float = 1.15,
    params: Params | None = None,
    samples: int = 200,
) -> dict[str, float]:
    """One sine cycle of the left bubble after relaxation; swirl of A and B.

    Parameters
    ----------
    ratio : float
        Top bubble's gas over the left's (at equal areas); 1 is the least disorder.
    period : float
        Sine period (s): the strain rate is ~ amplitude / period.
    amplitude : float
        Volume amplitude as a fraction of the left bubble's volume.
    bottom_gas, right_gas : float
        Gas of the bottom and right bubbles relative to equal pressures (held fixed).
    params : Params, optional
        Physical parameters (default the paper's; overdamped).
    samples : int
        Frames recorded over the cycle.

    Returns
    -------
    dict
        ``swirl_a``, ``swirl_b`` (+1 CCW, -1 CW), ``area_a``, ``area_b`` (m^2, signed),
        ``cooperate`` (1.0 if the signs agree, else 0.0), ``ratio``, ``period``, ``t1_count``.
    """
    p = params or Params()
    m = four_bubble_mesh(ratio, bottom_gas=bottom_gas, right_gas=right_gas)
    relax(m, p)
    a, b = central_vertices(m)
    sim = Simulation(m, p, Sine(period=period), active=[LEFT], fraction=amplitude, record_every=period / samples,
                     progress=False)  # fmt: skip
    traj = sim.run(1)
    xa, xb = traj.vertex_xy[:, a], traj.vertex_xy[:, b]
    area_a = loop_area(xa[:, 0], xa[:, 1])
    area_b = loop_area(xb[:, 0], xb[:, 1])
    sa, sb = float(np.sign(area_a)), float(np.sign(area_b))
    return {
        "ratio": float(ratio),
        "period": float(period),
        "swirl_a": sa,
        "swirl_b": sb,
        "area_a": area_a,
        "area_b": area_b,
        "cooperate": float(sa == sb and sa != 0),
        "t1_count": float(len(sim.t1_log)),
    }


def four_bubble_phase_diagram(
    ratios: tuple[float, ...] = (1.0, 0.7, 0.4, 0.2), periods: tuple[float, ...] = (2.0, 5.0, 10.0, 20.0), **kw: float
) -> dict[str, np.ndarray]:
    """Cooperation over disorder (gas ratio) x strain rate (period): arrays ``(len(ratios), len(periods))``."""
    coop = np.zeros((len(ratios), len(periods)))
    sa = np.zeros_like(coop)
    sb = np.zeros_like(coop)
    for i, r in enumerate(ratios):
        for j, per in enumerate(periods):
            out = four_bubble(r, per, **kw)  # type: ignore[arg-type]
            coop[i, j], sa[i, j], sb[i, j] = out["cooperate"], out["swirl_a"], out["swirl_b"]
    return {"ratio": np.asarray(ratios), "period": np.asarray(periods), "cooperate": coop, "swirl_a": sa, "swirl_b": sb}
