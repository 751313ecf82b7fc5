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
  local pixel noise (measured per block of one bubble, :func:`noise_map`), so faint films
  count as film whatever their contrast, in a crop as in the full frame.

The local maxima/minima are square filters on a grid reduced by block extremes (an
eighth of the window), upsampled by repetition. Profiled on a 2048^2 frame of 5000 bubbles
(load ~14): the block reductions 0.5 s, the noise map's per-block quantiles 0.45 s of a
3.9 s reconstruction (scikit-image has no faster equivalent of either).
"""

from __future__ import annotations

import numpy as np

from analysis.reconstruction.imfilters import square_max, square_min


def block_reduce(a: np.ndarray, b: int, fn: str) -> np.ndarray:
    """``fn`` ("max" or "min") over ``b`` x ``b`` blocks, the ragged edge padded by repetition."""
    r, c = -(-a.shape[0] // b), -(-a.shape[1] // b)
    p = np.pad(a, ((0, r * b - a.shape[0]), (0, c * b - a.shape[1])), mode="edge")
    red = np.maximum.reduce if fn == "max" else np.minimum.reduce
    # rows of blocks first (contiguous), then the columns within each block
    return red(red(p.reshape(r, b, c * b), axis=1).reshape(r, c, b), axis=2)


def local_extreme(a: np.ndarray, window: float, fn: str) -> np.ndarray:
    """Maximum (``fn="max"``) or minimum (``"min"``) of ``a`` over about ``window`` px around each pixel."""
    b = max(1, int(window // 8))
    small = block_reduce(a, b, fn)
    size = max(3, int(round(window / b)) | 1)
    small = square_max(small, size) if fn == "max" else square_min(small, size)
    return np.repeat(np.repeat(small, b, axis=0), b, axis=1)[: a.shape[0], : a.shape[1]]


def noise_map(g: np.ndarray, window: float, smooth: float) -> np.ndarray:
    """Local standard deviation of the pixel noise of ``g`` after a Gaussian smoothing of ``smooth`` px.

    Immerkaer's Laplacian difference (zero on lines and edges that are straight over 3 px), whose
    smallest quarter of absolute values in each block of ``window`` px is a Gaussian's below
    0.3186 standard deviations; blocks are then combined by a maximum over three blocks, and the
    smoothing divides white noise by ``2 sqrt(pi) smooth``. Measured locally because the noise of a
    photograph is not uniform (saturated liquid is far smoother than the foam).
    """
    a = np.asarray(g, dtype=np.float32)
    lap = np.abs(a[:-2, :-2] + a[:-2, 2:] + a[2:, :-2] + a[2:, 2:] - 2 * (a[:-2, 1:-1] + a[2:, 1:-1] + a[1:-1, :-2]
                 + a[1:-1, 2:]) + 4 * a[1:-1, 1:-1])  # fmt: skip
    lap = np.pad(lap, 1, mode="edge")
    b = max(4, int(window))
    r, c = -(-lap.shape[0] // b), -(-lap.shape[1] // b)
    p = np.pad(lap, ((0, r * b - lap.shape[0]), (0, c * b - lap.shape[1])), mode="edge")
    q = np.percentile(p.reshape(r, b, c, b).transpose(0, 2, 1, 3).reshape(r, c, b * b), 25, axis=2)
    sig = square_max(q.astype(np.float32), 3) / np.float32(6.0 * 0.3186)
    if smooth > 0:
        sig = sig * np.float32(min(1.0, 1.0 / (2.0 * np.sqrt(np.pi) * smooth)))
    return np.repeat(np.repeat(sig, b, axis=0), b, axis=1)[: a.shape[0], : a.shape[1]]


#: Smallest local contrast (fraction of the local background brightness) that counts as a film nearby.
MIN_CONTRAST = 0.04


def brightness_threshold(g: np.ndarray, window: float, noise: np.ndarray) -> np.ndarray:
    """Per-pixel threshold: a quarter of the way from the local dark level to the local bright one, or the dark
    level where they differ by less than six noise levels or :data:`MIN_CONTRAST` (no film within ``window`` px)."""
    hi = local_extreme(g, window, "max")
    lo = local_extreme(g, window, "min")
    mid = lo + np.float32(0.25) * (hi - lo)
    films = hi - lo > np.maximum(np.float32(6.0) * noise, np.float32(MIN_CONTRAST * float(np.median(hi))))
    return np.where(films, mid, lo - np.float32(1e-6))


#: Faintest film counted (top-hat as a fraction of the local background brightness), whatever the noise.
MIN_FILM_CONTRAST = 0.01


def tophat_threshold(noise: np.ndarray) -> np.ndarray:
    """Per-pixel top-hat threshold: eight local noise levels (a noise-only top-hat is about two, its
    spread about one: six above it), at least :data:`MIN_FILM_CONTRAST`; units of the background-corrected
    image (interiors near 1). The floor matters where the noise is smoothed away (resampled images)."""
    return np.maximum(np.float32(8.0) * noise, np.float32(MIN_FILM_CONTRAST))
