"""The width of a foam's films from their profile across them: the full width at half depth (px).

What the film width means: across a straight piece of film the image is sampled along the film's normal
(bilinearly, every :data:`STEP` px, out to about 1.25 widths either side); the profile's background is the
mean of its last pixel at each end (the bubbles on either side: a linear illumination gradient cancels), its
depth the background minus its minimum (refined by a parabola), and its width the distance between the two
points where it is halfway between the two (the half-depth crossings, interpolated linearly). The film
width is the median of these widths over the film pixels whose profile is at least half as deep as the
deepest tenth (the noise of empty regions, which the film mask takes for 1 px films, is shallow and drops
out: the estimate does not depend on what else the crop holds).

It is the width the image shows, blur and pixel included: a film of width ``w`` drawn with a Gaussian blur
of ``sigma`` px has a full width at half depth of ``w`` where ``w`` is several ``sigma`` and tends to
``2.355 sigma`` for thin films (1, 2, 3, 6 px films with ``sigma = 0.8`` px, each pixel integrating its
share of the film: 2.12, 2.50, 3.16, 6.00 px). So it is proportional to the magnification except where
the pixel itself widens the film (the same foam at x0.5, x1, x2, x4 truly shows 2.40, 2.12, 2.04, 2.02
px per x1 pixel for 1 px films, 2.78, 2.50, 2.44, 2.42 for 2 px; 3.32-3.12 for 3 px).

Measured on renders of a relaxed foam (34 px bubbles at x1, film width and blur scaled, noise not): 1 px films
read 2.19, 2.23, 2.05, 1.96 px per x1 px at x0.5, x1, x2, x4; 2 px 2.67, 2.60, 2.45, 2.40; 3 px 3.17, 3.21,
3.13, 3.09; 6 px 5.99, 5.95, 5.94, 5.92 (each within 10% of the truth above). The development foam's first
frame resized by :func:`scipy.ndimage.zoom` (order 1) reads 2.47, 2.72, 2.57 px per x1 px at x1, x2, x4 (its
test region 2.46, 2.73, 2.55; read on crops of at least 16 bubble diameters or 1024 px,
:data:`analysis.reconstruction.scale.WIDTH_CROP`); at x0.5 (a zoom without averaging, films of about a pixel)
4.4: a film narrower than about two pixels is not resolved and reads about two. With empty margins: a render's
3 px films read 3.21 alone, 3.19-3.21 mirrored with empty strips 60-240 px wide and 3.19 in a 512^2 frame with
80 px margins (the film mask's width read 1.61 and 1.09 there).

Cost: about 10 ms on a 512^2 crop (4000 profiles, then up to 20 000, of about 45 samples each).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from analysis.reconstruction.sampling import sample_line

#: Step (px) of the samples along a profile.
STEP = 0.25


@njit(cache=True)
def _profiles(
    g: np.ndarray, rr: np.ndarray, cc: np.ndarray, sk: np.ndarray, r: int, reach: float, centre: float
) -> np.ndarray:  # pragma: no cover - numba
    """For each skeleton pixel ``(rr[k], cc[k])``: its depth and full width at half depth (px); NaN where none.

    The film's direction is the principal axis of the skeleton pixels within ``r`` px (a box); the profile is
    sampled across it out to ``reach`` px either side, its minimum sought within ``centre`` px of the pixel and
    refined by a parabola, the film's background the mean of the last px at each end.
    """
    rows, cols = g.shape
    n = rr.size
    out = np.full((n, 2), np.nan)
    m = int(reach / STEP)
    prof = np.empty(2 * m + 1)
    mc = int(centre / STEP)
    tail = max(1, int(1.0 / STEP))
    for k in range(n):
        r0, c0 = rr[k], cc[k]
        if r0 < r or c0 < r or r0 >= rows - r or c0 >= cols - r:
            continue
        # principal axis of the skeleton pixels nearby
        s0 = 0.0
        sx = 0.0
        sy = 0.0
        sxx = 0.0
        syy = 0.0
        sxy = 0.0
        for i in range(-r, r + 1):
            for j in range(-r, r + 1):
                if sk[r0 + i, c0 + j]:
                    s0 += 1.0
                    sx += j
                    sy += i
                    sxx += j * j
                    syy += i * i
                    sxy += i * j
        if s0 < 3:
            continue
        mx, my = sx / s0, sy / s0
        a = sxx / s0 - mx * mx
        b = sxy / s0 - mx * my
        c = syy / s0 - my * my
        tr = a + c
        det = a * c - b * b
        disc = np.sqrt(max(0.25 * tr * tr - det, 0.0))
        l1 = 0.5 * tr + disc
        l2 = 0.5 * tr - disc
        if l1 <= 0 or l2 > 0.05 * l1:  # not a straight piece of film (a junction, a bend, a speck)
            continue
        # direction along the film (eigenvector of l1); the normal is perpendicular
        if abs(b) > 1e-12:
            dx, dy = l1 - c, b
        elif a >= c:
            dx, dy = 1.0, 0.0
        else:
            dx, dy = 0.0, 1.0
        nn = np.hypot(dx, dy)
        nx, ny = -dy / nn, dx / nn
        sample_line(g, r0, c0, ny, nx, -m * STEP, STEP, True, prof)
        lo = m
        for t in range(m - mc, m + mc + 1):
            if prof[t] < prof[lo]:
                lo = t
        if lo <= 0 or lo >= 2 * m:
            continue
        left = 0.0
        right = 0.0
        for t in range(tail):
            left += prof[t]
            right += prof[2 * m - t]
        bg = 0.5 * (left + right) / tail
        # the minimum refined by a parabola through the three samples about it
        y0, y1, y2 = prof[lo - 1], prof[lo], prof[lo + 1]
        if y0 < y1 or y2 < y1:  # the minimum at the search window's edge: no film centred here
            continue
        den = y0 - 2.0 * y1 + y2
        vmin = y1 - 0.125 * (y2 - y0) ** 2 / den if den > 0 else y1
        depth = bg - vmin
        half = vmin + 0.5 * depth
        if depth <= 0 or y1 >= half:  # flat (a clipped or uniform image)
            continue
        # half-depth crossings outward from the minimum, linearly interpolated (prof[lo] < half)
        i = lo
        while i > 0 and prof[i] < half:
            i -= 1
        if prof[i] < half:
            continue
        xl = i + (half - prof[i]) / (prof[i + 1] - prof[i])
        j = lo
        while j < 2 * m and prof[j] < half:
            j += 1
        if prof[j] < half:
            continue
        xr = j - (half - prof[j]) / (prof[j - 1] - prof[j])
        out[k, 0] = depth
        out[k, 1] = (xr - xl) * STEP
    return out


#: Most profiles read (evenly spaced along the skeleton's pixels): enough for a median to 1%.
MAX_PROFILES = 20000

#: Most profiles of the first pass, which only sets how far the second reaches.
FIRST_PROFILES = 4000


def profile_widths(
    g: np.ndarray, skeleton: np.ndarray, first: float, limit: float, most: int = MAX_PROFILES
) -> np.ndarray:
    """Depth and full width at half depth (px) of the profiles across the films at ``skeleton``'s pixels
    (NaN rows where no profile was read: near a junction or a bend, the border, no crossing).

    ``first`` is a first width (px): it sets how far the profiles reach (1.25 times it plus a pixel, at most
    ``limit`` px), where their minimum is sought (half of it) and the box in which the skeleton's direction
    is taken. At most ``most`` profiles are read, evenly spaced in the skeleton's pixels.
    """
    rr, cc = np.nonzero(skeleton)
    if rr.size > most:
        keep = np.linspace(0, rr.size - 1, most).astype(np.int64)
        rr, cc = rr[keep], cc[keep]
    reach = min(max(3.0, 1.25 * first + 1.0), limit)
    r = max(2, int(round(0.5 * first)) + 1)
    return _profiles(
        np.ascontiguousarray(g, dtype=np.float32), rr.astype(np.int64), cc.astype(np.int64),
        np.ascontiguousarray(skeleton), r, reach, max(1.0, 0.5 * first),
    )  # fmt: skip


def half_depth_width(g: np.ndarray, skeleton: np.ndarray, first: float, bubble_diameter: float) -> float:
    """Median full width at half depth (px) of the films of ``g`` (films dark) along ``skeleton``.

    Parameters
    ----------
    g : (rows, cols) array
        Grey image, films dark.
    skeleton : (rows, cols) bool
        The films' centre lines (the skeleton of a film mask).
    first : float
        A first film width (px), e.g. the film mask's area per skeleton pixel; the profiles are read again
        with the width they give.
    bubble_diameter : float
        Bubble diameter (px): the profiles reach at most 0.4 of it (not into the next film).

    Returns
    -------
    float
        The width (px); NaN where fewer than 10 profiles could be read.
    """
    limit = max(3.0, 0.4 * bubble_diameter)
    w = first
    for most in (FIRST_PROFILES, MAX_PROFILES):
        p = profile_widths(g, skeleton, w, limit, most)
        p = p[np.isfinite(p[:, 0])]
        if p.shape[0] < 10:
            return float("nan")
        deep = p[:, 0] >= 0.5 * np.percentile(p[:, 0], 90)
        w = float(np.median(p[deep, 1]))
    return w
