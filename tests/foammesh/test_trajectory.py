"""Trajectories: frames recorded by stable id survive T1s, round-trip through HDF5, refuse bad files."""

import numpy as np
import pytest

import foammesh as fm
from foammesh.trajectory import Trajectory, TrajectoryWriter


def run(path, n_frames=4):
    m = fm.voronoi_foam(60, seed=2)
    rng = np.random.default_rng(0)
    free = ~m.pinned
    events = []
    with TrajectoryWriter(path, meta={"period": 2.0, "active_bubbles": [5]}) as w:
        for k in range(n_frames):
            m.xy[free] += rng.normal(0, 1e-5, (free.sum(), 2))
            if k == 2:
                f = next(f for f in m.film_ids() if m.can_t1(f))
                ev = m.t1(f)
                events.append(ev)
                w.add_t1(ev, time=k * 0.5, cycle=k // 2, phase=0)
            w.append(m, time=k * 0.5, cycle=k // 2, phase=k % 4)
    return m, events


def test_round_trip_keeps_frames_ids_and_events(tmp_path):
    m, events = run(tmp_path / "t.h5")
    t = Trajectory.load(tmp_path / "t.h5")
    assert t.n_frames == 4
    assert t.vertex_xy[-1] == pytest.approx(m.xy)
    assert t.bubble_area[-1] == pytest.approx(m.bubble_areas())
    assert t.total_film_length[-1] == pytest.approx(m.total_film_length())
    bubbles, lengths = t.films(3)
    assert len(lengths) == m.n_films and (bubbles >= -1).all() and bubbles.max() < m.n_bubble_slots
    assert t.t1["film"].tolist() == [events[0].film]
    assert t.meta["period"] == 2.0 and t.meta["active_bubbles"] == [5]
    # A second save and load is lossless.
    t.save(tmp_path / "t2.h5")
    t2 = Trajectory.load(tmp_path / "t2.h5")
    for name in ("vertex_xy", "bubble_xy", "bubble_area", "film_bubbles", "film_offsets", "time", "phase"):
        assert np.array_equal(getattr(t, name), getattr(t2, name), equal_nan=True), name


def test_vertex_trajectories_are_continuous_through_a_t1(tmp_path):
    _, events = run(tmp_path / "t.h5")
    t = Trajectory.load(tmp_path / "t.h5")
    a, b = events[0].vertices
    jump = np.hypot(*(t.vertex_xy[2, [a, b]] - t.vertex_xy[1, [a, b]]).T)
    chord = np.hypot(*(t.vertex_xy[1, a] - t.vertex_xy[1, b]))
    # Each vertex moves by about half a chord times sqrt(2) (a 90 degree turn), not across the foam.
    assert (jump < 1.5 * chord).all()


def test_from_meshes_matches_the_writer(tmp_path):
    m = fm.voronoi_foam(30, seed=1)
    c = m.copy()
    c.xy[~c.pinned] *= 1.001
    t = Trajectory.from_meshes([m, c], [0.0, 1.0], meta={"units": "px", "y_axis": "down"})
    assert t.vertex_xy.shape == (2, m.xy.shape[0], 2)
    assert t.bubble_xy[1] == pytest.approx(c.bubble_centroids())
    assert t.meta["y_axis"] == "down"


def test_a_file_that_is_not_a_trajectory_is_named(tmp_path):
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    with pytest.raises(fm.FoamFormatError, match="bad.h5"):
        Trajectory.load(bad)
    import h5py

    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["x"] = [1, 2]
    with pytest.raises(fm.FoamFormatError, match="not a foammesh trajectory"):
        Trajectory.load(tmp_path / "other.h5")
