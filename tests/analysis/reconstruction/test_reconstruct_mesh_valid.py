"""A reconstructed frame is a valid FoamMesh (check(), areas, save/load), and bad input fails clearly."""

import numpy as np
import pytest

import foammesh as fm
from analysis import FrameError, SegmentationError, reconstruct, reconstruct_sequence
from analysis.reconstruction.synth import pixel_foam, render_foam


@pytest.fixture(scope="module")
def frame():
    mesh, size = pixel_foam(60, bubble_diameter=30.0, margin=10.0, seed=5)
    return mesh, render_foam(mesh, (size, size), seed=5)


def test_mesh_passes_check_and_tiles_the_foam(frame):
    truth, img = frame
    m = reconstruct(img)
    m.check(geometry=True)
    # the bubbles tile the foam: total area = container area less half the film band
    assert abs(m.bubble_areas()[m.bubble_ids()].sum() / truth.bubble_areas()[truth.bubble_ids()].sum() - 1) < 0.03
    assert (m.vertex_degrees()[m.vertex_ids()] <= 3).all()


def test_save_load_round_trip(frame, tmp_path):
    m = reconstruct(frame[1])
    p = fm.save(m, tmp_path / "frame.foam.npz")
    back = fm.load(p)
    assert np.array_equal(back.xy, m.xy) and np.array_equal(back.he_next, m.he_next)


def test_uniform_image_is_refused():
    with pytest.raises(SegmentationError, match="uniform"):
        reconstruct(np.full((64, 64), 0.5))


def test_no_bubble_is_refused():
    rng = np.random.default_rng(0)
    with pytest.raises(SegmentationError):
        reconstruct(rng.random((64, 64)) < 0.5)  # salt and pepper: no bubble, no film network


def test_missing_and_unreadable_files_are_named(tmp_path):
    with pytest.raises(FrameError, match="nope.png"):
        reconstruct(tmp_path / "nope.png")
    bad = tmp_path / "broken.png"
    bad.write_bytes(b"not a png")
    with pytest.raises(FrameError, match="broken.png"):
        reconstruct(bad)


def test_frames_of_different_sizes_are_refused(frame):
    img = frame[1]
    with pytest.raises(FrameError, match="size"):
        reconstruct_sequence([img, img[:-8, :-8]])
