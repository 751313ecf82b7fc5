"""Frames up to 8192^2 px fit in memory: no full-size float64 copy of a frame on the way (tested small).

Measured at 8192^2 (a 2048^2 render of 5000 bubbles mirrored, 85000 bubbles, 16-bit PNG): ``foam
reconstruct`` peaked at 15.9 GB resident, 1.97 GB now, of which the overlay took 14 GB (a float64 RGBA
layer, 2 GB, and matplotlib's images of it); ``reconstruct_frame`` on the file 2.20 -> 1.94 GB (the frame
read as float64, 512 MB, then copied to float32). Here, at 1024^2: the frame is read as float32 with the
values its integer type gives (as the reconstruction reads it), and drawing an overlay allocates a few bytes per pixel (numpy's
allocations traced), the overlay showing the frame, the skeleton and the region left out.
"""

import tracemalloc

import imageio.v3 as iio
import numpy as np

from analysis.reconstruction.cli import draw_overlay
from analysis.reconstruction.frames import read_frame


def test_frames_are_read_as_float32_with_their_exact_levels(tmp_path):
    rng = np.random.default_rng(0)
    a16 = rng.integers(0, 65536, (64, 48), dtype=np.uint16)
    iio.imwrite(tmp_path / "g16.png", a16)
    g = read_frame(tmp_path / "g16.png", dtype=np.float32)  # as the reconstruction reads it
    assert g.dtype == np.float32 and g.shape == a16.shape
    assert np.array_equal(g, (a16 / 65535.0).astype(np.float32))
    rgb = rng.integers(0, 256, (64, 48, 3), dtype=np.uint8)
    iio.imwrite(tmp_path / "rgb.png", rgb)
    g = read_frame(tmp_path / "rgb.png", dtype=np.float32)
    assert g.dtype == np.float32
    assert np.allclose(g, rgb.astype(np.float64).mean(axis=2) / 255.0, atol=1e-6)


def test_an_overlay_costs_a_few_bytes_a_pixel(tmp_path):
    n = 1024
    yy, xx = np.mgrid[:n, :n]
    img = (0.5 + 0.4 * np.sin(xx / 9.0) * np.cos(yy / 7.0)).astype(np.float32)
    labels = 1 + (xx // 32) + (n // 32) * (yy // 32)
    labels[(xx % 32 == 0) | (yy % 32 == 0)] = 0  # the skeleton
    labels[:, :100] = -1  # outside the region
    labels = labels.astype(np.int32)
    draw_overlay(img[:64, :64], labels[:64, :64], tmp_path / "warm.png")  # matplotlib imported untraced
    tracemalloc.start()
    try:
        draw_overlay(img, labels, tmp_path / "o.png", title="a title")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 12 * n * n  # 32 bytes a pixel for the float64 RGBA layer alone before
    out = iio.imread(tmp_path / "o.png")
    assert out.shape == (n, n, 3)
    r, g, b = (out[..., c].astype(int) for c in range(3))
    line = (labels == 0) & (xx > 100) & (yy > 100)
    assert (r[line] > g[line] + 40).all()  # red skeleton
    assert (b[:, 20:80] > r[:, 20:80]).mean() > 0.9  # the region left out tinted blue
    cell = (labels > 0) & (yy > 100)
    assert (r[cell] == g[cell]).all() and (g[cell] == b[cell]).all()  # the frame, grey
    expect = np.clip(np.round((img - img.min()) * 255.0 / np.ptp(img)), 0, 255)
    assert np.abs(r[cell] - expect[cell]).max() <= 1
