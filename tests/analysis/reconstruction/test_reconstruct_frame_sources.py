"""Frames are read from folders, multi-page TIFFs, colour images and animations alike."""

import imageio.v3 as iio
import numpy as np
import pytest
import tifffile

from analysis.reconstruction.frames import FrameError, list_frames, read_frame
from analysis.reconstruction.synth import pixel_foam, render_foam


@pytest.fixture(scope="module")
def stack():
    mesh, size = pixel_foam(12, bubble_diameter=24.0, margin=8.0, seed=2)
    return [(render_foam(mesh, (size, size), seed=k) * 255).astype(np.uint8) for k in range(3)]


def test_folder_multipage_tiff_colour_and_animation_give_the_same_frames(stack, tmp_path):
    (tmp_path / "dir").mkdir()
    for k, a in enumerate(stack):
        iio.imwrite(tmp_path / "dir" / f"{k:03d}.png", a)
    tifffile.imwrite(tmp_path / "stack.tif", np.stack(stack), photometric="minisblack")
    iio.imwrite(tmp_path / "rgb.png", np.repeat(stack[0][..., None], 3, axis=2))
    iio.imwrite(tmp_path / "anim.gif", np.stack(stack), loop=0)
    ref = [a / 255.0 for a in stack]
    for src in ("dir", "stack.tif", "anim.gif"):
        refs = list_frames(tmp_path / src)
        assert len(refs) == 3
        for r, a in zip(refs, ref, strict=True):
            assert np.allclose(read_frame(r), a, atol=1.5 / 255)
    assert np.allclose(read_frame(tmp_path / "rgb.png"), ref[0], atol=1.5 / 255)


def test_empty_folder_and_unknown_format_are_named(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(FrameError, match="empty"):
        list_frames(tmp_path / "empty")
    (tmp_path / "x.xyz").write_text("?")
    with pytest.raises(FrameError, match="x.xyz"):
        list_frames(tmp_path / "x.xyz")
