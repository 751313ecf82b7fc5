"""Local decisions of the segmentation: which pixels are bubble interior, from their neighbourhood only.

A global threshold (Otsu's) depends on what else is in the frame: a crop of the
foam alone moves it from 0.52 to 0.90 on the development frames and loses most
bubbles. Here every decision is taken against levels measured within about one
bubble diameter of the pixel, so a crop gives the same interiors as the full frame
except within a bubble of the crop's edge:

* brightness: a pixel is interior where it is brighter than a quarter of the way from the
  local dark level to the local bright one (the maximum and minimum of the smoothed, background-corrected
  image over one bubble diameter); where the local range is within the image noise (no
  film nearby: liquid, an empty cell; at least 4% of the local brightness) every pixel passes, the region is one;
* thin films: the black top-hat at the film scale must stay below eight levels of the
  local pixel noise (measured per block of one bubble, :func:`noise_grid`), so faint films
  count as film whatever their contrast, in a crop as in the full frame;
* faint films: where the noise is high (a dimly lit corner: 1 px films, blurred, 4% noise) a
  film's top-hat falls under eight noise levels along stretches of it and neighbouring interiors
  join. A line detector on the top-hat takes its mean along short straight segments in eight
  directions: a pixel whose best segment mean reaches five noise levels and half the local film
  depth, and which lies on the segment's centre line (no smaller a mean one pixel to either side),
  is film. Noise alone averages to about two levels along any segment, and the faint second image
  of a doubled film (development frames) stays under half the local film depth, so only real films
  are closed: photographs rendered with 1 px films 105 -> 120 of 120 bubbles; the nine development
  frames give the same bubbles. It costs nothing measurable on the 2048^2 bench frame (0.040 CPU s
  for the decisions with and without it, one core, load ~9): only pixels whose own top-hat exceeds
  four noise levels and a quarter of the local film depth are tested (a film's flanks, beside a film
  far deeper than the noise, are not).

The levels live on coarse grids: the local maxima/minima are square filters on a grid of
block extremes (blocks of an eighth of the window), the noise one value per block of one
window; :func:`interior_masks` reads them per pixel (nearest block) in one pass, so no
full-size copy of a threshold is made. Profiled on a 2048^2 frame of 5000 bubbles, one core,
load 9-15: the former full-size version (numpy block reductions, per-block ``np.percentile``,
thresholds repeated to full size) took 0.39 CPU s (0.12 s of it the noise); these numba kernels
take 0.14 s (the noise quartiles, exact, by quickselect 0.08-0.09 s, the decisions 0.05 s); a radix
select on the floats' bytes instead of the quickselect, on Laplacian rows computed once per row of
blocks, takes the noise quartiles to 0.047 s (0.076 s, back to back, load 16).
scikit-image / scipy.ndimage have no per-block quantile, and their maximum/minimum filters at a
one-bubble window cost 0.2 s each at full size.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from analysis.reconstruction.imfilters import square_max, square_min


@njit(cache=True)
def _block_extremes(a: np.ndarray, b: int) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - numba
    """Maximum and minimum over ``b`` x ``b`` blocks (the ragged last blocks over the pixels they hold)."""
    rows, cols = a.shape
    nr, nc = -(-rows // b), -(-cols // b)
    hi = np.empty((nr, nc), a.dtype)
    lo = np.empty((nr, nc), a.dtype)
    rmax = np.empty(cols, a.dtype)
    rmin = np.empty(cols, a.dtype)
    for br in range(nr):
        r0 = br * b
        rmax[:] = a[r0]
        rmin[:] = a[r0]
        for r in range(r0 + 1, min(r0 + b, rows)):  # the block row's column extremes, row by row
            for c in range(cols):
                v = a[r, c]
                rmax[c] = max(rmax[c], v)
                rmin[c] = min(rmin[c], v)
        for bc in range(nc):
            h, lw = rmax[bc * b], rmin[bc * b]
            for c in range(bc * b + 1, min(bc * b + b, cols)):
                h, lw = max(h, rmax[c]), min(lw, rmin[c])
            hi[br, bc], lo[br, bc] = h, lw
    return hi, lo


def block_reduce(a: np.ndarray, b: int, fn: str) -> np.ndarray:
    """``fn`` ("max" or "min") over ``b`` x ``b`` blocks; the ragged last blocks reduce the pixels they hold."""
    if a.dtype == np.bool_:
        return block_reduce(a.view(np.uint8), b, fn).astype(bool)
    hi, lo = _block_extremes(np.ascontiguousarray(a), int(b))
    return hi if fn == "max" else lo


def extreme_grid(a: np.ndarray, window: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Local maximum and minimum of ``a`` over about ``window`` px, on a grid of blocks.

    Returns ``(hi, lo, b)``: pixel ``(r, c)`` has ``hi[r // b, c // b]`` and ``lo[r // b, c // b]``
    (blocks of ``b`` = an eighth of the window, square filters over ``window / b`` blocks).
    """
    b = max(1, int(window // 8))
    hi, lo = _block_extremes(np.ascontiguousarray(a), b)
    size = max(3, int(round(window / b)) | 1)
    return square_max(hi, size), square_min(lo, size), b


@njit(cache=True)
def _kth_bits(src, tmp, n, k, hist):  # pragma: no cover - numba
    """The ``k``-th smallest (0-based) of the bit patterns ``src[:n]`` of non-negative float32 values (their
    order as uint32 is that of the floats): a radix select on bytes, most significant first, each pass keeping
    the values of the byte that holds rank ``k`` (``src``, ``tmp`` are overwritten; no data-dependent
    branches as in a quickselect's partitions)."""
    res = np.uint32(0)
    m = n
    for shift in (24, 16, 8, 0):
        hist[:] = 0
        for i in range(m):
            hist[(src[i] >> shift) & 255] += 1
        acc = 0
        d = 0
        for d in range(256):
            if acc + hist[d] > k:
                break
            acc += hist[d]
        k -= acc
        res |= np.uint32(d) << shift
        if shift > 0:
            j = 0
            for i in range(m):
                if ((src[i] >> shift) & 255) == d:
                    tmp[j] = src[i]
                    j += 1
            m = j
            src, tmp = tmp, src
    return res


@njit(cache=True)
def _lap_quartile(a: np.ndarray, b: int, lag: int = 1, every: int = 1) -> np.ndarray:  # pragma: no cover - numba
    """25th percentile (linear interpolation) of ``|Immerkaer's Laplacian|`` in each ``b`` x ``b`` block.

    The Laplacian's taps are ``lag`` px apart (1: Immerkaer's 3 x 3 kernel). The Laplacian of the
    ``lag`` border pixels is that of the nearest pixel that has all its taps (only every ``every``-th row
    of blocks is computed, the output has those rows), ragged last blocks are
    filled by repeating the last row/column (as ``np.pad(mode="edge")`` before the blocks). The
    Laplacian is computed one row of blocks at a time, the two order statistics by :func:`_kth_bits`
    and one counting pass (exact: the values of :func:`numpy.percentile` on each block).
    """
    rows, cols = a.shape
    nr, nc = -(-rows // b), -(-cols // b)
    out = np.empty((-(-nr // every), nc), np.float32)
    s1 = np.empty(b * b, np.uint32)
    s2 = np.empty(b * b, np.uint32)
    blk = np.empty(b * b, np.uint32)
    hist = np.zeros(256, np.int64)
    pos = 0.25 * (b * b - 1)
    k = int(np.floor(pos))
    frac = np.float32(pos - k)
    two, four = np.float32(2.0), np.float32(4.0)
    width = nc * b
    cidx = np.empty(width, np.int64)
    for j in range(width):
        cidx[j] = min(max(min(j, cols - 1) - lag, 0), cols - 1 - 2 * lag)
    lap = np.empty(cols - 2 * lag, np.float32)
    band = np.empty((b, width), np.float32)
    bandbits = band.view(np.uint32)
    for ob in range(out.shape[0]):
        br = ob * every
        for ii in range(b):
            r = min(max(min(br * b + ii, rows - 1) - lag, 0), rows - 1 - 2 * lag)
            a0, a1, a2 = a[r], a[r + lag], a[r + 2 * lag]
            for c in range(cols - 2 * lag):
                s = a0[c] + a0[c + 2 * lag] + a2[c] + a2[c + 2 * lag]
                s = s - two * (a0[c + lag] + a2[c + lag] + a1[c] + a1[c + 2 * lag])
                lap[c] = abs(s + four * a1[c + lag])
            row = band[ii]
            for j in range(width):
                row[j] = lap[cidx[j]]
        for bc in range(nc):
            n = 0
            for ii in range(b):
                for j in range(bc * b, bc * b + b):
                    blk[n] = bandbits[ii, j]
                    n += 1
            s1[:n] = blk[:n]
            kb = _kth_bits(s1, s2, n, k, hist)
            v = np.array([kb], np.uint32).view(np.float32)[0]
            if frac > 0:
                le = 0
                gt = np.uint32(0xFFFFFFFF)
                for t in range(n):
                    x = blk[t]
                    if x <= kb:
                        le += 1
                    elif x < gt:
                        gt = x
                w = v if le >= k + 2 else np.array([gt], np.uint32).view(np.float32)[0]
                v = v + frac * (w - v)
            out[ob, bc] = v
    return out


#: Spacing (px) of the Laplacian's taps for the noise measured on the smoothed image itself
#: (:func:`noise_grid`). Immerkaer's estimate assumes noise uncorrelated from pixel to pixel; an
#: interpolated frame (resized up, as a higher-resolution camera would see the foam, or the doubled
#: image on which small bubbles get their markers) has noise correlated over the interpolation kernel,
#: and its 3 x 3 Laplacian nearly cancels it (white noise resized x2 by linear interpolation: 0.04 of
#: the true level; x4: 0). The smoothed image's own noise, taken with taps 2 px apart, reads white noise
#: smoothed by 1 px at 0.52 of its level (so the white-noise figure stands where the noise is white) and
#: noise resized x2 and smoothed at about 0.3-0.5. Measured on a polydisperse foam rendered at 20 px per
#: bubble with 1.2 px films: 374 / 671 / 1117 "bubbles" for 120 at x1 / x2 / x4 with the white-noise
#: figure alone, 120 / 120 / 120 with it (:data:`NOISE_CORRELATED`); taps 3 or 4 px apart read the films
#: too (x1: 104 bubbles with 4 px, x0.5 refused as liquid with 3 or 4 px).
NOISE_LAG = 2

#: Where the smoothed image's noise (taps :data:`NOISE_LAG` px apart; medians over the blocks) exceeds
#: this many times the white-noise figure, the frame's noise is correlated from pixel to pixel and the
#: larger of the two figures is used in each block; elsewhere the white-noise figure alone. Measured
#: ratios: frames rendered with white noise 0.69, the development frames 1.7 (8-bit camera frames),
#: the rendered frames resized x2 21 (x4 more); the limit is about the geometric mean of 1.7 and 21 / 2.
NOISE_CORRELATED = 4.0


def noise_grid(
    g: np.ndarray, window: float, smooth: float, smoothed: np.ndarray | None = None
) -> tuple[np.ndarray, int]:
    """Local standard deviation of the pixel noise of ``g`` after a Gaussian smoothing of ``smooth`` px.

    Immerkaer's Laplacian difference (zero on lines and edges that are straight over 3 px), whose
    smallest quarter of absolute values in each block of ``window`` px is a Gaussian's below
    0.3186 standard deviations; blocks are then combined by a maximum over three blocks, and the
    smoothing divides white noise by ``2 sqrt(pi) smooth``. Measured locally because the noise of a
    photograph is not uniform (saturated liquid is far smoother than the foam).

    Where ``smoothed`` (``g`` after the smoothing) is given, the noise of the smoothed image is also
    measured directly, with the Laplacian's taps :data:`NOISE_LAG` px apart; where it exceeds
    :data:`NOISE_CORRELATED` times the white-noise figure (medians over every fourth row of blocks: an interpolated
    frame, whose correlated noise the 3 x 3 Laplacian nearly cancels) the larger of the two is used.

    Returns ``(sigma, b)``: pixel ``(r, c)`` has noise ``sigma[r // b, c // b]`` (grey levels of ``g``).
    """
    a = np.ascontiguousarray(g, dtype=np.float32)
    if min(a.shape) < 3:
        raise ValueError(f"noise_grid needs an image of at least 3x3 px, got {a.shape}")
    b = max(4, int(window))
    white = _lap_quartile(a, b) * np.float32(min(1.0, 1.0 / (2.0 * np.sqrt(np.pi) * smooth)) if smooth > 0 else 1.0)
    sig = square_max(white, 3) / np.float32(6.0 * 0.3186)
    if smoothed is not None and min(a.shape) > 2 * NOISE_LAG:
        s = np.ascontiguousarray(smoothed, dtype=np.float32)
        # decided on every fourth row of blocks (a quarter of the cost on frames of white noise)
        if float(np.median(_lap_quartile(s, b, NOISE_LAG, 4))) > NOISE_CORRELATED * float(np.median(white[::4])):
            sig = np.maximum(sig, square_max(_lap_quartile(s, b, NOISE_LAG), 3) / np.float32(6.0 * 0.3186))
    return sig, b


#: Smallest local contrast (fraction of the local background brightness) that counts as a film nearby.
MIN_CONTRAST = 0.04

#: Faintest film counted (top-hat as a fraction of the local background brightness), whatever the noise.
MIN_FILM_CONTRAST = 0.01


#: Film pixels too faint for the top-hat test alone (:func:`interior_masks`): a top-hat above
#: :data:`LINE_SUSPECT` local noise levels (and above half of :data:`LINE_DEPTH` times the local film
#: depth) whose mean along the best of :data:`LINE_ORIENTATIONS` straight segments of :func:`line_length`
#: px through the pixel reaches :data:`LINE_CUT` noise levels and :data:`LINE_DEPTH` times the local film
#: depth (the largest top-hat within a bubble diameter), on the segment's centre line. Noise alone gives a
#: top-hat of about two levels (spread one), so its mean along a segment stays near two; a film gives its
#: own depth along the film's direction.
LINE_SUSPECT = 4.0
LINE_CUT = 5.0
LINE_DEPTH = 0.5
LINE_ORIENTATIONS = 8


def line_length(window: float) -> int:
    """Length (px, odd) of the segments of the along-film test: a quarter of a bubble diameter, 5 to 11 px."""
    return int(min(11, max(5, int(round(0.25 * window)) | 1)))


def line_offsets(length: int) -> np.ndarray:
    """Integer (row, column) offsets of :data:`LINE_ORIENTATIONS` centred segments of ``length`` px,
    ``(LINE_ORIENTATIONS, length, 2)``: orientation k at k * 180 / LINE_ORIENTATIONS degrees."""
    t = np.arange(LINE_ORIENTATIONS) * np.pi / LINE_ORIENTATIONS
    s = np.arange(length) - (length - 1) / 2.0
    dr = np.rint(np.sin(t)[:, None] * s[None, :]).astype(np.int64)
    dc = np.rint(np.cos(t)[:, None] * s[None, :]).astype(np.int64)
    return np.stack([dr, dc], axis=-1)


@njit(cache=True)
def _segment_mean(hat, r, c, offs, k):  # pragma: no cover - numba
    """Mean of ``hat`` along segment ``k`` of ``offs`` centred on (r, c); -1 where the segment leaves the image."""
    rows, cols = hat.shape
    r0, c0 = r + offs[k, 0, 0], c + offs[k, 0, 1]
    r1, c1 = r + offs[k, -1, 0], c + offs[k, -1, 1]
    if min(r0, r1) < 0 or max(r0, r1) >= rows or min(c0, c1) < 0 or max(c0, c1) >= cols:
        return -1.0
    acc = 0.0
    for j in range(offs.shape[1]):
        acc += hat[r + offs[k, j, 0], c + offs[k, j, 1]]
    return acc / offs.shape[1]


@njit(cache=True)
def _film_ridge(hat, r, c, offs, cut):  # pragma: no cover - numba
    """True where the best segment mean of ``hat`` through (r, c) reaches ``cut`` (hat units) and is no
    smaller than the same segment's mean through the two neighbours across it (the film's centre line only,
    so the film is not widened)."""
    best, kb = -1.0, 0
    for k in range(offs.shape[0]):
        m = _segment_mean(hat, r, c, offs, k)
        if m > best:
            best, kb = m, k
    if best < cut:
        return False
    kp = (kb + offs.shape[0] // 2) % offs.shape[0]  # across the segment: offsets one step along it
    j = offs.shape[1] // 2 + 1
    dr, dc = offs[kp, j, 0], offs[kp, j, 1]
    return _segment_mean(hat, r + dr, c + dc, offs, kb) <= best and _segment_mean(hat, r - dr, c - dc, offs, kb) <= best


@njit(cache=True)
def _both_sides(g, r, c, dr, dc, n, level, up):  # pragma: no cover - numba
    """Whether, from pixel (r, c), the image passes below ``level`` (or above it, ``up``) within ``n`` steps
    of (``dr``, ``dc``) on both sides."""
    rows, cols = g.shape
    for sgn in (1, -1):
        hit = False
        for k in range(1, n + 1):
            rr, cc = r + sgn * k * dr, c + sgn * k * dc
            if rr < 0 or rr >= rows or cc < 0 or cc >= cols:
                break
            if (g[rr, cc] > level) if up else (g[rr, cc] < level):
                hit = True
                break
        if not hit:
            return False
    return True


@njit(cache=True)
def _bright_ridge(g, r, c, reach, drop, rise):  # pragma: no cover - numba
    """Whether pixel (r, c) is a bright ridge: along one of four directions (rows, columns, diagonals) the
    image falls by more than ``drop`` within ``reach`` px (diagonal steps count sqrt 2) on both sides,
    and along none does it rise by more than ``rise`` on both sides (a saddle: a film's pixel brighter
    than its neighbours along the film, as a diagonal 1 px film reduced by block means gives)."""
    diag = max(1, int(reach / 1.4142135 + 0.5))
    found = False
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        if _both_sides(g, r, c, dr, dc, reach if dr == 0 or dc == 0 else diag, g[r, c] - drop, False):
            found = True
            break
    if not found:  # most pixels (a film's flanks): one scan per direction
        return False
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        if _both_sides(g, r, c, dr, dc, reach if dr == 0 or dc == 0 else diag, g[r, c] + rise, True):
            return False
    return True


@njit(cache=True)
def _decide(g, mask, hat, step, hi, lo, be, hmax, sig, bn, contrast, use_hat, offs, reach):  # pragma: no cover - numba
    rows, cols = g.shape
    interior = np.empty((rows, cols), np.bool_)
    half = np.empty((rows, cols), np.bool_)
    ridge = np.zeros((rows, cols), np.bool_)
    four = np.float32(4.0)
    q, six, eight = np.float32(0.25), np.float32(6.0), np.float32(8.0)
    hf, eps, floor = np.float32(0.5), np.float32(1e-6), np.float32(MIN_FILM_CONTRAST)
    sus, cut, deep = np.float32(LINE_SUSPECT), np.float32(LINE_CUT), np.float32(LINE_DEPTH)
    ce = np.arange(cols) // be  # the blocks of each column (no division per pixel)
    cn = np.arange(cols) // bn
    for r in range(rows):
        re, rn = r // be, r // bn
        for c in range(cols):
            h, lw = hi[re, ce[c]], lo[re, ce[c]]
            nz = sig[rn, cn[c]]
            t = lw + q * (h - lw) if h - lw > max(six * nz, contrast) else lw - eps
            bright = g[r, c] > t and mask[r, c]
            if use_hat and bright:
                hv = np.float32(hat[r, c]) * step
                inside = hv < max(eight * nz, floor)
                if inside and hv > max(sus * nz, hf * deep * hmax[re, ce[c]]) and offs.shape[1] > 0:
                    inside = not _film_ridge(hat, r, c, offs, max(cut * nz, floor, deep * hmax[re, ce[c]]) / step)
                interior[r, c] = inside
                half[r, c] = hv < hf * hmax[re, ce[c]]
                if not inside and reach > 0:
                    drop = max(q * (h - lw), four * nz)
                    ridge[r, c] = _bright_ridge(g, r, c, reach, drop, max(four * nz, hf * drop))
            else:
                interior[r, c] = bright
                half[r, c] = bright
    return interior, half, ridge


def interior_masks(
    g: np.ndarray,
    mask: np.ndarray,
    window: float,
    noise: tuple[np.ndarray, int],
    hat: np.ndarray | None = None,
    step: float = 1.0,
    reach: int = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bubble interior and "bright at half the local film depth" masks of the smoothed image ``g``.

    Parameters
    ----------
    g : (rows, cols) float32
        Background-corrected, smoothed image (films dark, interiors near 1).
    mask : (rows, cols) bool
        Region of interest.
    window : float
        Bubble diameter (px of ``g``).
    noise : (sigma, b)
        Noise grid of :func:`noise_grid` (already floored).
    hat : (rows, cols) uint16, optional
        Black top-hat at the film scale in units of ``step`` grey levels; None for none.
    step : float
        Grey levels per unit of ``hat``.
    reach : int
        Distance (px of ``g``) within which a bright ridge's two films lie (about a film width);
        0 finds no ridges.

    Returns
    -------
    interior, half, ridge : (rows, cols) bool
        ``interior``: brighter than a quarter of the way from the local dark level to the local bright one
        (or anywhere with no film within ``window``: local range under six noise levels or
        :data:`MIN_CONTRAST` of the median local bright level), a top-hat under eight local noise
        levels (at least :data:`MIN_FILM_CONTRAST`) and not on the centre line of a faint film found by
        its mean top-hat along short segments (:data:`LINE_CUT`); ``half``: bright and a top-hat under half its local
        maximum (the films' share at half their local depth); ``ridge``: bright, failing the top-hat test,
        and a bright ridge between two films (:func:`_bright_ridge`): the image falls by a quarter of the
        local range (at least four noise levels) within ``reach`` on both sides along one direction, as in
        the ~3 px gap a small bubble squeezed between two larger ones leaves between its 5 px films (whose
        top-hat at the film scale is the gap's whole depth), and along no direction does it rise by half
        that on both sides. A film's core (a valley), flanks (a slope) and its pixels brighter than
        their neighbours along it (a saddle) never pass.
    """
    hi, lo, be = extreme_grid(g, window)
    contrast = np.float32(MIN_CONTRAST * float(np.median(hi)))
    sig, bn = noise
    use = hat is not None
    hat_a = hat if hat is not None else np.zeros((1, 1), np.uint16)
    hmax = square_max(block_reduce(hat_a, be, "max"), max(3, int(round(window / be)) | 1)) if use else hi
    return _decide(
        np.ascontiguousarray(g, dtype=np.float32), np.ascontiguousarray(mask), hat_a, np.float32(step), hi, lo,
        be, (hmax.astype(np.float32) * np.float32(step)) if use else hi, sig.astype(np.float32), bn, contrast, use,
        line_offsets(line_length(window)) if use else np.zeros((0, 0, 2), np.int64), int(reach),
    )  # fmt: skip


def tophat_threshold(noise: np.ndarray) -> np.ndarray:
    """Per-pixel top-hat threshold: eight local noise levels (a noise-only top-hat is about two, its
    spread about one: six above it), at least :data:`MIN_FILM_CONTRAST`; units of the background-corrected
    image (interiors near 1). The floor matters where the noise is smoothed away (resampled images)."""
    return np.maximum(np.float32(8.0) * noise, np.float32(MIN_FILM_CONTRAST))
