"""Film energy of a 2D foam: total length, tension energy, perimeters, and the local energy map.

In a Hele-Shaw cell a film is a liquid sheet of height ``gap`` spanning the
plates, with two surfaces; its energy is ``lambda * gap * length``, where the
film tension ``lambda`` (N/m) is twice the liquid's surface tension. Because
``lambda * gap`` is the same for every film, the foam's potential energy is
proportional to its total film length, which the paper (Kroo, Bull, Prakash,
Fig. 6f-i) uses as the energy, globally and locally.

Lengths are in the mesh's units (m for physics, px for images).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit

if TYPE_CHECKING:
    from .mesh import FoamMesh

#: Normalisations :func:`local_energy_map` knows.
NORMALIZATIONS = ("minmax", "mean", "density", "none")


def total_length(mesh: FoamMesh) -> float:
    """Total arc length of all live films (mesh units), the foam's energy over ``lambda * gap``."""
    return mesh.total_film_length()


def energy(mesh: FoamMesh, tension: float, gap: float | None = None) -> float:
    """Surface energy ``tension * gap * total_length`` (J for SI meshes).

    Parameters
    ----------
    tension : float
        Film tension lambda (N/m): twice the surface tension, both faces of the film.
    gap : float, optional
        Plate gap (m), the film height; default ``mesh.gap``. Pass ``gap=1.0``
        for the energy per unit gap (J/m), i.e. ``tension * length``.
    """
    g = mesh.gap if gap is None else float(gap)
    if not (np.isfinite(tension) and np.isfinite(g)):
        raise ValueError(f"tension and gap must be finite, got {tension!r}, {g!r}")
    return float(tension) * g * total_length(mesh)


def bubble_perimeters(mesh: FoamMesh) -> np.ndarray:
    """Arc-length perimeter of every bubble slot (mesh units); NaN for removed bubbles."""
    return mesh.bubble_perimeters()


@njit(cache=True, error_model="numpy")
def _arc_in_disk(qx, qy, R, T, r):
    """Length of the arc ``phi in [-T, T]`` on a circle of radius ``R`` inside a disk of radius ``r``.

    The disk centre is ``q`` in the arc's frame: origin at the arc's apex,
    ``+y`` from the circle's centre towards the apex, ``+x`` along the chord,
    so the circle's centre is ``(0, -R)`` and the arc is
    ``(R sin phi, R cos phi - R)``.
    """
    py = qy + R
    d2_minus_r2 = qx * qx + qy * qy + 2.0 * R * qy
    D = np.sqrt(qx * qx + py * py)
    dmr = d2_minus_r2 / (D + R)  # D - R without cancellation
    disc = r * r - dmr * dmr
    if disc <= 0.0:
        return 0.0
    if D == 0.0:
        return 2.0 * T * R
    t = disc / (4.0 * R * D)
    if t >= 1.0:
        return 2.0 * T * R
    alpha = 2.0 * np.arcsin(np.sqrt(t))
    beta = np.arctan2(qx, py)
    tot = 0.0
    for m in (-1, 0, 1):
        lo = max(-T, beta - alpha + 2.0 * np.pi * m)
        hi = min(T, beta + alpha + 2.0 * np.pi * m)
        if hi > lo:
            tot += hi - lo
    return tot * R


@njit(cache=True)
def _segment_in_disk(wx, wy, ux, uy, L, r):
    """Length of the segment ``s u, s in [0, L]`` inside the disk of radius ``r`` centred at ``w``."""
    s0 = wx * ux + wy * uy
    d = wx * uy - wy * ux
    disc = r * r - d * d
    if disc <= 0.0:
        return 0.0
    half = np.sqrt(disc)
    lo = max(0.0, s0 - half)
    hi = min(L, s0 + half)
    return hi - lo if hi > lo else 0.0


@njit(cache=True)
def _length_within(xy, origin, height, gx, gy, r, out):
    """Add to ``out[j, i]`` the film length within ``r`` of ``(gx[i], gy[j])``, exactly, for every film."""
    nf = height.shape[0]
    for f in range(nf):
        a = origin[2 * f]
        b = origin[2 * f + 1]
        if a < 0 or b < 0:
            continue
        ax, ay = xy[a, 0], xy[a, 1]
        dx, dy = xy[b, 0] - ax, xy[b, 1] - ay
        c = np.hypot(dx, dy)
        if c == 0.0:
            continue
        ux, uy = dx / c, dy / c
        h = height[f]
        theta = 2.0 * np.arctan2(2.0 * h, c)
        mx, my = ax + 0.5 * dx, ay + 0.5 * dy
        reach = r + max(0.5 * c, abs(h))  # the arc lies within max(c/2, |h|) of the chord midpoint
        i0 = np.searchsorted(gx, mx - reach)
        i1 = np.searchsorted(gx, mx + reach, side="right")
        j0 = np.searchsorted(gy, my - reach)
        j1 = np.searchsorted(gy, my + reach, side="right")
        straight = abs(theta) < 1e-9
        if not straight:
            R = c / (2.0 * abs(np.sin(theta)))
            T = abs(theta)
            # Unit vector from the circle's centre to the apex: right of a -> b if h > 0.
            sgn = 1.0 if h > 0 else -1.0
            nx, ny = sgn * uy, -sgn * ux
            px, py = mx + h * uy, my - h * ux  # the apex
        for j in range(j0, j1):
            for i in range(i0, i1):
                ex, ey = gx[i] - mx, gy[j] - my
                if ex * ex + ey * ey > reach * reach:
                    continue
                if straight:
                    out[j, i] += _segment_in_disk(gx[i] - ax, gy[j] - ay, ux, uy, c, r)
                else:
                    qx = (gx[i] - px) * ux + (gy[j] - py) * uy
                    qy = (gx[i] - px) * nx + (gy[j] - py) * ny
                    out[j, i] += _arc_in_disk(qx, qy, R, T, r)


@dataclass(frozen=True)
class LocalEnergyMap:
    """Film length within ``radius`` of every point of a grid.

    Attributes
    ----------
    x, y : numpy.ndarray
        Grid coordinates (mesh units), increasing; ``values[j, i]`` is at ``(x[i], y[j])``.
    values : numpy.ndarray
        ``(len(y), len(x))`` map, normalised as ``normalize`` says.
    length : numpy.ndarray
        The same map before normalisation: film length (mesh units) inside
        the disk of ``radius`` about each grid point.
    radius : float
        Disk radius (mesh units).
    normalize : str
        One of :data:`NORMALIZATIONS`.
    """

    x: np.ndarray
    y: np.ndarray
    values: np.ndarray
    length: np.ndarray
    radius: float
    normalize: str

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` for :func:`matplotlib.pyplot.imshow`."""
        return float(self.x[0]), float(self.x[-1]), float(self.y[0]), float(self.y[-1])

    def plot(self, ax: Any = None, mesh: FoamMesh | None = None, path: str | None = None) -> Any:
        """Draw the map (and, if given, the foam's films on top); save to ``path`` if given; returns the axes.

        Without ``ax`` a new off-screen figure is made (no pyplot state is touched).
        """
        if ax is None:
            from matplotlib.figure import Figure  # no pyplot: no global backend or figure state

            ax = Figure(figsize=(6, 6)).subplots()
        label = {
            "minmax": "local energy (min-max normalised)",
            "mean": "local energy / map mean",
            "density": "film length per area",
            "none": "film length within r",
        }
        im = ax.imshow(self.values, origin="lower", extent=self.extent, cmap="viridis", interpolation="nearest")
        ax.figure.colorbar(im, ax=ax, label=label[self.normalize], shrink=0.8)
        if mesh is not None:
            pts = mesh.sample_films(8)[mesh.film_ids()]
            for p in pts:
                ax.plot(p[:, 0], p[:, 1], color="white", lw=0.5)
        ax.set_aspect("equal")
        ax.set_title(f"local energy, r = {self.radius:.3g}")
        if path is not None:
            ax.figure.savefig(path, dpi=120, bbox_inches="tight")
        return ax


def default_radius(mesh: FoamMesh) -> float:
    """Three mean bubble diameters, the paper's radius for Fig. 6h-i (mesh units)."""
    a = mesh.bubble_areas()
    return float(3.0 * np.sqrt(4.0 * np.nanmean(a) / np.pi))


def local_energy_map(
    mesh: FoamMesh,
    radius: float | None = None,
    grid: tuple[np.ndarray, np.ndarray] | None = None,
    resolution: int = 256,
    normalize: str = "minmax",
) -> LocalEnergyMap:
    """Film length within ``radius`` of every grid point, normalised as the paper's Fig. 6h-i.

    The length of every circular-arc film inside the disk of ``radius`` about
    each grid point is computed exactly (circle-circle and segment-circle
    intersections, no sampling), so a straight film at distance ``d < r``
    contributes its chord ``2 sqrt(r^2 - d^2)``. Cost: each film visits only the
    grid points within ``radius`` plus its size, compiled with numba.

    Parameters
    ----------
    radius : float, optional
        Disk radius (mesh units); default three mean bubble diameters
        (:func:`default_radius`), as the paper uses.
    grid : (x, y) pair of 1-D arrays, optional
        Increasing grid coordinates; default a square-celled grid over the
        foam's bounding box with ``resolution`` points along its longer side.
    resolution : int
        Points along the longer side of the default grid.
    normalize : {"minmax", "mean", "density", "none"}
        ``"minmax"`` (default, the paper's colour scale): ``(E - min E) /
        (max E - min E)`` over the map, in [0, 1]; ``"mean"``: ``E / mean E``;
        ``"density"``: ``E / (pi r^2)``, film length per area (1/length), which
        compares across frames and foams; ``"none"``: ``E`` itself (length).
        Multiply ``length`` by ``lambda * gap`` for an energy in J.
        Grid points near the edge of the foam see less film, as in the paper.
    """
    if normalize not in NORMALIZATIONS:
        raise ValueError(f"normalize must be one of {NORMALIZATIONS}, not {normalize!r}")
    r = default_radius(mesh) if radius is None else float(radius)
    if not (np.isfinite(r) and r > 0):
        raise ValueError(f"radius must be positive and finite, got {radius!r}")
    if grid is None:
        if resolution < 2:
            raise ValueError(f"resolution must be at least 2, got {resolution}")
        p = mesh.xy[mesh.vertex_ids()]
        live = mesh.he_origin[0::2] >= 0
        pad = float(np.abs(mesh.height[live]).max(initial=0.0))
        lo, hi = p.min(axis=0) - pad, p.max(axis=0) + pad
        step = float((hi - lo).max()) / (resolution - 1)
        nx_, ny_ = (np.floor((hi - lo) / step + 1e-9).astype(int) + 1).tolist()
        x = lo[0] + step * np.arange(nx_)
        y = lo[1] + step * np.arange(ny_)
    else:
        x, y = (np.ascontiguousarray(g, dtype=np.float64) for g in grid)
        for name, g in (("x", x), ("y", y)):
            if g.ndim != 1 or g.size == 0 or not np.isfinite(g).all() or (np.diff(g) < 0).any():
                raise ValueError(f"grid {name} must be a non-empty increasing 1-D array of finite values")
    length = np.zeros((y.size, x.size))
    _length_within(mesh.xy, mesh.he_origin, mesh.height, x, y, r, length)
    if normalize == "none":
        values = length.copy()
    elif normalize == "density":
        values = length / (np.pi * r * r)
    elif normalize == "mean":
        mean = float(length.mean())
        values = length / mean if mean > 0 else np.zeros_like(length)
    else:
        lo_v, hi_v = float(length.min()), float(length.max())
        values = (length - lo_v) / (hi_v - lo_v) if hi_v > lo_v else np.zeros_like(length)
    return LocalEnergyMap(x=x, y=y, values=values, length=length, radius=r, normalize=normalize)
