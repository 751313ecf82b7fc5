"""Synthetic foam photographs rendered from known meshes, for validating the reconstruction.

A mesh in pixel units (x = column, y = row of the pixel centre) is drawn as
dark (or bright) films of a given width on a bright background, blurred,
multiplied by an illumination gradient and given Gaussian noise. Because the
foam is known exactly, bubbles, vertices, arc heights and T1s found in the
rendered frames can be compared with the truth.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypedDict, Unpack

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

import foammesh as fm
from solvers.dynamics.relax import relax


def _film_samples(mesh: fm.FoamMesh, spacing: float) -> np.ndarray:
    """Points along every live film, at most ``spacing`` px apart, as an ``(n, 2)`` array."""
    ends = mesh.film_ends()
    fids = mesh.film_ids()
    arc = mesh.film_lengths()[fids]
    out = []
    npts = np.maximum(2, np.ceil(arc / spacing).astype(int) + 1)
    for f, n in zip(fids, npts, strict=True):
        a, b = ends[f]
        out.append(fm.arcs.sample_arc(mesh.xy[a], mesh.xy[b], mesh.height[f], int(n)))
    return np.concatenate(out)


class RenderOptions(TypedDict, total=False):
    """Keyword options of :func:`render_foam` other than the seed (see there)."""

    film_width: float
    blur: float
    noise: float
    gradient: float
    contrast: float
    films: str
    second_image: tuple[float, float] | None
    second_depth: float


def render_foam(
    mesh: fm.FoamMesh,
    shape: tuple[int, int],
    *,
    film_width: float = 3.0,
    blur: float = 0.8,
    noise: float = 0.03,
    gradient: float = 0.3,
    contrast: float = 0.7,
    films: str = "dark",
    second_image: tuple[float, float] | None = None,
    second_depth: float = 0.6,
    seed: int | None = 0,
) -> np.ndarray:
    """Render ``mesh`` (pixel units, x = column, y = row) as a grey photograph in [0, 1].

    Parameters
    ----------
    mesh : FoamMesh
        The foam, in pixels; the pixel ``[row, col]`` has its centre at ``(x, y) = (col, row)``.
    shape : (rows, cols)
        Image size.
    film_width : float
        Full width of a film (px), drawn as an anti-aliased band around the exact arc.
    blur : float
        Standard deviation (px) of the Gaussian optical blur.
    noise : float
        Standard deviation of additive Gaussian noise (fraction of full scale).
    gradient : float
        Illumination falls linearly by this fraction from the left edge to the right edge
        and by half of it from top to bottom.
    contrast : float
        Darkening of a film relative to the bubble interior (0..1).
    films : {"dark", "bright"}
        Dark films on a bright background (transmission) or the inverse.
    second_image : (dx, dy), optional
        Draw every film twice, the second image shifted by ``(dx, dy)`` px (x = column, y = row),
        as a foam between two glass plates shows it: the films meet the two plates in Plateau
        borders along each plate, which a camera not quite normal to the plates sees apart by a
        fixed parallax shift (a few px). Films parallel to the shift overlap their own second
        image; the others show two dark lines with a bright gap between them.
    second_depth : float
        Depth of the second image relative to the first (0..1; the far plate's borders are out of
        focus and fainter). The two images absorb independently: the transmitted light is the
        product of the two images' transmissions.
    seed : int or None
        Seed of the noise.
    """
    rows, cols = int(shape[0]), int(shape[1])
    pts = _film_samples(mesh, spacing=0.25)
    cover = _film_cover(pts, rows, cols, film_width)
    if second_image is not None:
        shift = np.asarray(second_image, dtype=float)
        if shift.shape != (2,) or not np.isfinite(shift).all() or not 0.0 <= second_depth <= 1.0:
            raise ValueError(
                f"second_image must be a finite (dx, dy) and second_depth in [0, 1], got "
                f"{second_image!r}, {second_depth!r}"
            )
        second = _film_cover(pts + shift, rows, cols, film_width)
        # the transmissions multiply: 1 - c cover = (1 - c cover1) (1 - c depth cover2) before the blur
        cover = cover + second_depth * second * (1.0 - contrast * cover)
    if blur > 0:
        cover = ndimage.gaussian_filter(cover, blur)
    img = 1.0 - contrast * cover if films == "dark" else 0.15 + contrast * cover
    yy, xx = np.mgrid[0:rows, 0:cols]
    img = img * (1.0 - gradient * xx / max(cols - 1, 1) - 0.5 * gradient * yy / max(rows - 1, 1))
    rng = np.random.default_rng(seed)
    img = img + noise * rng.standard_normal(img.shape)
    return np.clip(img, 0.0, 1.0)


def _film_cover(pts: np.ndarray, rows: int, cols: int, film_width: float) -> np.ndarray:
    """Share (0..1) of each pixel covered by a band ``film_width`` px wide around the points ``pts``
    (x, y), anti-aliased over one pixel."""
    reach = film_width / 2.0 + 1.0
    near = np.zeros((rows, cols), dtype=bool)
    ij = np.round(pts[:, ::-1]).astype(int)
    ok = (ij[:, 0] >= 0) & (ij[:, 0] < rows) & (ij[:, 1] >= 0) & (ij[:, 1] < cols)
    near[ij[ok, 0], ij[ok, 1]] = True
    near = ndimage.distance_transform_edt(~near) <= reach + 1.0
    r, c = np.nonzero(near)
    d, _ = cKDTree(pts).query(np.column_stack([c, r]).astype(float), distance_upper_bound=reach + 1.0)
    cover = np.zeros((rows, cols))
    cover[r, c] = np.clip(film_width / 2.0 + 0.5 - np.where(np.isfinite(d), d, 1e9), 0.0, 1.0)
    return cover


def pixel_foam(n_bubbles: int, *, bubble_diameter: float, margin: float, seed: int) -> tuple[fm.FoamMesh, int]:
    """A Voronoi foam in pixel units shifted by ``margin`` px, and the square image size holding it."""
    # The seeds' numbering: the renders' random choices (T1 films, areas) go by id, and the seeds' order keeps
    # every seed's render the one the reconstruction's figures were measured on.
    mesh = fm.voronoi_foam(n_bubbles, seed=seed, bubble_diameter=bubble_diameter, lloyd=2, boundary="pinned",
                           numbering="seeds")  # fmt: skip
    mesh.xy += margin
    size = int(np.ceil(mesh.xy[mesh.v_halfedge >= 0].max() + margin))
    return mesh, size


def relaxed_foam(
    n_bubbles: int,
    *,
    areas: str | float = "bidisperse",
    boundary: str = "pinned",
    seed: int = 0,
    progress: bool = False,
) -> fm.FoamMesh:
    """A Voronoi foam of unit mean bubble diameter relaxed to equilibrium at prescribed areas.

    The films of the result are the circular arcs of Laplace's law for the bubbles'
    pressures and meet at 120 degrees (:func:`solvers.dynamics.relax.relax` at fixed areas,
    T1s allowed), so a photograph rendered from it shows a physical foam, curved films
    included. Scale it to pixels with :func:`to_pixels`.

    Parameters
    ----------
    n_bubbles : int
        Number of bubbles.
    areas : "bidisperse" or float
        ``"bidisperse"``: half the bubbles, chosen at random, ten times the area of the
        other half; a float ``s``: areas proportional to ``exp(s z)``, ``z`` standard normal.
        The total area of the Voronoi foam is kept.
    boundary : {"pinned", "free"}
        Bubbles in a square box (wall vertices pinned) or a free cluster.
    seed : int
        Seed of the Voronoi points and of the areas.
    progress : bool
        Show the relaxation's progress bar.
    """
    # The seeds' numbering: the areas are drawn by id (as for pixel_foam's renders).
    mesh = fm.voronoi_foam(n_bubbles, seed=seed, bubble_diameter=1.0, lloyd=2, boundary=boundary, numbering="seeds")
    bub = mesh.bubble_ids()
    a = mesh.bubble_areas()[bub]
    rng = np.random.default_rng(seed)
    if areas == "bidisperse":
        w = np.ones(bub.size)
        w[rng.permutation(bub.size)[: bub.size // 2]] = 10.0
    elif isinstance(areas, (int, float)):
        w = np.exp(float(areas) * rng.standard_normal(bub.size))
    else:
        raise ValueError(f"areas must be 'bidisperse' or a float spread, got {areas!r}")
    target = np.full(mesh.n_bubble_slots, np.nan)
    target[bub] = w * a.sum() / w.sum()
    rep = relax(mesh, areas=target, progress=progress)
    if not rep.converged:
        raise RuntimeError(f"relaxation of the {n_bubbles}-bubble foam (seed {seed}) did not converge")
    return mesh


def to_pixels(mesh: fm.FoamMesh, bubble_diameter: float, margin: float) -> tuple[fm.FoamMesh, int]:
    """A copy of ``mesh`` scaled by ``bubble_diameter`` (px per mesh unit) with ``margin`` px around it.

    Scaling keeps an equilibrium an equilibrium (angles and the arcs' shapes are unchanged).
    The margin is measured from the films themselves, arcs included (an outer film of a free
    cluster bulges beyond its vertices by up to a third of a bubble). Returns the mesh and the
    side (px) of the square image that holds it.
    """
    m = mesh.copy()
    m.xy *= bubble_diameter
    m.height *= bubble_diameter
    pts = _film_samples(m, spacing=0.25)
    m.xy += margin - pts.min(axis=0)
    return m, int(np.ceil((pts.max(axis=0) - pts.min(axis=0)).max() + 2.0 * margin))


def curve_films(mesh: fm.FoamMesh, fraction: float, seed: int) -> None:
    """Give every interior film a random arc height of up to ``fraction`` of its chord (in place)."""
    rng = np.random.default_rng(seed)
    fids = mesh.film_ids()
    ends = mesh.film_ends()[fids]
    c = np.hypot(*(mesh.xy[ends[:, 1]] - mesh.xy[ends[:, 0]]).T)
    inner = ~mesh.exterior[mesh.he_bubble.reshape(-1, 2)[fids]].any(axis=1)
    mesh.height[fids] = np.where(inner, rng.uniform(-fraction, fraction, fids.size) * c, 0.0)


@dataclass
class ScriptedT1s:
    """Frames of a foam in which known T1s happen at known frames.

    Attributes
    ----------
    meshes : list of FoamMesh
        The true foam of every frame (pixel units).
    images : list of numpy.ndarray
        The rendered frames.
    events : list of (frame, lost pair, gained pair, position)
        The scripted T1s: the first frame showing the new topology, the two bubbles
        that lose contact, the two that gain it (true bubble ids), the film midpoint.
    """

    meshes: list[fm.FoamMesh]
    images: list[np.ndarray]
    events: list[tuple[int, tuple[int, int], tuple[int, int], np.ndarray]]


def scripted_t1s(
    n_bubbles: int = 80,
    *,
    n_frames: int = 8,
    t1_frames: tuple[int, ...] = (4,),
    per_frame: int = 3,
    bubble_diameter: float = 40.0,
    drift: float = 0.7,
    seed: int = 0,
    **render: Unpack[RenderOptions],
) -> ScriptedT1s:
    """A Voronoi foam drifting by ``drift`` px per frame with ``per_frame`` T1s at each of ``t1_frames``.

    The T1 films are interior films between 0.15 and 0.35 bubble diameters long (short, as
    before a real T1) whose four bubbles are interior and take part in no other scripted T1;
    each keeps its length (``mesh.t1(f, length)``), so the new film is visible (not a
    four-fold junction) and the bubbles' areas change little.
    """
    rng = np.random.default_rng(seed)
    mesh, size = pixel_foam(n_bubbles, bubble_diameter=bubble_diameter, margin=12.0, seed=seed)
    size += int(np.ceil(drift * n_frames))
    used: set[int] = set()
    meshes, images, events = [], [], []
    for k in range(n_frames):
        if k in t1_frames:
            fids = rng.permutation(mesh.film_ids())
            done = 0
            lengths = mesh.film_lengths()
            for f in fids:
                quad = mesh.he_bubble.reshape(-1, 2)[f]
                if done == per_frame or not 0.15 <= lengths[f] / bubble_diameter <= 0.35 or not mesh.can_t1(int(f)):
                    continue
                nxt = mesh.he_bubble[mesh.he_next[2 * f : 2 * f + 2] ^ 1]
                four = {int(b) for b in (*quad, *nxt)}
                if len(four) != 4 or any(mesh.exterior[b] for b in four) or four & used:
                    continue
                ev = mesh.t1(int(f), max(6.0, 0.6 * float(lengths[f])))
                used |= four
                a, b = sorted(ev.lost)
                c, d = sorted(ev.gained)
                events.append((k, (a, b), (c, d), np.asarray(ev.position)))
                done += 1
        m = mesh.copy()
        m.xy += drift * k
        meshes.append(m)
        images.append(render_foam(m, (size, size), seed=seed * 1000 + k, **render))
    return ScriptedT1s(meshes, images, events)
