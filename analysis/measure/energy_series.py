"""Energy of a foam over a run: total film length per frame, per cycle, and the local energy map.

A dry 2-D foam's energy is the film tension times the film area, E = lambda g L (g the plate
gap). The trajectory records L per frame (``total_film_length``); with a tension (N/m) and a gap
(m) in ``meta`` (or in ``meta["params"]``, as a simulation records them) the energy is reported
in J, otherwise as the film length L itself (the energy in units of lambda g, in the
trajectory's length unit). Per cycle, the value is taken at the cycle's first frame (the
stroboscopic state, before inflation), plus the final frame. The local energy map (the paper's
Fig. 6h-i) is :func:`foammesh.energy.local_energy_map` of a frame's mesh within 3 mean bubble
diameters, min-max normalised.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.measure.cycles import label_trajectory, strobe_frames


def energy_series(total_length: np.ndarray, tension: float | None = None, gap: float | None = None) -> np.ndarray:
    """Energy per frame: ``tension * gap * L`` (J) if a tension (N/m) and the plate gap (m) are
    given, else the film length L itself (the energy in units of tension x gap)."""
    L = np.asarray(total_length, dtype=float)
    return L * tension * gap if tension and gap else L.copy()


def trajectory_energy(traj: Any) -> dict[str, Any]:
    """Energy of a :class:`~foammesh.trajectory.Trajectory`: ``time``, ``energy`` per frame,
    ``normalised`` (by the first frame), ``strobe`` frame indices, ``per_cycle`` energy and
    ``length_per_cycle`` film length at those frames, ``relative_change`` (last strobe vs first)
    and the ``unit``."""
    cyc, _ = label_trajectory(traj)
    params = traj.meta.get("params") or {}  # a simulation records its Params there
    tension, gap = traj.meta.get("tension", params.get("tension")), traj.meta.get("gap", params.get("gap"))
    joules = bool(tension) and bool(gap)
    e = energy_series(traj.total_film_length, tension, gap)
    idx = strobe_frames(cyc)
    units = traj.meta.get("units", "m")
    return {
        "time": np.asarray(traj.time, dtype=float),
        "energy": e,
        "normalised": e / e[0],
        "strobe": idx,
        "per_cycle": e[idx],
        "length_per_cycle": np.asarray(traj.total_film_length, dtype=float)[idx],
        "relative_change": float(e[idx[-1]] / e[idx[0]] - 1.0),
        "unit": "J" if joules else units,
    }


def local_energy_available() -> bool:
    """Whether :func:`foammesh.energy.local_energy_map` can be imported."""
    try:
        from foammesh import energy
    except ImportError:
        return False
    return hasattr(energy, "local_energy_map")


def local_energy(
    mesh: Any, radius: float, grid: tuple[np.ndarray, np.ndarray] | None = None, resolution: int = 128
) -> Any:
    """:func:`foammesh.energy.local_energy_map` of ``mesh``: film length within ``radius`` (mesh
    units; the paper uses 3 mean bubble diameters) of each grid point, min-max normalised as the
    paper's Fig. 6h-i. Pass the ``(x, y)`` grid of another frame's map to compare frames."""
    from foammesh import energy

    return energy.local_energy_map(mesh, radius, grid=grid, resolution=resolution, normalize="minmax")


def map_arrays(emap: Any, y_axis: str = "up") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x, y, values)`` of a local energy map for drawing, y converted to up and increasing
    (``values[j, i]`` at ``(x[i], y[j])``)."""
    y, v = np.asarray(emap.y, dtype=float), np.asarray(emap.values)
    if y_axis == "down":
        y, v = -y[::-1], v[::-1]
    return np.asarray(emap.x, dtype=float), y, v


def local_energy_change(map0: Any, map1: Any) -> np.ndarray:
    """Relative change ``L1 / L0 - 1`` of the film length within the maps' radius, point by point,
    between two :func:`local_energy` maps on the same grid (dimensionless; negative: the foam
    there lost film length, i.e. annealed). NaN where the first map holds less than 0.85 of its
    median film length: disks that reach out of the foam, where the ratio measures the moving
    edge of the cluster rather than its structure."""
    same = np.array_equal(map0.x, map1.x) and np.array_equal(map0.y, map1.y)
    if map0.values.shape != map1.values.shape or not same:
        raise ValueError("local_energy_change: the two maps must share one grid (pass the first map's grid)")
    l0, l1 = np.asarray(map0.length, dtype=float), np.asarray(map1.length, dtype=float)
    inside = l0 > 0.85 * np.median(l0[l0 > 0]) if np.any(l0 > 0) else np.zeros(l0.shape, dtype=bool)
    out = np.full(l0.shape, np.nan)
    out[inside] = l1[inside] / l0[inside] - 1.0
    return out


#: Radii (mean diameters) of the disks about the active site whose film length per area is compared.
SITE_RADII = (3.0, 6.0)


def site_energy(mesh0: Any, mesh1: Any, center: np.ndarray, diameter: float, y_axis: str = "up") -> dict[str, Any]:
    """Film length per area (1/length, the local energy in units of tension x gap) within
    :data:`SITE_RADII` mean diameters of the active site, in the first and the last mesh, and
    its relative change (negative: the neighbourhood of the site annealed, the paper's Fig. 6).

    ``center`` is y up (as the measurements); the meshes are in their own convention ``y_axis``.
    """
    from foammesh import energy

    c = np.asarray(center, dtype=float).copy()
    if y_axis == "down":
        c[1] = -c[1]
    grid = (np.array([c[0]]), np.array([c[1]]))
    out: dict[str, Any] = {"radii_diameters": list(SITE_RADII), "before": [], "after": [], "relative_change": []}
    for r in SITE_RADII:
        e0, e1 = (float(energy.local_energy_map(m, r * diameter, grid=grid, normalize="density").values.ravel()[0])
                  for m in (mesh0, mesh1))  # fmt: skip
        out["before"].append(e0)
        out["after"].append(e1)
        out["relative_change"].append(e1 / e0 - 1.0 if e0 else float("nan"))
    return out
