"""The stroboscopic forward average of an experiment's own frames (the paper's Fig. 1d) on frames
of known pixel values, through `foam analyze`, and the trajectory panels Fig. 2a and Fig. 4d."""

import json
import shutil

import imageio.v3 as iio
import numpy as np
import pytest

from analysis.measure import figures
from analysis.measure.strobe import frames_strobe
from analysis.reconstruction.cli import FRAMES_FILE, read_frame_list, write_frame_list
from analysis.reconstruction.frames import FrameError
from foammesh.cli import main

SHAPE = (6, 8)


def _pattern(k):
    """Frame ``k``: pixel (r, c) holds 3 k + r + 2 c (uint8), so every average is known."""
    r, c = np.mgrid[: SHAPE[0], : SHAPE[1]]
    return (3 * k + r + 2 * c).astype(np.uint8)


def _write_frames(d, n):
    d.mkdir(exist_ok=True)
    paths = []
    for k in range(n):
        paths.append(d / f"f{k:03d}.png")
        iio.imwrite(paths[-1], _pattern(k))
    return paths


def _mean(frames):
    return np.mean([_pattern(k) for k in frames], axis=0) / 255.0


def test_forward_average_of_the_first_frames_of_successive_cycles(tmp_path):
    paths = _write_frames(tmp_path, 13)
    cycle = np.array([-1, 0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3])  # samples 1, 4, 7, 10 and the closing 12
    first, last = frames_strobe(paths, cycle, window=2)
    np.testing.assert_array_equal(first.frames, [1, 4])
    np.testing.assert_array_equal(last.frames, [10, 12])
    np.testing.assert_array_equal(last.cycles, [3, 4])  # the closing frame ends cycle 3: it starts "cycle 4"
    np.testing.assert_allclose(first.image, _mean([1, 4]), rtol=0, atol=1e-15)
    np.testing.assert_allclose(last.image, _mean([10, 12]), rtol=0, atol=1e-15)
    # the paper's window of 5 cycles: here all five samples, one window
    (only,) = frames_strobe(paths, cycle)
    np.testing.assert_array_equal(only.frames, [1, 4, 7, 10, 12])
    np.testing.assert_allclose(only.image, _mean([1, 4, 7, 10, 12]), rtol=0, atol=1e-15)


def test_unreadable_or_mismatched_frame_is_named(tmp_path):
    paths = _write_frames(tmp_path, 7)
    cycle = np.array([0, 0, 0, 1, 1, 1, 1])  # samples 0, 3, 6
    paths[1].write_bytes(b"not a png")  # not a stroboscopic sample: never read
    assert len(frames_strobe(paths, cycle)) == 1
    paths[3].write_bytes(b"not a png")
    with pytest.raises(FrameError, match="f003.png"):
        frames_strobe(paths, cycle)
    iio.imwrite(paths[3], np.zeros((5, 5), np.uint8))
    with pytest.raises(FrameError, match="f003.png.*size"):
        frames_strobe(paths, cycle)
    with pytest.raises(FrameError, match="6 source frames for a trajectory of 7"):
        frames_strobe(paths[:6], cycle)


def test_frame_list_round_trip_and_relative_paths(tmp_path):
    from analysis.reconstruction.frames import FrameRef

    refs = [FrameRef(tmp_path / "a.png"), FrameRef(tmp_path / "stack.tif", 3)]
    write_frame_list(tmp_path / FRAMES_FILE, refs)
    assert read_frame_list(tmp_path / FRAMES_FILE) == refs
    (tmp_path / "rel.csv").write_text("frame,path,index\n0,frames/x.png,\n")
    assert read_frame_list(tmp_path / "rel.csv") == [FrameRef(tmp_path / "frames" / "x.png")]
    (tmp_path / "bad.csv").write_text("frame,name\n0,x\n")
    with pytest.raises(FrameError, match="bad.csv"):
        read_frame_list(tmp_path / "bad.csv")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, make_synthetic):
    """A reconstructed-like run (pixels, image rows down) with its source frames in frames.csv."""
    d = tmp_path_factory.mktemp("recon")
    traj, _, _ = make_synthetic(n_bubbles=40, n_cycles=2, y_axis="down")
    traj.meta["units"] = "px"
    traj.save(d / "trajectory.h5")
    paths = _write_frames(d / "frames", traj.n_frames)
    from analysis.reconstruction.frames import FrameRef

    write_frame_list(d / FRAMES_FILE, [FrameRef(p) for p in paths])
    return d, traj


def test_analyze_draws_the_experiment_strobe(run_dir, monkeypatch):
    d, traj = run_dir
    seen = []
    draw = figures.fig_frames_strobe
    monkeypatch.setattr(figures, "fig_frames_strobe", lambda w, out: seen.extend(w) or draw(w, out))
    assert main(["analyze", str(d), "--quiet"]) == 0
    s = json.loads((d / "summary.json").read_text())
    # 2 cycles of 16 frames: first frames 0 and 16, and the closing frame 31
    assert s["frames_strobe"] == [{"frames": [0, 16, 31], "cycles": [0, 1, 2], "mode": "mean"}]
    (w,) = seen
    np.testing.assert_allclose(w.image, _mean([0, 16, 31]), rtol=0, atol=1e-15)
    for name in ("figS_strobe_frames", "figS_strobe", "fig2_displacement", "fig4_t1"):
        for ext in ("png", "svg"):
            assert f"figures/{name}.{ext}" in s["figures"]
            assert (d / "figures" / f"{name}.{ext}").stat().st_size > 1000


def test_analyze_names_an_unreadable_frame(run_dir, tmp_path, capsys):
    d, _ = run_dir
    bad = tmp_path / "run"
    shutil.copytree(d, bad, ignore=shutil.ignore_patterns("figures", "summary.json", "frames"))
    paths = _write_frames(bad / "frames", 32)
    from analysis.reconstruction.frames import FrameRef

    write_frame_list(bad / FRAMES_FILE, [FrameRef(p) for p in paths])
    paths[16].write_bytes(b"\x89PNG broken")
    assert main(["analyze", str(bad), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "f016.png" in err[0]
    write_frame_list(bad / FRAMES_FILE, [FrameRef(p) for p in paths[:5]])
    assert main(["analyze", str(bad), "--quiet"]) == 2
    assert "gives 5 frames" in capsys.readouterr().err
    assert not (bad / "summary.json").exists()


def test_fig4d_picks_a_t1_with_its_four_bubbles(make_synthetic, tmp_path):
    from analysis.measure.displacement import to_y_up
    from analysis.measure.pipeline import measure

    traj, mesh, _ = make_synthetic(n_bubbles=40, n_cycles=1)
    res = measure(traj, mesh, progress=False)
    ex = figures.t1_example(res)
    # the first scripted event: t = 2 s, a frame time (every 2 s): before it frame 0, at it frame 1
    assert ex["event"] == 0 and ex["frames"] == (0, 1)
    np.testing.assert_array_equal(ex["ids"], [1, 2, 3, 4])  # lost (1, 2), gained (3, 4)
    np.testing.assert_allclose(ex["xy"], to_y_up(traj.bubble_xy[[0, 1]][:, [1, 2, 3, 4]], "up"))
    # the other event of that cycle's frame 1 at the same place: none (the next ones are later)
    assert len(ex["others"]) == 0
    for f in (figures.fig2_displacement, figures.fig4_t1):
        for p in f(res, tmp_path):
            assert p.stat().st_size > 1000
    res["t1_raw"] = {k: v[:0] for k, v in traj.t1.items()}  # no event: the panel says so
    assert figures.t1_example(res) is None
