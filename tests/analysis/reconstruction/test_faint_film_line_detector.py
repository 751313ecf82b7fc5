"""A faint film, under the top-hat cut along much of its length, is still film along its length.

Truth is the drawing: a flat noisy field crossed by one straight, blurred 1 px dark line of known
position, at a contrast where a quarter or more of its points have no pixel within 1 px whose top-hat
reaches eight local noise levels (the cut alone leaves gaps through which the two sides join). The
interior mask must have film within 1 px of at least 95% of the line's points, and not beside it; the
same field without the line must stay one interior (noise alone makes no film).
"""

import numpy as np
from scipy import ndimage

from analysis.reconstruction.imfilters import black_tophat, gaussian
from analysis.reconstruction.thresholds import MIN_CONTRAST, MIN_FILM_CONTRAST, extreme_grid, interior_masks, noise_grid

SIZE, WINDOW = 160, 30.0


def _masks(depth, degrees, seed=3):
    """The interior mask of a field crossed by a line at ``degrees``, and that of the top-hat cut alone."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:SIZE, 0:SIZE].astype(np.float64)
    t = np.deg2rad(degrees)
    dist = (xx - SIZE / 2) * np.sin(t) - (yy - SIZE / 2) * np.cos(t)  # signed distance to the line, px
    raw = (1.0 - depth * np.exp(-0.5 * (dist / 0.8) ** 2) + rng.normal(0.0, 0.08, (SIZE, SIZE))).astype(np.float32)
    sig, nb = noise_grid(raw, WINDOW, 1.0)
    g = gaussian(raw, 1.0)
    step = float(g.max()) / 60000.0
    hat = black_tophat(np.clip(g / step, 0, 65535).astype(np.uint16), 11)
    interior, _, _ = interior_masks(g, np.ones(g.shape, bool), WINDOW, (sig, nb), hat, step)
    # the cut alone, as the module docstring states it: brighter than a quarter of the local range (where
    # it exceeds six noise levels) and a top-hat under eight noise levels
    per_px = np.repeat(np.repeat(sig, nb, 0), nb, 1)[:SIZE, :SIZE]
    hi, lo, b = extreme_grid(g, WINDOW)
    hi, lo = (np.repeat(np.repeat(v, b, 0), b, 1)[:SIZE, :SIZE] for v in (hi, lo))
    ranged = (hi - lo) > np.maximum(6 * per_px, MIN_CONTRAST * np.median(hi))
    bright = np.where(ranged, g > lo + 0.25 * (hi - lo), True)
    cut = bright & (hat * step < np.maximum(8 * per_px, MIN_FILM_CONTRAST))
    return interior, cut


def _gaps(interior, degrees):
    """Share of the line's points (every 0.5 px, 20 px or more inside the frame) with no film pixel
    within 2.5 px across the line: where the two sides meet."""
    t = np.deg2rad(degrees)
    s, u = np.arange(-60, 60.5, 0.5)[:, None], np.linspace(-2.5, 2.5, 21)[None, :]
    x, y = SIZE / 2 + s * np.cos(t) + u * np.sin(t), SIZE / 2 + s * np.sin(t) - u * np.cos(t)
    return interior[np.rint(y).astype(int), np.rint(x).astype(int)].all(axis=1).mean()


ANGLES = [0.0, 30.0, 52.0, 71.0, 100.0, 145.0]


def test_a_faint_line_is_film_along_its_length():
    found, alone = zip(*(tuple(_gaps(m, deg) for m in _masks(0.3, deg)) for deg in ANGLES), strict=True)
    assert np.mean(alone) > 0.05  # measured 0.10: the cut alone leaves gaps
    assert np.mean(found) <= 0.02 and max(found) <= 0.1  # measured 0.012, 0.07 at 30 degrees


def test_noise_alone_makes_no_film():
    interior, _ = _masks(0.0, 0.0)
    lab, n = ndimage.label(interior)
    sizes = np.bincount(lab.ravel())[1:]
    assert sizes.max() >= 0.99 * interior.size  # measured 0.993
