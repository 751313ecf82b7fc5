"""Real photographs (../shared/data, skipped where absent): a dry foam is reconstructed and tracked,
epithelium skeletons give meshes directly (the bubbly liquid's refusal: ``test_wet_foams_are_refused``)."""

from pathlib import Path

import numpy as np
import pytest

from analysis import reconstruct_frame, reconstruct_sequence

DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data"


def _files(name, pattern):
    files = sorted((DATA / name).glob(pattern))
    if not files:
        pytest.skip(f"real data {name} not available")
    return files


@pytest.fixture(scope="module")
def trackpy_seq():
    files = _files("trackpy-foam", "*.tif")
    # the region of interest leaves out the cell walls (x < 48, x > 735) and the liquid and band below
    return reconstruct_sequence(files, roi=(48, 0, 735, 640))


def test_trackpy_foam_bubbles_are_found_and_tracked_over_nine_frames(trackpy_seq):
    seq = trackpy_seq
    assert len(seq.meshes) == 9
    counts = [m.n_bubbles for m in seq.meshes]
    # by eye (overlays) nearly every whole bubble of the foam region gets a centroid: ~440 per frame
    # (the slivers between doubled film images, once counted as bubbles, are not)
    assert min(counts) >= 430 and max(counts) - min(counts) <= 20
    for m in seq.meshes:
        m.check(geometry=True)  # positive areas, no two films cross
        assert (m.vertex_degrees()[m.vertex_ids()] <= 3).all()
    full = np.isfinite(seq.trajectory.bubble_area).all(axis=0)
    assert full.sum() >= 0.9 * min(counts)  # the same ids in all nine frames
    # the foam drifts slowly: a tracked bubble moves by less than 2 px per frame
    step = np.hypot(*np.diff(seq.trajectory.bubble_xy[:, full], axis=0).T)
    assert np.median(step) < 2.0
    # no rearrangement is visible in these nine frames; the raw candidates (slivers between
    # doubled film images, the liquid region, flicker in the wet bottom row) are filtered out
    assert len(seq.events) <= 1


def test_forsys_skeletons_give_meshes_directly():
    files = _files("forsys-skeletons", "t_*.tif")
    res = reconstruct_frame(files[0], smooth=0.0, background=None)
    assert res.segmentation.films == "bright"
    # about 50 cells in the tissue; all whole cells (not the space around it) are in the mesh
    assert 40 <= res.mesh.n_bubbles <= 60
    res.mesh.check(geometry=True)  # t_0 had two arcs fitted across each other: flattened until they do not cross
    seq = reconstruct_sequence(files, smooth=0.0, background=None)
    assert all(m.n_bubbles >= 40 for m in seq.meshes)
    for m in seq.meshes:
        m.check(geometry=True)


def test_trackpy_films_are_not_read_as_doubled():
    # the photographs' films show once to the second image's estimate (filmcentre): the best second image there
    # is 4.8-6 px off (3.4-4.3 film widths, where a real one stands apart from the first), depth 0.15-0.25, and
    # leaves 0.48-0.76 of the profiles' asymmetry; one that far off leaves at most 0.07 on doubled renders
    files = _files("trackpy-foam", "*.tif")
    for f in files:
        assert reconstruct_frame(f, roi=(48, 0, 735, 640)).network.second_image is None
    assert reconstruct_frame(files[0]).network.second_image is None  # the whole frame, walls and liquid too
