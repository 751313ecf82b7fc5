"""How the films' widths vary with their direction: the sign of a second image merged with the first.

A second image ``s`` px off at ``d`` times the first's depth, merged with it into one band, widens a film by
the shift's component across it: the band's variance across a film of normal ``n`` is the single film's plus
``d / (1 + d)^2 (s . n)^2``. So where every film shows twice the films' variances follow ``c0 + c1 cos 2 theta +
c2 sin 2 theta`` in the angle ``theta`` of their normals, widest across the shift; where they show once, their
widths do not depend on their direction. The amplitude ``hypot(c1, c2)`` over the scatter of the films about
that fit (:func:`width_anisotropy`) tells them apart where the profiles' lean does not (1-2 px films, the
images 2-2.5 px apart): measured on the films' mean profiles (:func:`~analysis.reconstruction.filmcentre.
estimate_second_image`), 24 single-film renders (films 1-6 px, 25-50 px per bubble) read 0.05-0.29, merged
renders 0.62-7.8 (their widest axis within 1-8 degrees of the rendered shift, 14-23 on the 1-2 px films
missed before), the development photographs 0.18-0.58 (their films' widths vary from film to film and their
own second image lies 4-5 px off).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: How far (px) past half a film width + 1 px a film's variance is taken (over its darkness above the
#: window's least value, about its centroid).
EXTRA = 2.0


@njit(cache=True)
def _variances(prof, step, hw, extra):  # pragma: no cover - numba
    """Per film (rows of ``prof``, samples ``step`` px apart, the arc at the middle), the variance (px^2) of
    its darkness above the window's least value over ``+-(hw + extra)`` px about its centroid (the window
    first about its darkest sample within ``hw`` px of the arc, then about the centroid); NaN where it
    holds no darkness."""
    nf, nu = prof.shape
    mid = nu // 2
    out = np.full(nf, np.nan)
    for f in range(nf):
        g = prof[f]
        best, c = -1e30, 0.0
        for j in range(nu):
            if abs(j - mid) * step <= hw and g[j] > best:
                best, c = g[j], (j - mid) * step
        for _ in range(2):
            base = 1e30
            for j in range(nu):
                if abs((j - mid) * step - c) <= hw + extra and g[j] < base:
                    base = g[j]
            sw, st = 0.0, 0.0
            for j in range(nu):
                u = (j - mid) * step
                if abs(u - c) <= hw + extra:
                    sw += g[j] - base
                    st += (g[j] - base) * u
            if sw <= 0.0:
                break
            c = st / sw
        if sw <= 0.0:
            continue
        sv = 0.0
        for j in range(nu):
            u = (j - mid) * step
            if abs(u - c) <= hw + extra:
                sv += (g[j] - base) * (u - c) ** 2
        out[f] = sv / sw
    return out


def width_anisotropy(prof: np.ndarray, normal: np.ndarray, step: float, hw: float) -> tuple[float, float]:
    """How much the films' widths follow their direction: the amplitude of ``cos 2 theta, sin 2 theta`` in a
    least-squares fit of the films' variances (px^2) on the angle of their normals, over the RMS scatter of
    the films about the fit; and the direction (radians, modulo pi) across which the films are widest.

    ``prof`` (films, samples) are the films' mean darkness profiles across their arcs (samples ``step`` px
    apart, the arc at the middle), ``normal`` (films, 2) their unit normals, ``hw`` (px) half a film width +
    1 px. Returns ``(0, 0)`` with fewer than 4 films or no scatter.
    """
    var = _variances(np.ascontiguousarray(prof, dtype=np.float64), float(step), float(hw), EXTRA)
    ok = np.isfinite(var)
    if ok.sum() < 4:
        return 0.0, 0.0
    th = 2.0 * np.arctan2(normal[ok, 1], normal[ok, 0])
    x = np.column_stack([np.ones(th.size), np.cos(th), np.sin(th)])
    c, *_ = np.linalg.lstsq(x, var[ok], rcond=None)
    scatter = float(np.sqrt(np.mean((var[ok] - x @ c) ** 2)))
    if not np.isfinite(c).all() or scatter <= 0.0:
        return 0.0, 0.0
    return float(np.hypot(c[1], c[2]) / scatter), float(0.5 * np.arctan2(c[2], c[1]) % np.pi)
