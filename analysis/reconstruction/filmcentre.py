"""Sub-pixel film centre lines, with a second image of every film taken out.

The watershed line runs on whole pixels, up to half a pixel off its film's centre line, and a frame
whose films all show twice (the Plateau borders on the two plates of a cell seen a few px apart by a
camera not quite normal to them: ``render_foam(second_image=...)``) puts it between the two images
where they merge. Each line pixel is moved across its film (along the normal of the film's arc fitted
to the line) to the darkness centroid of the film's profile there (:func:`film_centres`), with the
second image, when the frame has one, taken out of the profile first: the light a second image
``(dx, dy)`` px off at ``d`` times the first's depth adds to a profile is ``d g(u - delta)``
(``delta = (dx, dy) . n`` across a film of normal ``n``, ``g`` the first image's profile), so ``g``
solves ``g(u) + d g(u - delta) = v(u)``, one pass from the bubble on the far side of the first image
(:func:`_deghost`). The shift and depth are the frame's (:func:`estimate_second_image`): those that
make the films' mean profiles symmetric about their centroids and alike in shape. Vertices and arcs are
then fitted to the moved pixels (:mod:`analysis.reconstruction.vertexfit`).

Measured on the relaxed 120-bubble foams of ``tests/data/relaxed_foams`` (34 px per bubble, blur 0.8 px,
noise 0.04, render seed 1), median vertex error from the line pixels -> from the moved ones: single 3 px
films 0.35 -> 0.11 px (arc heights 0.18 -> 0.06 px); a second image 3 px off at depth 0.5 0.59 -> 0.17,
at 0.7 (2 px films) 0.80 -> 0.17, 2 px off at 0.5 (merged) 0.54 -> 0.19, 4 px off at 0.7 0.71 -> 0.26,
5 px off (its gaps seen as slivers) 0.45 -> 0.28. On three other relaxed foams (seeds 2, 4, 5, render
seeds 3-5): single 1-4 px films 0.31-0.41 -> 0.13-0.19 px; second images 2-4 px off at 0.5-0.7
0.50-0.91 -> 0.14-0.30 px (the shift within 0.2 px of the rendered one). Where the two images merge the
profiles' symmetry alone trades the shift's length for the depth (2 px off at 0.5: a shift 3.3 px long at
depth 0.08, 0.48 px; with the films' shapes made alike 0.15 px). Of 12 doubled frames held out from the tuning
(a fourth foam, other render seeds, films 1-4 px, 2-5 px off at 0.4-0.7) and 8 more (render seed 9, 25 and 50
px per bubble), 13 gave 0.12-0.32 px; in the 7 others, 2-2.5 px off with films about as wide as the shift,
taking the best second image out left 0.52-0.75 of the asymmetry, above :data:`MAX_ASYMMETRY`, and they
read 0.60-0.95 px. The development photographs' best second image leaves as much (0.48-0.76 in 9 of 15
frames), but it lies 4.8-6 px off (3.4-4.3 film widths) at depth 0.15-0.25, where a second image stands
apart and taking it out leaves at most 0.07 (doubled renders 4-5 px off); the 7 lie 2.5-3.3 px (0.8-1.4
widths) off. Within :data:`MERGED_SHIFT` film widths the least asymmetry that any second image leaves
(every direction, depths 0.05-0.8) is 0.93-1.03 on the photographs and 0.89-1.09 on 24 single-film renders
(the search along the films' lean finds none there that lowers it), so a merged one is found where at most
:data:`MAX_MERGED_ASYMMETRY` is left: the 7 then read 0.11-0.18 px (the shift within 0.01-0.36 px); the
frames found before are the same bit for bit. Of 12 merged frames held out from that (foams
``bidisperse120_free_seed3``, ``_seed4``, ``_seed15`` and three others, render seeds 11-13, 25-50 px per
bubble, 1-3 px films 2-2.5 px off at 0.4-0.7), 7 were found before (0.11-0.19 px) and 3 more are now
(0.88 -> 0.19, 0.75 -> 0.22, 0.57 -> 0.09 px); 2, with 1 and 2 px films at 25-34 px per bubble, leave 0.87 and 0.92
and stay at 0.70 and 0.77 px. Of 12 more held out after the rule was set (render seeds 21-23, nine foams,
1-3 px films 2-2.5 px off, 25-50 px per bubble), 7 were not found (0.49-0.84 px): 6 now are (0.15-0.26 px),
one is not (1 px films, where no second image on the search's grid lowers the asymmetry: 0.84 px); its 12
single-film frames find none. At most 0.95 left would find the 2 above (0.70 -> 0.24, 0.77 -> 0.23 px) but
keeps no margin to single films (0.89), and a merged range of 2.5 widths (3.5 px on the photographs) reaches
their structure 4-5 px off (0.79 left). Two other tests did not tell merged images from the photographs: each film's own
best shift across it, at the frame's depth, lies a median 0.15-0.86 px from the frame's shift projected on its
normal on the doubled renders, 1.10-1.61 px on the development frames; and the undershoot the estimate leaves
(the deghosted profile's least value between the film and its second image, below the far bubble's level,
over the peak): its lower quartile over the films -0.004 to -0.065 on the doubled renders, -0.15 to -0.22 on
the development frames' test region but -0.074 on the whole first frame. Nor the share of the films' leans
that one direction explains (:func:`_lean` fitted on the normals): 0.12-0.39 on the 7, 0.05-0.18 on the
photographs, 0.003-0.07 on single-film renders. But the films' widths tell them: a band of two merged
images is wider across the shift than along it (:mod:`analysis.reconstruction.filmanisotropy`; single-film
renders 0.07-0.29, merged ones 0.54-7.8, the photographs 0.12-0.53), and a frame whose widths follow their
direction is searched by the films' shapes over every shift (:func:`_merged_by_shape`): the photographs'
best lies 4.0-5.1 px off (2.85-3.65 film widths: their own second image, not a merged one) or nowhere (the
drawn skeletons: depth 0.05, 0.75-1.07 of the spread left), the merged renders' at the rendered shift. The
3 frames missed above read 0.77 -> 0.22, 0.70 -> 0.23, 0.84 -> 0.26 px (the shift within 0.04-0.09 px), the
102 others of that tuning the same bit for bit. Of 16 merged frames held out from it (render seeds 31-36,
eight foams, 1-2 px films 1.9-2.7 px off at depth 0.4-0.8, contrast 0.5-0.9, dark and bright films, 25-50 px
per bubble), 11 were found before and are the same, 2 more are now (0.69 -> 0.26, 0.76 -> 0.19 px); 3 at
depth 0.8 with 1 px films are not (the shapes' best depth there 0.2-0.4, leaving 0.77-0.81 of the spread;
0.89-1.00 px), and their 12 single-film frames find none. Of 16 more (render seeds 61-66, films 1-2.5 px
1.9-3 px off at depth 0.3-0.7), 15 were found before and are the same, the 16th is now (0.76 -> 0.13 px); their
10 single-film frames find none. A spread limit of 0.85 would find those 3 (0.38-0.64
px) but keeps no margin on the drawn skeletons (one's best 2.08 px off at 2 px, 0.75 of its spread left).
The search costs 0.2-0.45 CPU s on a frame whose widths lead to it, the widths 0.2 ms on every frame.
Without the second image taken out, the centroids of doubled films lean towards it (0.80 -> 1.04 px). Cost on
a 2048^2 frame of 5000 bubbles (one core): the profiles and the search 0.014 CPU s (a frame with a second image 0.09 s,
0.07 s before the shapes were compared), the centroids 0.06 s, the second vertex fit
0.06 s (``foam bench reconstruct``'s network stage 0.17 -> 0.35 CPU s).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from analysis.reconstruction.filmanisotropy import width_anisotropy
from analysis.reconstruction.sampling import bilinear

#: Largest move (px) of a line pixel to its film's centre; a pixel whose centroid lies farther stays put.
MAX_MOVE = 1.5

#: A frame's films show a second image when taking it out leaves at most this share of the profiles'
#: asymmetry (single films: 0.9-1.0; second images 2-5 px off at 0.5-0.7 depth: 0.04-0.4).
MAX_ASYMMETRY = 0.45

#: Where the second image found is at most :data:`MERGED_SHIFT` film widths off the first, the two merge into one
#: band and taking it out leaves more of the asymmetry (the films' noise and the band's shape): such a frame
#: has a second image when at most :data:`MAX_MERGED_ASYMMETRY` of it is left. A second image farther off
#: stands apart, and taking it out leaves at most 0.07 (4-5 px off) of the asymmetry.
MERGED_SHIFT, MAX_MERGED_ASYMMETRY = 2.0, 0.8

#: Where the profiles' lean finds no second image, a frame whose films' widths follow their direction by at
#: least :data:`MIN_WIDTH_ANISOTROPY` (:func:`~analysis.reconstruction.filmanisotropy.width_anisotropy`; single
#: films 0.07-0.29) is searched for one by the films' shapes (:func:`_merged_by_shape`): it has one where the
#: shift and depth that make the films' profiles most alike lie within :data:`MERGED_SHIFT` film widths and
#: leave at most :data:`MAX_MERGED_SPREAD` of the spread of their shapes.
MIN_WIDTH_ANISOTROPY, MAX_MERGED_SPREAD = 0.4, 0.7

#: Shortest and longest shift (px) of a second image that is looked for.
MIN_SHIFT, MAX_SHIFT = 2.0, 8.0

#: How far (px) past half a film width + 1 px the profiles' symmetry is measured: when the frame's second
#: image is looked for (as far as the film's own blur), and when its shift and depth are refined.
WIDE = 6.0

#: How far (px) past half a film width + 1 px the films' shapes are compared when the shift and depth are
#: refined (:func:`_costs`).
SHAPE_REACH = 2.0

#: Largest share of a film in the spread of the films' shapes, in medians of the films' shares.
SPREAD_CAP = 5.0

#: Films whose mean profiles decide the shift (evenly spread over the frame's films): at most, at least.
MAX_PROFILE_FILMS, MIN_PROFILE_FILMS = 150, 30


class SecondImage(NamedTuple):
    """The second image of a frame's films: shift ``(dx, dy)`` (px, x = column, y = row) from the first
    image, depth ``d`` relative to it, and the share of the profiles' asymmetry left (``residual``)."""

    dx: float
    dy: float
    depth: float
    residual: float


@njit(cache=True)
def _profiles(dark, pix, owner, p, q, h, use, reach, step, margin):  # pragma: no cover - numba
    """Per film ``use[f] >= 0`` (row ``use[f]`` of the result), the mean darkness at signed distances ``u``
    (``-reach..reach``, ``step`` px) from its fitted arc, along the normal on the chord's right, over its pixels
    farther than ``margin`` px from both ends; and how many pixels each mean holds."""
    nu = int(np.round(reach / step))
    nf = 0
    for f in range(use.size):
        nf = max(nf, use[f] + 1)
    prof = np.zeros((nf, 2 * nu + 1))
    cnt = np.zeros(nf)
    for i in range(pix.shape[0]):
        f = owner[i]
        r = use[f]
        if r < 0:
            continue
        x, y = pix[i, 0], pix[i, 1]
        px, py, qx, qy = p[f, 0], p[f, 1], q[f, 0], q[f, 1]
        if np.hypot(x - px, y - py) < margin or np.hypot(x - qx, y - qy) < margin:
            continue
        nx, ny, ax, ay = _arc_normal(x, y, px, py, qx, qy, h[f])
        if nx == 0.0 and ny == 0.0:
            continue
        for j in range(2 * nu + 1):
            u = (j - nu) * step
            prof[r, j] += bilinear(dark, ax + u * nx, ay + u * ny, False)
        cnt[r] += 1.0
    for f in range(nf):
        if cnt[f] > 0:
            prof[f] /= cnt[f]
    return prof, cnt


@njit(cache=True)
def _deghost(v, delta, d, step):  # pragma: no cover - numba
    """The solution ``g`` of ``g(u) + d g(u - delta) = v(u)`` on the grid of ``step`` px (ends held)."""
    n = v.size
    if abs(delta) < 1e-9:
        return v / (1.0 + d)
    w = v if delta > 0 else v[::-1].copy()
    s = abs(delta) / step
    g = np.empty(n)
    for j in range(n):
        t = j - s
        if t <= 0:
            g[j] = w[j] / (1.0 + d) if j == 0 else w[j] - d * g[0]
            continue
        k = int(t)
        fr = t - k
        if k + 1 >= j:  # the interpolation reaches g[j] itself
            g[j] = (w[j] - d * (1.0 - fr) * g[k]) / (1.0 + d * fr) if k < j else w[j] / (1.0 + d)
        else:
            g[j] = w[j] - d * ((1.0 - fr) * g[k] + fr * g[k + 1])
    return g if delta > 0 else g[::-1].copy()


@njit(cache=True)
def _at(g, a):  # pragma: no cover - numba
    """Linear value of the samples ``g`` at the fractional index ``a`` (0 <= a <= g.size - 1)."""
    ia = int(a)
    return g[ia] if ia >= g.size - 1 else g[ia] * (1 - (a - ia)) + g[ia + 1] * (a - ia)


@njit(cache=True)
def _costs(prof, normal, sx, sy, d, step, hw, wide, reach):  # pragma: no cover - numba
    """How far the films' profiles, the second image ``(sx, sy)`` of depth ``d`` taken out (``G = V - d G(u -
    delta)``, ``delta`` the shift across the film), are from one film's: their asymmetry (squared differences of
    ``G`` at equal distances either side of its centroid over ``+-(hw + wide)`` px, over the sum of squares
    there) and, when ``reach`` > 0, the spread of their shapes (each ``G`` over ``+-reach`` px about its
    centroid, less its mean at the window's ends, over its area, against the films' mean shape made
    symmetric: squared differences over the mean's sum of squares)."""
    nf, nu = prof.shape
    mid = nu // 2
    tn, td = 0.0, 0.0
    nk = int(reach / step)
    shapes = np.zeros((nf, 2 * nk + 1))
    whole = np.zeros(nf, dtype=np.bool_)
    for f in range(nf):
        delta = sx * normal[f, 0] + sy * normal[f, 1]
        g = _deghost(prof[f], delta, d, step)
        # the darkest sample within hw of the middle, then the centroid over +-hw
        best, jc = -1e30, mid
        for j in range(nu):
            if abs(j - mid) * step <= hw and g[j] > best:
                best, jc = g[j], j
        sw, st = 0.0, 0.0
        base = 1e30
        for j in range(nu):
            if abs(j - jc) * step <= hw and g[j] < base:
                base = g[j]
        for j in range(nu):
            if abs(j - jc) * step <= hw:
                sw += g[j] - base
                st += (g[j] - base) * (j - mid)
        cen = mid + st / sw if sw > 0 else float(jc)
        num, den = 0.0, 0.0
        k = 0.0
        while k <= (hw + wide) / step:
            a, b = cen + k, cen - k
            if a > nu - 1 or b < 0:
                break
            va, vb = _at(g, a), _at(g, b)
            num += (va - vb) ** 2
            den += va * va + vb * vb
            k += 1.0
        tn += num
        td += den
        if nk == 0 or cen - nk < 0 or cen + nk > nu - 1:
            continue
        end = 0.0
        for i in range(2 * nk + 1):
            shapes[f, i] = _at(g, cen + i - nk)
            if i < 3 or i > 2 * nk - 3:
                end += shapes[f, i] / 6.0
        shapes[f] -= end
        area = shapes[f].sum()
        if area > 0:
            shapes[f] /= area
            whole[f] = True
    nw = whole.sum()
    if nk == 0 or nw == 0:
        return (tn / td if td > 0 else 0.0), 0.0
    mean = np.zeros(2 * nk + 1)
    for f in range(nf):
        if whole[f]:
            mean += 0.5 * (shapes[f] + shapes[f, ::-1]) / nw
    sd = (mean**2).sum()
    if sd <= 0:
        return (tn / td if td > 0 else 0.0), 0.0
    each = np.empty(nw)
    i = 0
    for f in range(nf):
        if whole[f]:
            each[i] = ((shapes[f] - mean) ** 2).sum() / sd
            i += 1
    # each film's share held to SPREAD_CAP times the median's: one film crossed by another's end, or by
    # a neighbouring film within the window, would otherwise decide the frame's shift
    cap = SPREAD_CAP * np.median(each)
    return (tn / td if td > 0 else 0.0), np.minimum(each, cap).mean()


def _asymmetry(prof, normal, sx, sy, d, step, hw, wide=2.0):
    """The films' asymmetry with the second image ``(sx, sy)`` of depth ``d`` taken out (:func:`_costs`)."""
    return _costs(prof, normal, sx, sy, d, step, hw, wide, 0.0)[0]


@njit(cache=True)
def _lean(prof, step, hw):  # pragma: no cover - numba
    """Per film, how its profile leans: the sum of ``u (v(c + u) - v(c - u))`` over ``0 < u <= hw + 2`` px
    about its centroid ``c`` (positive when the + side is the darker)."""
    nf, nu = prof.shape
    mid = nu // 2
    out = np.zeros(nf)
    for f in range(nf):
        g = prof[f]
        best, jc = -1e30, mid
        for j in range(nu):
            if abs(j - mid) * step <= hw and g[j] > best:
                best, jc = g[j], j
        base = 1e30
        for j in range(nu):
            if abs(j - jc) * step <= hw and g[j] < base:
                base = g[j]
        sw, st = 0.0, 0.0
        for j in range(nu):
            if abs(j - jc) * step <= hw:
                sw += g[j] - base
                st += (g[j] - base) * j
        jc = int(np.round(st / sw)) if sw > 0 else jc
        acc = 0.0
        for k in range(1, int((hw + 2.0) / step) + 1):
            if jc + k > nu - 1 or jc - k < 0:
                break
            acc += k * step * (g[jc + k] - g[jc - k])
        out[f] = acc
    return out


@njit(cache=True)
def _arc_normal(x, y, px, py, qx, qy, hh):  # pragma: no cover - numba
    """Unit normal (on the chord's right side) of the arc through p -> q of height ``hh`` at the point of
    it nearest (x, y), and that point; ``(0, 0, x, y)`` for a degenerate chord."""
    dx, dy = qx - px, qy - py
    c = np.sqrt(dx * dx + dy * dy)
    if c < 1e-9:
        return 0.0, 0.0, x, y
    cnx, cny = dy / c, -dx / c
    if abs(hh) > 1e-3:
        a = 0.5 * c
        rad = (a * a + hh * hh) / (2.0 * abs(hh))
        off = hh - rad if hh > 0 else hh + rad
        ccx, ccy = 0.5 * (px + qx) + off * cnx, 0.5 * (py + qy) + off * cny
        ex, ey = x - ccx, y - ccy
        r = np.hypot(ex, ey)
        if r < 1e-9:
            return 0.0, 0.0, x, y
        nx, ny = ex / r, ey / r
        if nx * cnx + ny * cny < 0:
            nx, ny = -nx, -ny
        return nx, ny, ccx + ex / r * rad, ccy + ey / r * rad
    e = (x - px) * cnx + (y - py) * cny
    return cnx, cny, x - e * cnx, y - e * cny


@njit(cache=True)
def _centres(dark, pix, owner, p, q, h, hw, max_move, sx, sy, depth, out):  # pragma: no cover - numba
    """Each pixel moved along its arc's normal to the darkness centroid over ``+-hw`` px (three centroid
    steps from the darkest sample within ``max_move``; the window's least value subtracted), the second
    image ``(sx, sy, depth)`` taken out of the profile first; pixels whose centroid moves farther stay."""
    step = 0.5
    ns = int(np.ceil((max_move + hw + 1.0) / step))
    ts = np.empty(2 * ns + 1)
    vs = np.empty(2 * ns + 1)
    for j in range(2 * ns + 1):
        ts[j] = (j - ns) * step
    for i in range(pix.shape[0]):
        f = owner[i]
        x, y = pix[i, 0], pix[i, 1]
        out[i, 0], out[i, 1] = x, y
        nx, ny, _, _ = _arc_normal(x, y, p[f, 0], p[f, 1], q[f, 0], q[f, 1], h[f])
        if nx == 0.0 and ny == 0.0:
            continue
        for j in range(2 * ns + 1):
            vs[j] = bilinear(dark, x + ts[j] * nx, y + ts[j] * ny, False)
        g = _deghost(vs, sx * nx + sy * ny, depth, step) if depth > 0.0 else vs
        best, cen = -1e30, 0.0
        for j in range(2 * ns + 1):
            if abs(ts[j]) <= max_move and g[j] > best:
                best, cen = g[j], ts[j]
        ok = True
        for _ in range(3):
            base = 1e30
            for j in range(2 * ns + 1):
                if abs(ts[j] - cen) <= hw + 0.5 * step and g[j] < base:
                    base = g[j]
            sw, st = 0.0, 0.0
            for j in range(2 * ns + 1):
                if abs(ts[j] - cen) <= hw + 0.5 * step:
                    sw += g[j] - base
                    st += (g[j] - base) * ts[j]
            if sw <= 0.0:
                ok = False
                break
            cen = st / sw
            if abs(cen) > max_move:
                ok = False
                break
        if ok:
            out[i, 0], out[i, 1] = x + cen * nx, y + cen * ny


def _f64(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def film_centres(
    dark: np.ndarray,
    pix: np.ndarray,
    owner: np.ndarray,
    p: np.ndarray,
    q: np.ndarray,
    h: np.ndarray,
    film_width: float,
    second: SecondImage | None = None,
) -> np.ndarray:
    """The film pixels ``pix`` (n, 2; x, y px) moved across their films to the films' centre lines.

    ``dark`` (rows, cols) is the frame's darkness (films high, e.g. the flooding levels), ``owner`` (n,)
    the pixels' films, ``p, q`` (nf, 2) the films' ends and ``h`` (nf,) the heights of their arcs fitted to
    the pixels (positive to the right of ``p -> q``); ``film_width`` (px) sets the centroid's window (half
    a film width + 1 px either side); ``second`` the frame's second image (:func:`estimate_second_image`),
    taken out of each profile. A pixel whose centroid lies more than :data:`MAX_MOVE` px off stays put.
    """
    out = np.empty((pix.shape[0], 2))
    sx, sy, d = (second.dx, second.dy, second.depth) if second is not None else (0.0, 0.0, 0.0)
    _centres(
        np.ascontiguousarray(dark), _f64(pix), np.ascontiguousarray(owner, dtype=np.int64), _f64(p), _f64(q),
        _f64(h), 0.5 * float(film_width) + 1.0, MAX_MOVE, float(sx), float(sy), float(d), out,
    )  # fmt: skip
    return out


def centre_lines(
    dark: np.ndarray,
    pix: np.ndarray,
    owner: np.ndarray,
    p: np.ndarray,
    q: np.ndarray,
    h: np.ndarray,
    film_width: float,
    film_pair: np.ndarray,
    edge: np.ndarray | None = None,
) -> tuple[np.ndarray, SecondImage | None]:
    """The line pixels moved to their films' centres and the frame's second image (arguments as
    :func:`film_centres`; ``film_pair`` (nf, 2) the regions either side of each film, -1 outside).

    The lines along a region ``edge[label]`` (regions with no gas of their own: a wall's band, a pool, an
    oversize region) stay where they are: such a line is the edge of a dark area, not a film, and its
    darkness centroid lies inside the area, up to :data:`MAX_MOVE` px off the straight edge a wall is found
    by (:func:`~analysis.reconstruction.walls.find_walls`).
    """
    second = estimate_second_image(dark, pix, owner, p, q, h, film_width)
    moved = film_centres(dark, pix, owner, p, q, h, film_width, second)
    if edge is not None:
        still = ((film_pair >= 0) & edge[np.clip(film_pair, 0, edge.size - 1)]).any(axis=1)[owner]
        moved[still] = pix[still]
    return moved, second


def estimate_second_image(
    dark: np.ndarray,
    pix: np.ndarray,
    owner: np.ndarray,
    p: np.ndarray,
    q: np.ndarray,
    h: np.ndarray,
    film_width: float,
) -> SecondImage | None:
    """The second image of the frame's films, or None when they show once (arguments as :func:`film_centres`).

    Every film's mean profile across its arc (its pixels more than the profile's reach from its ends,
    at most :data:`MAX_PROFILE_FILMS` films) is symmetric about its centroid when the films show once;
    a second image makes it lean towards it, by an amount that varies with the film's direction. The
    shift (between :data:`MIN_SHIFT` and :data:`MAX_SHIFT` px, any direction) and depth (0.05-0.9) that
    leave the least asymmetry once taken out (:func:`_asymmetry`) are searched on a grid (7.5 degrees,
    0.5 px, depths 0.2-0.8 by 0.15), then refined three times by halving steps around the best; the
    frame has a second image when that leaves at most :data:`MAX_ASYMMETRY` of the asymmetry. The shift
    and depth are then searched again about that one, on the asymmetry measured past the second image
    (:data:`WIDE`) and the spread of the films' shapes (:data:`SHAPE_REACH`), each relative to its value
    at the first: where the two images merge, a film across the shift shows wider than one along it
    until the shift and depth are right, which the lean alone does not tell from a longer, fainter image.
    """
    step = 0.25
    hw = 0.5 * float(film_width) + 1.0
    reach = hw + MAX_SHIFT + 2.0
    margin = hw + 4.0
    chord = np.hypot(*(q - p).T)
    long = np.flatnonzero(chord >= 2.0 * margin + 3.0)  # films with pixels away from their ends
    if long.size < MIN_PROFILE_FILMS:
        return None
    if long.size > MAX_PROFILE_FILMS:
        long = long[np.linspace(0, long.size - 1, MAX_PROFILE_FILMS).astype(np.int64)]
    use = np.full(p.shape[0], -1, dtype=np.int64)
    use[long] = np.arange(long.size)
    prof, cnt = _profiles(
        np.ascontiguousarray(dark), _f64(pix), np.ascontiguousarray(owner, dtype=np.int64), _f64(p), _f64(q),
        _f64(h), use, reach, step, margin,
    )  # fmt: skip
    ok = cnt >= 3
    if ok.sum() < MIN_PROFILE_FILMS:
        return None
    d_ = (q - p)[long[ok]]
    c = np.hypot(*d_.T)
    normal = np.column_stack([d_[:, 1] / c, -d_[:, 0] / c])
    prof = prof[ok]
    base = _asymmetry(prof, normal, 0.0, 0.0, 0.0, step, hw)
    if base <= 0:
        return None
    # the direction the profiles lean to (least squares of each film's lean on its normal), then the shift's
    # length and the depth along it and near it
    lean = _lean(prof, step, hw)
    a, *_ = np.linalg.lstsq(normal, lean, rcond=None)
    if not np.isfinite(a).all() or not a.any():
        return None
    best = (base, 0.0, 0.0, 0.0)
    for ang in np.arctan2(a[1], a[0]) + np.deg2rad(np.arange(-15.0, 15.1, 7.5)):
        for ln in np.arange(MIN_SHIFT, MAX_SHIFT + 1e-9, 1.0):
            for d in (0.25, 0.5, 0.75):
                v = _asymmetry(prof, normal, ln * np.cos(ang), ln * np.sin(ang), d, step, hw)
                if v < best[0]:
                    best = (v, ln * np.cos(ang), ln * np.sin(ang), d)
    best = _refine(best, lambda x, y, d: _asymmetry(prof, normal, x, y, d, step, hw))
    merged = np.hypot(best[1], best[2]) <= MERGED_SHIFT * float(film_width)
    if best[3] <= 0.0 or best[0] > (MAX_MERGED_ASYMMETRY if merged else MAX_ASYMMETRY) * base:
        best = _merged_by_shape(prof, normal, step, hw, float(film_width))
        if best is None:
            return None
    # the shift and depth again, about the first, with the window reaching over the second image (a window
    # only as wide as the film trades a longer shift for a fainter image where the two images merge) and the
    # films' shapes made alike: where the images merge, the profile's lean alone leaves the shift's length and
    # the depth traded for each other, but a film across the shift shows wider than one along it until both
    # are right
    _, sx0, sy0, d0 = best
    ang0, ln0 = np.arctan2(sy0, sx0), np.hypot(sx0, sy0)
    reach = hw + SHAPE_REACH
    a0, s0 = _costs(prof, normal, sx0, sy0, d0, step, hw, WIDE, reach)

    def cost(x, y, d):
        a, s = _costs(prof, normal, x, y, d, step, hw, WIDE, reach)
        return a / max(a0, 1e-300) + s / max(s0, 1e-300)

    wide = (np.inf, 0.0, 0.0, 0.0)
    for ang in ang0 + np.deg2rad(np.arange(-15.0, 15.1, 7.5)):
        for ln in np.arange(max(MIN_SHIFT, ln0 - 1.5), min(MAX_SHIFT, ln0 + 1.5) + 1e-9, 0.5):
            for d in np.arange(0.2, 0.81, 0.1):
                v = cost(ln * np.cos(ang), ln * np.sin(ang), d)
                if v < wide[0]:
                    wide = (v, ln * np.cos(ang), ln * np.sin(ang), d)
    wide = _refine(wide, cost)
    return SecondImage(float(wide[1]), float(wide[2]), float(wide[3]), float(best[0] / base))


def _merged_by_shape(prof, normal, step, hw, film_width):
    """``(asymmetry, dx, dy, depth)`` of a second image merged with the first, found by the films' shapes where
    their lean alone does not tell it (1-2 px films, the images 2-2.5 px apart), or None.

    Searched where the films' widths follow their direction (:data:`MIN_WIDTH_ANISOTROPY`): the shift (every
    10 degrees, :data:`MIN_SHIFT`-:data:`MAX_SHIFT` px by 0.5 px) and depth (0.2-0.8) that leave the least of
    the asymmetry and the spread of the films' shapes (:func:`_costs`, each over its value with none taken
    out), refined as the first search is; kept where that shift lies within :data:`MERGED_SHIFT` film widths
    and leaves at most :data:`MAX_MERGED_SPREAD` of the spread. A photograph's own second image 4-5 px off
    (3-3.6 film widths) is the best there, and it is not a merged one.
    """
    if width_anisotropy(prof, normal, step, hw)[0] < MIN_WIDTH_ANISOTROPY:
        return None
    reach = hw + SHAPE_REACH
    a0, s0 = _costs(prof, normal, 0.0, 0.0, 0.0, step, hw, WIDE, reach)
    if a0 <= 0.0 or s0 <= 0.0:
        return None

    def cost(x, y, d):
        a, s = _costs(prof, normal, x, y, d, step, hw, WIDE, reach)
        return a / a0 + s / s0

    best = (np.inf, 0.0, 0.0, 0.0)
    for ang in np.deg2rad(np.arange(0.0, 360.0, 10.0)):
        for ln in np.arange(MIN_SHIFT, MAX_SHIFT + 1e-9, 0.5):
            for d in (0.2, 0.4, 0.6, 0.8):
                v = cost(ln * np.cos(ang), ln * np.sin(ang), d)
                if v < best[0]:
                    best = (v, ln * np.cos(ang), ln * np.sin(ang), d)
    _, sx, sy, d = _refine(best, cost)
    spread = _costs(prof, normal, sx, sy, d, step, hw, WIDE, reach)[1] / s0
    if np.hypot(sx, sy) > MERGED_SHIFT * film_width or spread > MAX_MERGED_SPREAD:
        return None
    return _asymmetry(prof, normal, sx, sy, d, step, hw), sx, sy, d


def _refine(best, cost):
    """``best`` (cost, dx, dy, depth) refined by halving steps of the shift and depth around it, ``cost(dx, dy,
    depth)`` the measure minimised."""
    for scale in (0.5, 0.25, 0.125, 0.0625):
        _, sx, sy, d = best
        for ddx in (-scale, 0.0, scale):
            for ddy in (-scale, 0.0, scale):
                for dd in (-0.2 * scale, 0.0, 0.2 * scale):
                    x, y, dn = sx + ddx, sy + ddy, min(max(d + dd, 0.05), 0.9)
                    if not MIN_SHIFT <= np.hypot(x, y) <= MAX_SHIFT:
                        continue
                    v = cost(x, y, dn)
                    if v < best[0]:
                        best = (v, x, y, dn)
    return best
