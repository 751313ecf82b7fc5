"""Reading foam photographs: image files, folders of them, multi-page TIFFs and videos.

Every frame becomes a 2D float image in [0, 1] (colour is averaged to grey).
A frame is referred to by a :class:`FrameRef` (a file and, for stacks and
videos, a page), so that frames can be listed first and read later in worker
processes. :func:`detect_polarity` tells dark films on a bright background
(transmission) from bright films on a dark background.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import imageio.v3 as iio
import numpy as np
import tifffile

from analysis.reconstruction.imfilters import square_max, square_min

IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp")
VIDEO_SUFFIXES = (".mp4", ".avi", ".mov", ".mkv", ".gif", ".webm")


class FrameError(ValueError):
    """A frame that cannot be read or is not a usable image (the message names the file)."""


@dataclass(frozen=True)
class FrameRef:
    """One frame: a file and the page (multi-page TIFF) or frame (video) index in it, or None."""

    path: Path
    index: int | None = None

    @property
    def name(self) -> str:
        """A short name: the file stem and, for stacks, the page number."""
        return self.path.stem if self.index is None else f"{self.path.stem}_{self.index:05d}"


def _n_pages(path: Path) -> int:
    try:
        with tifffile.TiffFile(path) as tf:
            return len(tf.pages)
    except Exception as exc:  # tifffile raises several types for damaged files
        raise FrameError(f"{path}: not a readable TIFF ({exc})") from exc


def list_frames(sources: str | Path | Sequence[str | Path]) -> list[FrameRef]:
    """The frames of ``sources``, in order.

    Each source is an image file, a folder (its image files, sorted by name), a
    multi-page TIFF (one frame per page) or a video (one frame per video frame).
    Raises :class:`FrameError` naming a missing file, an empty folder or an unknown format.
    """
    if isinstance(sources, (str, Path)):
        sources = [sources]
    refs: list[FrameRef] = []
    for src in sources:
        p = Path(src)
        if p.is_dir():
            files = sorted(q for q in p.iterdir() if q.suffix.lower() in IMAGE_SUFFIXES)
            if not files:
                raise FrameError(f"{p}: folder holds no PNG/TIFF/JPEG image")
            refs.extend(list_frames(files))
        elif not p.exists():
            raise FrameError(f"{p}: no such file")
        elif p.suffix.lower() in (".tif", ".tiff"):
            n = _n_pages(p)
            refs.extend([FrameRef(p)] if n == 1 else [FrameRef(p, i) for i in range(n)])
        elif p.suffix.lower() in VIDEO_SUFFIXES:
            try:
                n = sum(1 for _ in iio.imiter(p))
            except Exception as exc:
                raise FrameError(f"{p}: not a readable video ({exc})") from exc
            refs.extend(FrameRef(p, i) for i in range(n))
        elif p.suffix.lower() in IMAGE_SUFFIXES:
            refs.append(FrameRef(p))
        else:
            raise FrameError(f"{p}: unknown image format {p.suffix!r}")
    return refs


def to_grey(image: np.ndarray, *, name: str = "image", dtype: Any = np.float64, copy: bool = True) -> np.ndarray:
    """A 2D float image in [0, 1] (``dtype``, float64 by default) from a grey, RGB or RGBA array of any
    numeric type; a new array unless ``copy=False`` and ``image`` is already one of ``dtype`` within [0, 1].

    Integer images are scaled by their type's range, floats are kept (clipped to [0, 1]
    only if already within a tolerance of it, else rescaled by min/max). Raises
    :class:`FrameError` for a non-2D/3D array or one with non-finite values.
    """
    a = np.asarray(image)
    if a.ndim == 3 and a.shape[2] in (3, 4):
        scale = np.iinfo(a.dtype).max if np.issubdtype(a.dtype, np.integer) else 1.0
        # the mean in float32 for a float32 result (exact sums of 8- and 16-bit channels): no float64 frame
        acc = np.float32 if np.dtype(dtype) == np.float32 else np.float64
        g = a[..., :3].mean(axis=2, dtype=acc).astype(dtype, copy=False)
    elif a.ndim == 2:
        scale = np.iinfo(a.dtype).max if np.issubdtype(a.dtype, np.integer) else 1.0
        g = a.astype(dtype, copy=copy)
    else:
        raise FrameError(f"{name}: expected a 2D grey or RGB image, got an array of shape {a.shape}")
    if scale != 1.0:
        g /= scale
    lo, hi = float(g.min()), float(g.max())  # NaN and inf show in the extremes
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise FrameError(f"{name}: image holds non-finite values")
    if g is a and lo >= 0.0 and hi <= 1.0:
        return g
    if g is a:
        g = g.copy()
    if lo < -1e-6 or hi > 1 + 1e-6:
        if hi > lo:
            g -= lo
            g /= hi - lo
        else:
            g[...] = 0.0
    return np.clip(g, 0.0, 1.0, out=g)


def read_frame(ref: FrameRef | str | Path, *, dtype: Any = np.float64) -> np.ndarray:
    """The frame ``ref`` as a grey float image in [0, 1] (``dtype``); :class:`FrameError` names the file on failure.

    The reconstruction reads float32, as it works in it (:func:`analysis.reconstruction.segment.segment`):
    float64 was a needless full-size copy, 512 MB of an 8192^2 frame's 2.2 GB peak."""
    if not isinstance(ref, FrameRef):
        ref = FrameRef(Path(ref))
    p = ref.path
    if not p.exists():
        raise FrameError(f"{p}: no such file")
    try:
        if p.suffix.lower() in (".tif", ".tiff"):
            a = tifffile.imread(p, key=0 if ref.index is None else ref.index)
        elif ref.index is not None:
            a = iio.imread(p, index=ref.index)
        else:
            a = iio.imread(p)
    except Exception as exc:
        raise FrameError(f"{p}: cannot read frame{'' if ref.index is None else f' {ref.index}'} ({exc})") from exc
    if a.ndim == 3 and a.shape[0] in (3, 4) and a.shape[2] not in (3, 4):
        a = np.moveaxis(a, 0, -1)  # planar TIFF
    return to_grey(a, name=str(p) if ref.index is None else f"{p} frame {ref.index}", dtype=dtype)


def iter_frames(refs: Iterable[FrameRef]) -> Iterable[tuple[FrameRef, np.ndarray]]:
    """Yield ``(ref, image)`` for each frame, checking that all frames have one size."""
    shape: tuple[int, ...] | None = None
    first: FrameRef | None = None
    for ref in refs:
        img = read_frame(ref)
        if shape is None or first is None:
            shape, first = img.shape, ref
        elif img.shape != shape:
            raise FrameError(f"{ref.path}: frame size {img.shape} differs from {shape} of {first.path}")
        yield ref, img


def _tail(a: np.ndarray) -> float:
    """The 99th percentile of ``a`` (a top-hat: the films' side of the few percent of film pixels)."""
    return float(np.percentile(a, 99))


def detect_polarity(grey: np.ndarray) -> str:
    """``"dark"`` if the films are darker than the bubbles, else ``"bright"``.

    Films are the thin minority phase. In a 2D image they are what a small black (dark
    films) or white (bright films) top-hat picks out: the mean black top-hat over 5 px is
    2.0x the white one on the development foam and 0.08x on the bright membranes of a
    tissue, whatever the illumination (a slow gradient, the light falling to a fifth across
    the frame, changes neither). Faint films (1 px wide, blurred, in noise: the mean black
    top-hat only 1.22-1.26x the white one, the rest is the noise inside the bubbles) are a
    few percent of the pixels, so where the means are within 30% of each other the tails
    decide: the 99th percentile of the black top-hat is 1.76x the white one on such films
    (rendered 120-bubble foams, 34 px bubbles, blur 0.8 px, noise 0.04, gradient 0.35),
    0.56x with the contrast inverted. Where those are within 30% too, and for 1D input,
    the histogram decides: the bubble interiors set the median, and the films make the
    longer tail on their side of it (an illumination gradient widens both tails: it read
    those 1 px films as bright).
    """
    g = np.asarray(grey, dtype=np.float32)
    if g.ndim == 2 and min(g.shape) >= 16:
        # Full-resolution tiles, not a strided subsample: a stride wider than the films aliases them away
        # (a 4096^2 frame of 3 px films, read every 4th pixel, came out "bright").
        rows = (max(0, g.shape[0] // 4 - 256), max(0, 3 * g.shape[0] // 4 - 256))
        cols = (max(0, g.shape[1] // 4 - 256), max(0, 3 * g.shape[1] // 4 - 256))
        tiles = [g] if max(g.shape) <= 1024 else [g[r : r + 512, c : c + 512] for r in rows for c in cols]
        # square_max/square_min give scipy.ndimage.grey_closing/grey_opening's values at a third of the cost
        hats = [(square_min(square_max(t, 5), 5) - t, t - square_max(square_min(t, 5), 5)) for t in tiles]
        for stat in (np.mean, _tail):
            black = float(np.mean([stat(b) for b, _ in hats]))
            white = float(np.mean([stat(w) for _, w in hats]))
            if black > 1.3 * white:
                return "dark"
            if white > 1.3 * black:
                return "bright"
    lo, med, hi = np.percentile(g[:: max(1, g.shape[0] // 512)] if g.ndim == 2 else g, [1, 50, 99])
    return "dark" if med - lo >= hi - med else "bright"
