"""The scale of a foam photograph from the image itself: bubble diameter and film width (px).

Every pixel-scale parameter of the segmentation (top-hat size, background scale,
area floors, the working resolution) is derived from these two numbers, so the
reconstruction does not depend on the camera's magnification.

Method (measured against the alternatives on the development frames resized x0.5
to x4 and on rendered foams of 12 to 250 px bubbles):

* The image (films dark) is reduced by block means to at most 1024 px a side and
  normalised by its local mean and standard deviation over a window of about two
  bubbles (box filters, linear time). Films are the pixels half a local standard
  deviation below the local mean: this decision depends on the neighbourhood only,
  not on what else is in the frame (walls, liquid, a dark band).
* Each connected region between films that does not touch the image border gets
  the maximum of its distance transform: twice it is the diameter of the largest
  disc inside the region. The median over regions, weighted by the inscribed disc's
  area (the slivers between doubled film images are many but small), times
  :data:`EQUIVALENT_PER_INSCRIBED` is the bubble diameter: the constant turns the
  inscribed diameter inside the films' dark band into the equivalent-circle diameter
  ``sqrt(4 A / pi)`` of polygonal bubbles (calibrated on rendered Voronoi foams with
  films of 1-6 px, blur 0.8 px: within 8% from 12 to 250 px). The first window is half
  the shorter side; it is then set to three inscribed diameters (a window smaller than
  a bubble sees only noise inside it) and the estimate repeated once. Where the reduction
  leaves the inscribed discs under :data:`COARSE_INSCRIBED` px across (small bubbles in a
  large frame) their diameters take only a few values (2, 2.8, 4 px) and the median jumps
  between them: a 2048^2 render of 31.0 px bubbles (read 31.0 px) mirrored to 8192^2 and
  reduced x8 read 42.6 px. The estimate is then repeated on a central crop of at most
  :data:`MAX_SIDE` px reduced less (x2 there): 31.9 px.
* Two film widths come from a central full-resolution crop of at least 512 px or four bubble diameters. The
  segmentation's film scale (:attr:`Scale.film_width`, from which the pipeline's pixel-scale parameters follow) is
  the area of the film mask per pixel of its skeleton (:func:`skimage.morphology.skeletonize`), minus one pixel
  (the mask's widening by the blur). Measured: rendered films of 1, 2, 3, 4, 5, 6 px (blur 0.8 px) read 1.3-1.6,
  2.1-2.3, 2.7-2.8, 3.3-3.4, 3.9-4.1, 4.5-4.8 px. It is no calibrated width: it holds to about 35% across
  magnifications (the same foam rendered at x1, x2, x4, film width and blur scaled, the noise not, reads 2.06,
  2.22, 1.33 px per x1 pixel for 1 px films, 2.35, 2.79, 2.39 for 2 px and 2.87, 3.31, 3.07 for 3 px; the
  development foam's first frame resized by :func:`scipy.ndimage.zoom`, order 1, 1.41, 2.71, 3.22) and the counts
  tolerate that: the development foam's dry-foam crop (frame 1, the film scale 1.29, 2.04, 2.17 px per x1 pixel at
  x1, x2, x4) gives the same bubbles with the scale set to 1 to 4 px per x1 pixel at x0.5, x1 and x2 (274, 276,
  273), and at x4 the same from 1.5 to 3 px (279), 278 at 4 px, while 1 px refuses it as wet (the liquid farther
  than :func:`~analysis.reconstruction.cells.off_film_distance` from every film 0.98% of the cells, 0.30% at the
  scale estimated): that check is what the scale moves most. The half-depth width below (to 10% across
  magnifications) was tried as the film scale: the crop's counts at x0.5-x4 on frames 1-3 the same but one (273 ->
  272), the development test region's the same but its ninth frame's (454 -> 456, two bubbles of the foam's lower
  edge), but 10 of the reconstruction's tests failed (among them: of the development frame's junctions checked by
  eye 0.978 found within 1.5 px, under 0.98; its band beyond the right-hand wall in the mesh; a wine frame and a
  crop of one no longer refused as wet; vertex errors of 6 px films 0.51-0.54 px, over 0.5): the pipeline's
  constants were set at x1 with the mask's width, which reads 1.41 px on the development frame where the
  half-depth width is 2.47, and 2.87 on 3 px rendered films where it is 3.21. Its 0.8 times passes the renders'
  tests and still fails four, the development frame's two and wine frames' refusals (1.97 px on the development
  frame). Read on the crop of the width reported at the working resolution instead (block means of
  :func:`~analysis.reconstruction.levels.working_factor`, times it, for bubbles over 48 px; the rest as now) it
  holds to 4% on the renders (x1, x2, x4: 2.06, 2.02, 2.03 px per x1 pixel for 1 px films, 2.87, 2.89, 2.90 for 3
  px, 4.81, 4.83, 4.75 for 6 px) and reads the development frame 1.41, 2.39, 2.62 (the zoom's interpolation blurs
  its faint films, whose mask widens more than their half-depth width); the reconstruction's tests pass and the
  development test-region counts are the same, but the crop's count of frame 2 at x2 is 273 -> 272: a bubble on
  the crop's lower edge that it keeps only at the old scale's value (2.04 px per x1 pixel, 272 at 12 other values
  from 1.5 to 3.0). So the mask's width at full resolution is kept. The film width reported
  (:attr:`Scale.film_fwhm`, the quality report's ``film_width_px``) is the films' full width at half depth, read
  from profiles across them (:mod:`analysis.reconstruction.filmwidth`): within 10% of the construction's on
  renders from x0.5 to x4 and the same with empty margins in the frame. Where the central crop holds few of the
  bubbles the diameter estimate finds (empty strips crossing the centre of a mirrored frame with margins, whose
  noise the film mask reads as 1 px films: 3 px films read 1.0 px), the crop that holds the most is used
  (:func:`foam_crop`): 2.65 and 2.74 px for renders that read 2.59 and 2.70 px unmirrored.
* Isolated dark specks (under :data:`MIN_FILM_PIXELS`) are not film: with 1 px films the
  local deviation is mostly noise and the specks stood in the bubbles' inscribed discs.

The autocorrelation of the normalised image was tried first: its first peak follows the
bubble spacing on monodisperse foams, but on polydisperse cells (the epithelium of
``forsys-skeletons``) it has no peak, whereas the distance-transform median holds.

Cost (one core, 2048^2 frame of 5000 bubbles, reduced to 1024^2): 0.075 CPU s at load 14 (0.15 s
before the passes below were fused), against 0.50 s for the same estimate with scipy.ndimage
(``uniform_filter`` for the local mean and deviation, ``distance_transform_edt``, ``maximum`` per label:
0.04 + 0.09 + 0.03 s per pass, two passes, plus numpy block means 0.04 s). Here the film mask is one
numba pass of running box sums, its specks go in one pass over its runs of pixels
(:func:`analysis.reconstruction.components.drop_specks`), and each region's inscribed disc comes from
one pass that labels the regions by runs while it builds the distance transform row by row
(:func:`analysis.reconstruction.components.region_reach`: the values of
:func:`analysis.reconstruction.imfilters.distance_transform`, no label image). The reduced image and
the crop are at most ~1 M px each, so the cost stays bounded for larger frames. Choosing the crop adds
0.02 CPU s at 2048^2 (a film mask, scipy's labelling and the bubble pixels per cell of the reduced image:
0.085 -> 0.109 s, medians of 5, one core). The films' profiles add 0.01 CPU s (an estimate of the bench's 2048^2
frame 0.104 -> 0.099 s with them at 40 000 and at 4000 + 20 000 profiles); where the scale is given the crop, its film
mask and the profiles are still made for the width reported (0.041 s), unless that is given too (``film_fwhm``). A
sequence estimates all three once, on its first frame (:func:`analysis.reconstruction.track.sequence_options`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage
from skimage.morphology import skeletonize

from analysis.reconstruction.components import drop_specks, region_reach
from analysis.reconstruction.filmwidth import half_depth_width

#: Median equivalent-circle diameter of polygonal bubbles per median inscribed diameter
#: measured inside the films' dark band (rendered Voronoi foams, 12-250 px bubbles).
EQUIVALENT_PER_INSCRIBED = 1.33

#: Smallest bubble diameter (px) read from an image; smaller estimates are noise (the regions between
#: the dark pixels of a salt-and-pepper image read as 5 px bubbles). The reconstruction holds from 12 px.
MIN_BUBBLE_DIAMETER = 8.0

#: Longest side (px) of the reduced image on which the bubble diameter is measured.
MAX_SIDE = 1024

#: Under this many reduced px the inscribed diameters are too coarse (twice the square roots of whole
#: numbers: 2, 2.8, 4, 4.5, ...): the estimate is made again on a central crop reduced less, with about
#: :data:`FINE_INSCRIBED` reduced px across the inscribed discs.
COARSE_INSCRIBED = 8.0

#: Inscribed diameter (reduced px) the finer reduction aims for.
FINE_INSCRIBED = 12.0


class ScaleError(ValueError):
    """No bubble scale can be read from the image (no closed regions between films)."""


@dataclass(frozen=True)
class Scale:
    """The pixel scale of one frame.

    Attributes
    ----------
    bubble_diameter : float
        Median equivalent-circle bubble diameter (px).
    film_width : float
        The segmentation's film scale (px): the film mask's area per pixel of its skeleton, minus one
        (:func:`film_width_of`), or the ``film_width`` given. The pipeline's pixel-scale parameters follow
        from it; it is not a calibrated width (it depends on the magnification and the noise).
    source : str
        ``"image"`` (both estimated), ``"given"`` (both given) or ``"mixed"``.
    film_fwhm : float
        The films' width (px) as reported: the median full width at half depth of their profiles across
        them (:func:`analysis.reconstruction.filmwidth.half_depth_width`), the blur and the pixel
        included; measured from the image also where ``film_width`` is given. NaN where no film profile
        could be read.
    """

    bubble_diameter: float
    film_width: float
    source: str = "image"
    film_fwhm: float = float("nan")


@njit(cache=True)
def _block_mean(a: np.ndarray, f: int) -> np.ndarray:  # pragma: no cover - numba
    """Block means, each block's sum in float64 taken row by row (one row of block sums at a time)."""
    r, c = a.shape[0] // f, a.shape[1] // f
    out = np.empty((r, c), np.float32)
    acc = np.empty(c)
    inv = f * f
    for bi in range(r):
        acc[:] = 0.0
        for i in range(bi * f, bi * f + f):
            row = a[i]
            for bj in range(c):
                s = acc[bj]
                for j in range(bj * f, bj * f + f):
                    s += row[j]
                acc[bj] = s
        for bj in range(c):
            out[bi, bj] = acc[bj] / inv
    return out


def block_mean(a: np.ndarray, f: int) -> np.ndarray:
    """Mean over ``f`` x ``f`` blocks as float32 (ragged last rows/columns are left out); ``f = 1`` copies nothing."""
    if f <= 1:
        return np.asarray(a, dtype=np.float32)
    return _block_mean(np.ascontiguousarray(a), int(f))


@njit(cache=True)
def _reflect(i: int, n: int) -> int:  # pragma: no cover - numba
    """Index ``i`` mirrored into ``0..n-1`` (d c b a | a b c d, as ``mode="reflect"`` of scipy.ndimage)."""
    while i < 0 or i >= n:
        i = -i - 1 if i < 0 else 2 * n - i - 1
    return i


@njit(cache=True)
def _dark_mask(g: np.ndarray, size: int, z: float) -> np.ndarray:  # pragma: no cover - numba
    """``(g - mean) / std < z`` with the mean and standard deviation over a ``size`` x ``size`` box
    (mirrored borders): running sums down the columns, then along each row, in float64."""
    rows, cols = g.shape
    h = size // 2
    s1 = np.zeros(cols)
    s2 = np.zeros(cols)
    for i in range(-h, h + 1):
        ri = _reflect(i, rows)
        for c in range(cols):
            v = np.float64(g[ri, c])
            s1[c] += v
            s2[c] += v * v
    out = np.empty((rows, cols), np.bool_)
    inv = 1.0 / (size * size)
    for r in range(rows):
        if r > 0:
            ra, rb = _reflect(r + h, rows), _reflect(r - h - 1, rows)
            for c in range(cols):
                va, vb = np.float64(g[ra, c]), np.float64(g[rb, c])
                s1[c] += va - vb
                s2[c] += va * va - vb * vb
        a1 = 0.0
        a2 = 0.0
        for j in range(-h, h + 1):
            cj = _reflect(j, cols)
            a1 += s1[cj]
            a2 += s2[cj]
        for c in range(cols):
            if c > 0:
                ca, cb = _reflect(c + h, cols), _reflect(c - h - 1, cols)
                a1 += s1[ca] - s1[cb]
                a2 += s2[ca] - s2[cb]
            m = a1 * inv
            sd = np.sqrt(max(a2 * inv - m * m, 1e-10))
            out[r, c] = (g[r, c] - m) < z * sd
    return out


#: Dark specks of fewer pixels than this (8-connected) are noise, not film: the films form a network.
MIN_FILM_PIXELS = 10


def _box(window: float) -> int:
    """The odd box size (px, at least 3) of the film mask for a ``window`` px window."""
    return max(3, int(round(window)) | 1)


def _film_mask(g: np.ndarray, window: float) -> np.ndarray:
    """Pixels half a local standard deviation darker than the local mean over a ``window`` px box
    (films, films dark; reflecting borders), without the isolated specks of noise.

    Where the films are thin (1 px) the local deviation is mostly noise, and a third of the
    pixels inside a bubble pass the test; those specks would stand in the bubbles' inscribed
    discs (1 px films on 34 px bubbles read as 17 px bubbles). The films are one connected
    network, the specks are not: components of fewer than :data:`MIN_FILM_PIXELS` pixels go.
    """
    return drop_specks(_dark_mask(np.ascontiguousarray(g, dtype=np.float32), _box(window), -0.5), MIN_FILM_PIXELS)


def inscribed_diameter(g: np.ndarray, window: float) -> tuple[float, np.ndarray]:
    """Median inscribed-disc diameter (px) of the regions between films of ``g`` (films dark), NaN if none, and
    the film mask it was read on (:func:`_film_mask` of ``g`` over ``window`` px)."""
    film = _film_mask(g, window)
    reach, edge = region_reach(~film)  # the inscribed discs' radii, the regions cut by the border
    d = np.sort(2.0 * reach[~edge].astype(float))
    d = d[d >= 3.0]
    if d.size < 3:
        return float("nan"), film
    # weighted by the inscribed disc's area: the slivers between doubled film images are many but small
    cw = np.cumsum(d * d)
    return float(d[np.searchsorted(cw, 0.5 * cw[-1])]), film


def _refined_window(d: float) -> float:
    """The window (px) of the refined estimate: three times a first inscribed diameter ``d`` (px), at least 6 px."""
    return max(3.0 * d, 6.0)


def _refined(g: np.ndarray, d: float) -> tuple[float, np.ndarray | None]:
    """The median inscribed diameter (px) of ``g`` read again with the window at three times a first estimate
    ``d`` (px, :func:`_refined_window`): the local decision's window about the bubbles' own size; and the film
    mask read on. NaN and None for a NaN ``d``."""
    return inscribed_diameter(g, _refined_window(d)) if np.isfinite(d) else (d, None)


def film_width_of(g: np.ndarray, bubble_diameter: float, profiles: bool = True) -> tuple[float, float]:
    """The segmentation's film scale and the films' full width at half depth (px) of ``g`` (films dark),
    given the bubble diameter (px); the width NaN without ``profiles``."""
    film = _film_mask(g, max(2.0 * bubble_diameter, 6.0))
    sk = skeletonize(film)
    if not sk.any():
        return 1.0, float("nan")
    # film area per length of its centre line (sub-pixel; the distance transform on the skeleton took
    # only the values 1, 1.83, 3, ... and read the development foam's films as 1 px at x1, 4.7 px at x2)
    per = float(film.sum() / sk.sum())
    return max(1.0, per - 1.0), half_depth_width(g, sk, per, bubble_diameter) if profiles else float("nan")


#: The central crop measures the film width unless the bubbles found cover less than this share of the
#: most any crop of its size holds (then the crop that holds the most, nearest the centre, does).
#: Measured: the nine development frames (x0.5-x4, whole and test region) 0.60-0.79, their films being
#: leaky enough that a bubble region often runs on to the edge; rendered foams 0.98-0.995; the same
#: renders mirrored with empty strips 160-240 px wide 0.19-0.35 (their widths read 1.0 px for 3 px),
#: with strips of 60 px 0.70-0.74 (read 6-38% low, and still do).
CENTRAL_COVER = 0.45


#: Side of the crop (bubble diameters) at least on which the width reported is read (the films' full width at
#: half depth): the development frame's films read 2.80, 2.57, 2.47 px on central crops 128, 256, 512 px wide,
#: and the same at x4 (2.82, 2.56, 2.44 per x1 px), whose 512 px crop (4 diameters) read 2.82 where x1 read 2.47.
WIDTH_CROP = 16.0

#: Largest side (px) of that crop: the mask and skeleton of a whole 2048^2 frame of 135 px bubbles cost 0.11 CPU s
#: (the scale 0.068 -> 0.180 s), of 1024^2 a quarter; the development frame at x4 reads 2.56 per x1 px on it.
WIDTH_CROP_MAX = 1024


def foam_crop(
    small: np.ndarray,
    f: int,
    shape: tuple[int, int],
    sides: tuple[int, ...],
    inscribed: float,
    film: np.ndarray | None = None,
) -> list[tuple[int, int]]:
    """Top-left corners (px of the full image of ``shape``) of the crops for the film width, one ``side`` x
    ``side`` crop for each of ``sides``.

    ``small`` is the image reduced ``f`` times and ``inscribed`` the median inscribed diameter there (px):
    the bubbles are its closed regions between films (not cut by its edge) of 8 px or more (the diameter
    estimate counts those whose inscribed disc is 3 px across or more). The central crop is kept where it holds at least
    :data:`CENTRAL_COVER` of the bubble pixels of the best crop of its size (a foam filling the frame):
    a frame with empty margins, mirrored, has empty strips through its centre, whose noise the film mask
    takes for films of a pixel (3 px films read 1.0 px). ``film`` is the film mask of ``small`` over
    ``max(3 inscribed, 6)`` px (:func:`_film_mask`) where the caller has it (the diameter estimate's last);
    the bubbles' map is made once for all the sides.
    """
    if inscribed >= 2.0 * COARSE_INSCRIBED:  # halved again, the bubbles' map costs a quarter
        small, f, inscribed, film = block_mean(small, 2), 2 * f, inscribed / 2.0, None
    bubble_px = None
    out = []
    for side in sides:
        centre = ((shape[0] - side) // 2, (shape[1] - side) // 2)
        cs = side // f
        if cs < 1 or min(small.shape) <= cs:
            out.append(centre)
            continue
        if bubble_px is None:
            lab, n = ndimage.label(~(_film_mask(small, max(3.0 * inscribed, 6.0)) if film is None else film))
            # regions of 8 px or more (an inscribed disc of 3 px), not cut by the edge
            bubble = np.bincount(lab.ravel(), minlength=n + 1) >= 8
            bubble[0] = False
            bubble[np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))] = False
            bubble_px = bubble[lab]
        out.append(_best_crop(bubble_px, f, shape, side, centre))
    return out


def _best_crop(
    bubble_px: np.ndarray, f: int, shape: tuple[int, int], side: int, centre: tuple[int, int]
) -> tuple[int, int]:
    """The corner (px of the full image) of the ``side`` px crop for the film width: ``centre`` (the central
    crop's) unless it holds under :data:`CENTRAL_COVER` of the bubble pixels (``bubble_px``, of the image
    reduced ``f`` times) of the best crop, else the best crop nearest the centre."""
    cs = side // f
    # bubble pixels per cell of an eighth of the crop's side; the crops' counts from their running sums
    step = max(1, cs // 8)
    k = cs // step
    nr, nc = bubble_px.shape[0] // step, bubble_px.shape[1] // step
    cells = bubble_px[: nr * step, : nc * step].reshape(nr, step, nc, step).sum(axis=(1, 3))
    cover = np.zeros((nr + 1, nc + 1))
    cover[1:, 1:] = cells.cumsum(axis=0).cumsum(axis=1)
    held = cover[k:, k:] - cover[:-k, k:] - cover[k:, :-k] + cover[:-k, :-k]
    best = float(held.max())
    rc = min(int(round(centre[0] / f / step)), held.shape[0] - 1)
    cc = min(int(round(centre[1] / f / step)), held.shape[1] - 1)
    if best <= 0 or float(held[rc, cc]) >= CENTRAL_COVER * best:
        return centre
    top = np.argwhere(held >= best)
    i, j = top[np.argmin(np.hypot(top[:, 0] - rc, top[:, 1] - cc))]
    return min(int(i) * step * f, shape[0] - side), min(int(j) * step * f, shape[1] - side)


def estimate_scale(
    g: np.ndarray,
    *,
    bubble_diameter: float | None = None,
    film_width: float | None = None,
    mask: np.ndarray | None = None,
    film_fwhm: float | None = None,
) -> Scale:
    """Bubble diameter and film width (px) of a foam image ``g`` with dark films.

    Parameters
    ----------
    g : (rows, cols) array
        Grey image, films dark (invert bright-film images first).
    bubble_diameter, film_width : float, optional
        Known values (px); each one given is used as is, the other is estimated.
    mask : (rows, cols) bool, optional
        The region of interest: the estimate uses its bounding box.
    film_fwhm : float, optional
        The films' width reported (px, :attr:`Scale.film_fwhm`) where it is known, e.g. a sequence's first
        frame's: used as is, not measured. With ``bubble_diameter`` and ``film_width`` also given nothing is
        read from the image.

    Raises
    ------
    ScaleError
        When no closed region between films is found (an empty, uniform or foam-free image), or the
        regions found are under :data:`MIN_BUBBLE_DIAMETER` across.
    """
    for name, v in (("bubble_diameter", bubble_diameter), ("film_width", film_width), ("film_fwhm", film_fwhm)):
        if v is not None and not (np.isfinite(v) and v > 0):
            raise ScaleError(f"{name} must be a positive number of pixels, got {v!r}")
    if bubble_diameter is None and film_width is None:
        src = "image"
    else:
        src = "given" if bubble_diameter is not None and film_width is not None else "mixed"
    if film_width is not None and film_fwhm is not None and bubble_diameter is not None:
        return Scale(float(bubble_diameter), float(film_width), src, float(film_fwhm))
    g = np.asarray(g, dtype=np.float32)
    if mask is not None and mask.any() and not mask.all():
        rr, cc = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
        g = g[rr[0] : rr[-1] + 1, cc[0] : cc[-1] + 1]
    d = float(bubble_diameter) if bubble_diameter is not None else float("nan")
    f = max(1, int(np.ceil(max(g.shape) / MAX_SIDE)))
    small = None
    film = None  # the film mask of ``small`` the diameter was read on, and its box (px)
    box = 0
    if bubble_diameter is None:
        small = block_mean(g, f)
        window = min(small.shape) / 2.0
        din = inscribed_diameter(small, window)[0]
        while not np.isfinite(din) and window > 16.0:
            # a strong illumination gradient across a wide window leaves the dark side all "film":
            # narrower windows follow the light until closed regions appear
            window /= 2.0
            din = inscribed_diameter(small, window)[0]
        if not np.isfinite(din):
            raise ScaleError(f"no bubble scale in a {g.shape[1]}x{g.shape[0]} px image: no closed region between films")
        box = _box(_refined_window(din))
        din, film = _refined(small, din)
        if not np.isfinite(din):
            raise ScaleError(f"no bubble scale in a {g.shape[1]}x{g.shape[0]} px image: no closed region between films")
        fc = f
        while din < COARSE_INSCRIBED and fc > 1:
            # bubbles of a few reduced px: the discs' diameters take a few values and their median jumps
            # (8192^2 of 31 px bubbles reduced x8: 2 or 4 px across, read as 42.6 px bubbles); a central
            # crop reduced less, again to at most MAX_SIDE px a side, has them about FINE_INSCRIBED across
            f2 = max(1, min(fc - 1, int(fc * din / FINE_INSCRIBED)))
            side = MAX_SIDE * f2
            r0, c0 = max(0, (g.shape[0] - side) // 2), max(0, (g.shape[1] - side) // 2)
            sub = block_mean(g[r0 : r0 + side, c0 : c0 + side], f2)
            d2 = _refined(sub, _refined(sub, din * fc / f2)[0])[0]
            if not np.isfinite(d2):
                break  # the crop holds no closed region between films: the coarse estimate stands
            din, fc = d2, f2
        d = EQUIVALENT_PER_INSCRIBED * din * fc
        if d < MIN_BUBBLE_DIAMETER:
            raise ScaleError(
                f"no bubble scale in a {g.shape[1]}x{g.shape[0]} px image: the regions between dark pixels are "
                f"{d:.1f} px across, under the {MIN_BUBBLE_DIAMETER:g} px of the smallest bubbles read (noise?)"
            )
    if film_width is not None and film_fwhm is not None:
        return Scale(float(d), float(film_width), src, float(film_fwhm))
    c = int(min(g.shape[0], g.shape[1], max(512, 4 * d)))
    if small is None:
        small = block_mean(g, f)
    # the width reported on a crop of WIDTH_CROP bubble diameters at least, so on the same share of the foam at
    # any magnification (the films of a frame differ from place to place)
    cw = c if film_fwhm is not None else int(min(g.shape[0], g.shape[1], max(c, min(WIDTH_CROP * d, WIDTH_CROP_MAX))))
    inscribed = d / EQUIVALENT_PER_INSCRIBED / f
    # the diameter estimate's film mask, where the crops' choice reads the same box (the bench's 2048^2 frame: 35 px)
    film = film if box == _box(max(3.0 * inscribed, 6.0)) else None
    corners = foam_crop(small, f, g.shape, (c, cw) if cw > c else (c,), inscribed, film)
    del film
    r0, c0 = corners[0]
    w, fwhm = film_width_of(g[r0 : r0 + c, c0 : c0 + c], d, cw == c and film_fwhm is None)
    if cw > c:
        r1, c1 = corners[1]
        fwhm = film_width_of(g[r1 : r1 + cw, c1 : c1 + cw], d)[1]
    if film_width is not None:
        w = film_width
    if film_fwhm is not None:
        fwhm = film_fwhm
    return Scale(float(d), float(w), src, float(fwhm))
