"""Whether a sliver-shaped marker lies between two films or between a film and its second image.

A marker of a sliver's shape (:mod:`analysis.reconstruction.markers`) is either the gap between a
film and the fainter second image that the other glass plate gives of it, or the interior of a small
bubble squeezed between two larger ones. Their shapes overlap; the lines that bound them do not. Across
the sliver, the image (films dark) falls to one line on each side: a squeezed small bubble's two lines
are two real films of the same depth, with the bubble's gas level between them; a gap lies between a
film and a second image of about half its depth (the renders' second image at half the depth, and
most of the development frames' gaps), or between two lines so close that the gap between them stays
darker than the gas (the blurred rest). :func:`two_film_slivers` measures both along the sliver.

A squeezed small bubble's gas between wide films is narrow too, and the blur keeps it below the gas level
as well (films 6 px wide: 0.39-0.68 of the way up); its lines, though, are the frame's films, as deep as the
deepest lines nearby, where the development frames' slivers lie between lines much fainter than the films
around them (each one image of a film: the deepest lines of a doubled frame are the films whose two images
lie on each other, and the thick, saturated Plateau borders). So a sliver whose interior stays dark is
still between two films where it is narrow and both its lines are about as deep as the films within a bubble
diameter.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from analysis.reconstruction.sampling import sample_line

#: A sliver lies between two films (a squeezed small bubble) when the shallower of its two bounding lines
#: is at least this share of the deeper one's depth (below the local gas level) ...
MIN_DEPTH_RATIO = 0.9

#: ... and the brightest point of its interior rises at least this share of the way from the deeper bounding
#: line to the gas level. Measured on the sliver-shaped markers (medians along each sliver): of the squeezed
#: small bubbles of single-film 1:10 bidisperse renders (6 unseen seeds x films of 1-6 px, 178 slivers)
#: depth ratio 0.88-1.0 (5% under 0.94), interior 0.53-0.99 (5% under 0.69), 170 of 178 over both limits;
#: the gaps of doubled renders (second image at half the depth, 43) ratio 0.46-0.66, interior 0.54-0.70; the
#: development frames' slivers (342 on three frames) ratio median 0.83, interior median 0.65: 20-25 of the
#: 113-116 of a frame pass both, which leaves them doubled (sliver share 0.18 -> 0.16).
MIN_INTERIOR = 0.7

#: ... or, where its interior stays darker, its shallower bounding line is at least this share of the depth (below
#: the gas level) of the films nearby: the :data:`FILM_PERCENTILE` percentile of the image within a bubble
#: diameter. Measured on the sliver-shaped markers with a depth ratio over :data:`MIN_DEPTH_RATIO`: the squeezed
#: small bubbles of single-film 1:10 bidisperse renders (6 seeds x films of 1-6 px, 445) 0.92-1.15, those whose
#: interior stays under :data:`MIN_INTERIOR` (42, 32 of them between films 4-6 px wide) 0.95-1.03; the
#: development frames' slivers (258 of 1035 on nine frames) 0.08-0.73; the doubled renders' (70; squeezed small
#: bubbles that a second image cuts, their gaps have ratios under 0.9) 0.82-1.09. The limit is about the
#: geometric mean of 0.73 and 0.92: no development frame's sliver changes, and the single-film renders with 6 px
#: films no longer reach the doubled films' sliver share (their largest 0.050 -> 0).
MIN_FILM_DEPTH = 0.82
FILM_PERCENTILE = 5.0

#: ... and the sliver is narrow: its median width across (px) at most this many film widths. The blur dims
#: only a narrow strip of gas; a wider interior that stays dark is no gas (a film seen between its two
#: images, or a second image running through it). Measured on the slivers whose interior stays under
#: :data:`MIN_INTERIOR`: the squeezed small bubbles between 4-6 px films (32) 0.44-1.23 film widths (2-4 px);
#: the doubled renders' with lines as deep as the films nearby 0.86-1.08 and, where a second image runs through
#: a small bubble, 2.6-2.9 (6, in one frame); a strip 5 px wide at the films' level between two 2 px lines
#: (``test_squeezed_small_bubbles_are_not_gaps``) 2.75.
NARROW = 1.5

#: Half the length (along the sliver, in its larger principal standard deviations) over which profiles
#: across it are read.
SPAN = 1.2


@njit(cache=True)
def profile_across(g, sign, markers, lab, pr, pc, nr, nc, half, vals, inm):  # pragma: no cover - numba
    """The profile across a marker through ``(pr, pc)`` along its unit normal ``(nr, nc)`` (numba): ``vals[i]``
    is ``sign`` times the image (clamped at the border) at ``s = -half + 0.5 i`` px, ``inm[i]`` whether that
    point's pixel is in ``lab``; returns the first and last index ``(a, b)`` of the marker's run through the
    middle point, or ``(-1, -1)`` where the middle point is not in it."""
    rows, cols = markers.shape
    ns = vals.size
    sample_line(g, pr, pc, nr, nc, -half, 0.5, True, vals)  # clamped: the border's value beyond it
    for i in range(ns):
        s = -half + 0.5 * i
        ir, ic = int(np.floor(pr + s * nr + 0.5)), int(np.floor(pc + s * nc + 0.5))
        inm[i] = 0 <= ir < rows and 0 <= ic < cols and markers[ir, ic] == lab
        vals[i] *= sign
    mid = ns // 2
    if not inm[mid]:
        return -1, -1
    a, b = mid, mid
    while a > 0 and inm[a - 1]:
        a -= 1
    while b < ns - 1 and inm[b + 1]:
        b += 1
    return a, b


@njit(cache=True)
def _profiles(g, markers, ids, axes, reach, window):  # pragma: no cover - numba
    """Depth ratio, interior rise, the shallower line's depth over the films' nearby and the median width
    across (px; see :func:`two_film_slivers`) of each marker ``ids[k]``; NaN where no line across it could
    be read. ``axes[k]``: :func:`principal_axes` (centroid row, col, unit normal (dr, dc), larger std (px), ...)."""
    rows, cols = markers.shape
    out = np.full((ids.size, 4), np.nan)
    half = 16.0 + reach
    ns = int(2 * half / 0.5) + 1
    vals = np.empty(ns)
    inm = np.zeros(ns, dtype=np.bool_)
    for k in range(ids.size):
        lab = ids[k]
        cr, cc, nr, nc, big = axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3], axes[k, 4]
        # the local gas level: the upper decile of the image within a bubble diameter
        r0, r1 = max(0, int(cr) - window), min(rows, int(cr) + window + 1)
        c0, c1 = max(0, int(cc) - window), min(cols, int(cc) + window + 1)
        near = g[r0:r1:2, c0:c1:2].copy().ravel()
        gas = np.percentile(near, 90.0)
        film = np.percentile(near, FILM_PERCENTILE)
        nl = int(2 * SPAN * big) + 1
        left = np.empty(nl)
        right = np.empty(nl)
        top = np.empty(nl)
        across = np.empty(nl)
        m = 0
        for j in range(nl):
            u = -SPAN * big + j
            pr, pc = cr - nc * u, cc + nr * u  # along the sliver: the normal turned by 90 degrees
            a, b = profile_across(g, 1.0, markers, lab, pr, pc, nr, nc, half, vals, inm)
            if a < 0:
                continue
            steps = int(2 * reach)
            lo_l = vals[max(0, a - steps) : a + 1].min()
            lo_r = vals[b : min(ns, b + steps + 1)].min()
            left[m], right[m], top[m] = lo_l, lo_r, vals[a : b + 1].max()
            across[m] = 0.5 * (b - a + 1)
            m += 1
        if m == 0:
            continue
        pl, pr_, pt = np.median(left[:m]), np.median(right[:m]), np.median(top[:m])
        dl, dr = gas - pl, gas - pr_
        deep = max(dl, dr)
        if deep <= 0:
            continue
        out[k, 0] = min(dl, dr) / deep
        out[k, 1] = (pt - min(pl, pr_)) / deep
        if gas > film:
            out[k, 2] = min(dl, dr) / (gas - film)
        out[k, 3] = np.median(across[:m])
    return out


def two_film_slivers(
    image: np.ndarray,
    markers: np.ndarray,
    ids: np.ndarray,
    moments: tuple[np.ndarray, np.ndarray],
    d: float,
    film_width: float,
    axes: np.ndarray | None = None,
) -> np.ndarray:
    """Which sliver-shaped markers lie between two films of the same depth, with gas between them.

    Across the sliver, through points along its length (:data:`SPAN`), the lowest level within
    ``film_width + 4`` px of the marker on either side is a bounding line; the medians along the
    sliver give each line's depth below the local gas level (the upper decile within a bubble diameter)
    and the interior's brightest level. Two films: the shallower line at least :data:`MIN_DEPTH_RATIO`
    of the deeper one, and the interior at least :data:`MIN_INTERIOR` of the way up to the gas or, where
    the sliver is no wider than :data:`NARROW` film widths, the shallower line at least
    :data:`MIN_FILM_DEPTH` of the depth of the films nearby (a narrow gas strip between wide films).

    Parameters
    ----------
    image : (rows, cols) float
        The working image the markers were found on (films dark, background corrected).
    markers : (rows, cols) int32
        Labelled interiors.
    ids : (k,) int
        The labels to judge.
    moments : (6, n + 1) float and (2, n + 1) float
        Pixel count and sums of x, y, x^2, y^2, x y of each label about its origin (x, y), as
        :func:`analysis.reconstruction.components.label_moments` gives them.
    d, film_width : float
        Bubble diameter and film width (px of ``image``).
    axes : (k, 6) float, optional
        :func:`principal_axes` of ``ids``, where the caller has them.

    Returns
    -------
    (k,) bool
        True where the marker lies between two films (a squeezed small bubble).
    """
    ids = np.asarray(ids, dtype=np.int64)
    if ids.size == 0:
        return np.zeros(0, dtype=bool)
    g = np.ascontiguousarray(image, dtype=np.float32)
    ax = principal_axes(ids, moments) if axes is None else axes
    prof = _profiles(g, markers, ids, ax, float(film_width) + 4.0, max(2, int(round(d))))
    with np.errstate(invalid="ignore"):
        narrow = (prof[:, 2] >= MIN_FILM_DEPTH) & (prof[:, 3] <= NARROW * film_width)
        return (prof[:, 0] >= MIN_DEPTH_RATIO) & ((prof[:, 1] >= MIN_INTERIOR) | narrow)


def facing_the_edge(
    ids: np.ndarray, moments: tuple[np.ndarray, np.ndarray], inside: np.ndarray, axes: np.ndarray | None = None
) -> np.ndarray:
    """Which sliver-shaped markers lie along the image border or the region's edge, one bool per ``ids``.

    Such a marker (the strip of a bubble between the border and a film parallel to it, as a frame cut
    through the foam leaves along its edges) has a line on one side only: across it, one pixel beyond its
    width (two smaller principal standard deviations from its centroid) on one side, lies a pixel outside
    ``inside`` or the image. A gap that the border cuts across its length does not, nor one that lies
    along the border a few pixels inside it (both its lines are in the frame).

    Parameters
    ----------
    ids, moments, axes
        As for :func:`two_film_slivers`.
    inside : (rows, cols) bool
        The region of interest (all True for the whole image).
    """
    ids = np.asarray(ids, dtype=np.int64)
    if ids.size == 0:
        return np.zeros(0, dtype=bool)
    ax = principal_axes(ids, moments) if axes is None else axes
    reach = 2.0 * ax[:, 5] + 1.0
    rows, cols = inside.shape
    off = np.zeros(ids.size, dtype=bool)
    for sign in (-1.0, 1.0):
        r = np.floor(ax[:, 0] + sign * reach * ax[:, 2] + 0.5).astype(np.int64)
        c = np.floor(ax[:, 1] + sign * reach * ax[:, 3] + 0.5).astype(np.int64)
        out = (r < 0) | (r >= rows) | (c < 0) | (c >= cols)
        ok = ~out
        out[ok] = ~inside[r[ok], c[ok]]
        off |= out
    return off


def principal_axes(ids: np.ndarray, moments: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Centroid (row, col), unit normal (dr, dc; across the smaller principal axis), larger and smaller principal
    standard deviations (px) of each label ``ids``, from their moments about their origins (as for
    :func:`two_film_slivers`), one row each."""
    mom, origin = moments
    cnt = np.maximum(mom[0, ids], 1.0)
    mc, mr = mom[1, ids] / cnt, mom[2, ids] / cnt
    vcc = mom[3, ids] / cnt - mc**2 + 1.0 / 12
    vrr = mom[4, ids] / cnt - mr**2 + 1.0 / 12
    vrc = mom[5, ids] / cnt - mr * mc
    tr, det = vrr + vcc, vrr * vcc - vrc**2
    half = np.sqrt(np.maximum(tr * tr / 4 - det, 0.0))  # half the eigenvalues' difference
    big = np.sqrt(np.maximum(tr / 2 + half, 1e-12))
    # the normal: the eigenvector of the smaller eigenvalue of [[vrr, vrc], [vrc, vcc]]
    lam = tr / 2 - half
    nr, nc = vrc, lam - vrr
    flat = np.hypot(nr, nc) < 1e-9
    nr, nc = np.where(flat, np.where(vrr <= vcc, 1.0, 0.0), nr), np.where(flat, np.where(vrr <= vcc, 0.0, 1.0), nc)
    norm = np.hypot(nr, nc)
    small = np.sqrt(np.maximum(tr - big**2, 1e-12))
    return np.column_stack([mr + origin[1, ids], mc + origin[0, ids], nr / norm, nc / norm, big, small])
