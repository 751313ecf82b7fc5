"""The paper's four-bubble swirl-cooperation model (Fig. 5g,h).

Four bubbles: ``left``, ``top``, ``bottom``, ``right``; top and bottom share the
central film whose two ends are vertices A (left end) and B (right end). The
bottom and right bubbles' gas is set unequal and kept (``bottom_gas``,
``right_gas``, relative to equal pressures); the disorder ``ratio`` is the top
bubble's gas over the left's (the paper's ``nRT_top / nRT_left``), set by changing
the top's gas, the left's, or both (``disorder``). After relaxation the left
bubble is driven through one sine cycle of ``period`` seconds, and A and B are
classified clockwise (-1) or counter-clockwise (+1) by the sign of the area their
paths enclose; they cooperate when the signs agree.

Variants (keyword arguments of :func:`four_bubble`):

- ``boundary``: ``"free"`` (the cluster floats in air) or ``"pinned"`` (after the free
  relaxation, the four outer vertices, the far ends of the films from A and B, are
  held where they are, as a cluster confined between walls; the outer films still
  bulge against the atmosphere);
- ``swirl_frame``: ``"lab"`` or ``"centroid"`` (A's and B's paths relative to the
  cluster's area centroid, which removes the cluster's rigid-body drift; the centroid also
  moves as the left bubble grows, and a loop's sign in a moving frame depends on which point
  is the origin);
- ``dynamics``: ``"overdamped"`` (the production implicit solver) or ``"inertial"``
  (the paper's second-order model integrated by classic RK4 with the masses of
  ``params``, :mod:`solvers.models.inertial_rk4`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from tqdm.auto import tqdm

import foammesh as fm
from solvers.dynamics.drive import Sine
from solvers.dynamics.params import Params
from solvers.dynamics.relax import relax
from solvers.dynamics.simulation import Simulation
from solvers.models.inertial_rk4 import rk4_sine
from solvers.models.three_film import loop_area

LEFT, TOP, BOTTOM, RIGHT = 0, 1, 2, 3
BOUNDARIES = ("free", "pinned")
SWIRL_FRAMES = ("lab", "centroid")
DYNAMICS = ("overdamped", "inertial")
DISORDERS = ("top", "left", "split")


def _choice(name: str, value: str, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"four_bubble: {name} must be one of {', '.join(map(repr, allowed))}, got {value!r}")


def four_bubble_mesh(ratio: float = 1.0, *, size: float = 2.5e-3, bottom_gas: float = 0.85, right_gas: float = 1.15,
                     disorder: str = "top") -> fm.FoamMesh:  # fmt: skip
    """The four-bubble cluster (unrelaxed, free), gas contents set.

    Parameters
    ----------
    ratio : float
        Top bubble's gas over the left's at equal areas (> 0); 1 is the least disorder.
    size : float
        Unit of the layout (m): the left and right bubbles are ``size x 2 size``, top
        and bottom ``2 size x size``, all at atmospheric pressure before the gas is set.
    bottom_gas, right_gas : float
        Gas of the bottom and right bubbles relative to equal pressures (> 0).
    disorder : {"top", "left", "split"}
        How ``ratio`` is made: ``"top"`` scales the top bubble's gas by ``ratio``;
        ``"left"`` scales the left's by ``1 / ratio``; ``"split"`` scales the top's by
        ``sqrt(ratio)`` and the left's by ``1 / sqrt(ratio)`` (the paper varies both).
    """
    _choice("disorder", disorder, DISORDERS)
    for name, v in (("ratio", ratio), ("bottom_gas", bottom_gas), ("right_gas", right_gas)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"four_bubble: {name} must be a positive finite number, got {v!r}")
    s = size
    polys = [
        [(0, 0), (s, 0), (s, 2 * s), (0, 2 * s)],
        [(s, s), (3 * s, s), (3 * s, 2 * s), (s, 2 * s)],
        [(s, 0), (3 * s, 0), (3 * s, s), (s, s)],
        [(3 * s, 0), (4 * s, 0), (4 * s, 2 * s), (3 * s, 2 * s)],
    ]
    m = fm.from_polygons(polys, boundary="free")
    m.gas[TOP] = m.gas[LEFT] * (m.face_areas()[TOP] / m.face_areas()[LEFT])  # equal pressures
    top, left = {"top": (ratio, 1.0), "left": (1.0, 1.0 / ratio), "split": (ratio**0.5, ratio**-0.5)}[disorder]
    m.gas[TOP] *= top
    m.gas[LEFT] *= left
    m.gas[BOTTOM] *= bottom_gas
    m.gas[RIGHT] *= right_gas
    return m


def central_vertices(mesh: fm.FoamMesh) -> tuple[int, int]:
    """Vertices A (left) and B (right): the two whose three faces are all bubbles."""
    inner = [v for v in mesh.vertex_ids() if v not in outer_vertices(mesh)]
    if len(inner) != 2:
        raise ValueError(f"expected two central vertices, found {len(inner)}")
    a, b = sorted(inner, key=lambda v: mesh.xy[v, 0])
    return int(a), int(b)


def outer_vertices(mesh: fm.FoamMesh) -> list[int]:
    """Live vertices on the cluster's outline (one of their faces is the outside)."""
    return [
        int(v)
        for v in mesh.vertex_ids()
        if any(mesh.exterior[mesh.he_bubble[h]] for h in np.flatnonzero(mesh.he_origin == v))
    ]


def cluster_centroid(bubble_xy: np.ndarray, bubble_area: np.ndarray) -> np.ndarray:
    """Area centroid (m) of the cluster per frame: ``sum_b A_b c_b / sum_b A_b`` over live bubbles.

    ``bubble_xy (nt, nb, 2)`` are the bubbles' exact centroids, ``bubble_area (nt, nb)`` their areas
    (m^2); dead bubbles (NaN) are left out. Returns ``(nt, 2)``.
    """
    ok = np.isfinite(bubble_area)
    a = np.where(ok, bubble_area, 0.0)
    c = np.where(ok[..., None], bubble_xy, 0.0)
    return (a[..., None] * c).sum(1) / a.sum(1)[:, None]


def framed_loop_area(path: np.ndarray, origin: np.ndarray | None = None) -> float:
    """Signed area (m^2, CCW positive) of a path ``(nt, 2)`` closed by its end-to-start chord, seen from ``origin``.

    ``origin (nt, 2)`` is the moving frame's origin per frame (e.g. :func:`cluster_centroid`);
    ``None`` is the lab frame. A path that moves rigidly with the origin encloses zero area.
    """
    p = np.asarray(path, dtype=float)
    if origin is not None:
        p = p - np.asarray(origin, dtype=float)
    return loop_area(p[:, 0], p[:, 1])


def four_bubble_paths(
    ratio: float = 1.0,
    period: float = 10.0,
    *,
    amplitude: float = 0.3,
    bottom_gas: float = 0.85,
    right_gas: float = 1.15,
    disorder: str = "top",
    boundary: str = "free",
    dynamics: str = "overdamped",
    params: Params | None = None,
    samples: int = 200,
    dt: float | None = None,
) -> dict[str, Any]:
    """Relax the cluster and drive the left bubble through one sine cycle; the recorded paths.

    Parameters are those of :func:`four_bubble` (which classifies these paths).

    Returns
    -------
    dict
        ``vertex_xy`` ``(nt, nv, 2)`` (m) per frame, ``centroid`` ``(nt, 2)`` (m, the cluster's
        area centroid), ``a``, ``b`` (ids of A and B), ``outer`` (ids of the outer vertices),
        ``areas`` (m^2, the relaxed areas of left, top, bottom, right) and ``t1_count``.
    """
    _choice("boundary", boundary, BOUNDARIES)
    _choice("dynamics", dynamics, DYNAMICS)
    if not (np.isfinite(period) and period > 0):
        raise ValueError(f"four_bubble: period must be a positive number of seconds, got {period!r}")
    p = params or Params()
    m = four_bubble_mesh(ratio, bottom_gas=bottom_gas, right_gas=right_gas, disorder=disorder)
    relax(m, p)
    a, b = central_vertices(m)
    outer = outer_vertices(m)
    areas = m.bubble_areas()[[LEFT, TOP, BOTTOM, RIGHT]]
    if boundary == "pinned":
        m.pinned[outer] = True
        m.boundary = "pinned"
    t1s = 0
    if dynamics == "overdamped":
        sim = Simulation(m, p, Sine(period=period), active=[LEFT], fraction=amplitude,
                         record_every=period / samples, progress=False)  # fmt: skip
        traj = sim.run(1)
        vxy, bxy, barea, t1s = traj.vertex_xy, traj.bubble_xy, traj.bubble_area, len(sim.t1_log)
    else:
        _, states = rk4_sine(m, p, period=period, active=[LEFT], fraction=amplitude, samples=samples, dt=dt)
        nv, nf = m.xy.shape[0], m.height.shape[0]
        frame = m.copy()
        frames = []
        for y in states:
            frame.xy[:] = y[: 2 * nv].reshape(nv, 2)
            frame.height[:] = y[2 * nv : 2 * nv + nf]
            frames.append((frame.xy.copy(), frame.bubble_centroids(), frame.bubble_areas()))
        vxy, bxy, barea = (np.array(z) for z in zip(*frames, strict=True))
    return {"vertex_xy": vxy, "centroid": cluster_centroid(bxy, barea), "a": a, "b": b, "outer": outer,
            "areas": areas, "t1_count": t1s}  # fmt: skip


def four_bubble(
    ratio: float = 1.0,
    period: float = 10.0,
    *,
    amplitude: float = 0.3,
    bottom_gas: float = 0.85,
    right_gas: float = 1.15,
    disorder: str = "top",
    boundary: str = "free",
    swirl_frame: str = "lab",
    dynamics: str = "overdamped",
    params: Params | None = None,
    samples: int = 200,
    dt: float | None = None,
) -> dict[str, Any]:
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
    disorder : {"top", "left", "split"}
        Which bubbles' gas makes ``ratio`` (see :func:`four_bubble_mesh`).
    boundary : {"free", "pinned"}
        ``"pinned"``: the four outer vertices are held at their relaxed positions while driven.
    swirl_frame : {"lab", "centroid"}
        Frame of the swirl: the lab, or relative to the cluster's area centroid
        (:func:`cluster_centroid`; the rigid-body drift removed).
    dynamics : {"overdamped", "inertial"}
        The implicit overdamped solver, or the inertial model by RK4 with ``params``' masses.
    params : Params, optional
        Physical parameters (default the paper's).
    samples : int
        Frames recorded over the cycle.
    dt : float, optional
        RK4 step (s) of the inertial model (default: the stable step, see
        :func:`solvers.models.inertial_rk4.rk4_sine`).

    Returns
    -------
    dict
        ``swirl_a``, ``swirl_b`` (+1 CCW, -1 CW, in ``swirl_frame``), ``area_a``, ``area_b``
        (m^2, signed, in ``swirl_frame``), ``area_a_lab``, ``area_b_lab``,
        ``area_a_centroid``, ``area_b_centroid`` (both frames, m^2), ``cooperate`` (1.0 if
        the signs agree, else 0.0), ``area_disorder`` (std / mean of the four relaxed bubble
        areas), ``drift`` (m, the largest excursion of the cluster's centroid), ``ratio``,
        ``period``, ``t1_count``, and the variant's ``boundary``, ``swirl_frame``,
        ``dynamics``, ``disorder``.
    """
    _choice("swirl_frame", swirl_frame, SWIRL_FRAMES)
    run = four_bubble_paths(ratio, period, amplitude=amplitude, bottom_gas=bottom_gas, right_gas=right_gas,
                            disorder=disorder, boundary=boundary, dynamics=dynamics, params=params, samples=samples,
                            dt=dt)  # fmt: skip
    vxy, centre, a, b, areas = run["vertex_xy"], run["centroid"], run["a"], run["b"], run["areas"]
    out: dict[str, Any] = {"ratio": float(ratio), "period": float(period)}
    for frame, origin in (("lab", None), ("centroid", centre)):
        out[f"area_a_{frame}"] = framed_loop_area(vxy[:, a], origin)
        out[f"area_b_{frame}"] = framed_loop_area(vxy[:, b], origin)
    area_a, area_b = out[f"area_a_{swirl_frame}"], out[f"area_b_{swirl_frame}"]
    sa, sb = float(np.sign(area_a)), float(np.sign(area_b))
    out.update(
        swirl_a=sa,
        swirl_b=sb,
        area_a=area_a,
        area_b=area_b,
        cooperate=float(sa == sb and sa != 0),
        area_disorder=float(areas.std() / areas.mean()),
        drift=float(np.hypot(*(centre - centre[0]).T).max()),
        t1_count=float(run["t1_count"]),
        boundary=boundary,
        swirl_frame=swirl_frame,
        dynamics=dynamics,
        disorder=disorder,
    )
    return out


def four_bubble_phase_diagram(
    ratios: tuple[float, ...] = (1.0, 0.7, 0.4, 0.2),
    periods: tuple[float, ...] = (2.0, 5.0, 10.0, 20.0),
    *,
    progress: bool = False,
    **kw: Any,
) -> dict[str, np.ndarray]:
    """Cooperation over disorder (gas ratio) x strain rate (period), one :func:`four_bubble` run per point.

    Parameters
    ----------
    ratios, periods : tuple of float
        The grid: top-over-left gas ratios and sine periods (s).
    progress : bool
        Show a tqdm bar over the points.
    **kw
        Passed to :func:`four_bubble` (e.g. ``boundary="pinned"``, ``dynamics="inertial"``).

    Returns
    -------
    dict
        ``ratio``, ``period`` (the axes), and arrays ``(len(ratios), len(periods))``:
        ``cooperate``, ``swirl_a``, ``swirl_b`` (in the chosen ``swirl_frame``), ``area_a``,
        ``area_b`` (m^2, same frame), ``area_a_lab``, ``area_b_lab``, ``area_a_centroid``,
        ``area_b_centroid`` (m^2), ``drift`` (m).
    """
    keys = ("cooperate", "swirl_a", "swirl_b", "area_a", "area_b", "area_a_lab", "area_b_lab", "area_a_centroid",
            "area_b_centroid", "drift")  # fmt: skip
    res = {k: np.zeros((len(ratios), len(periods))) for k in keys}
    bar = tqdm(total=len(ratios) * len(periods), disable=not progress, desc="four bubbles", unit="point")
    for i, r in enumerate(ratios):
        for j, per in enumerate(periods):
            out = four_bubble(r, per, **kw)
            for k in keys:
                res[k][i, j] = out[k]
            bar.update(1)
    bar.close()
    return {"ratio": np.asarray(ratios, dtype=float), "period": np.asarray(periods, dtype=float), **res}
