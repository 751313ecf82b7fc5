"""`foam reconstruct` writes complete outputs (meshes that load, VTK series, CSV tables, overlays,
the source frame list, cycle labels from --period), names a bad frame, and leaves nothing that
looks complete when it fails."""

import csv

import imageio.v3 as iio
import numpy as np
import pytest

import foammesh as fm
from analysis.reconstruction.cli import FRAMES_FILE, read_frame_list, register, run
from analysis.reconstruction.frames import FrameRef
from analysis.reconstruction.synth import pixel_foam, render_foam
from foammesh.trajectory import Trajectory


def _args(argv):
    import argparse

    p = argparse.ArgumentParser()
    register(p.add_subparsers())
    return p.parse_args(["reconstruct", *argv])


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    d = tmp_path_factory.mktemp("frames")
    mesh, size = pixel_foam(30, bubble_diameter=30.0, margin=12.0, seed=9)
    for k in range(3):
        m = mesh.copy()
        m.xy += k
        img = render_foam(m, (size + 6, size + 6), seed=k)
        iio.imwrite(d / f"f{k}.png", (img * 255).astype(np.uint8))
    return d, mesh


def test_outputs_are_complete_and_consistent(frames, tmp_path):
    d, mesh = frames
    out = tmp_path / "out"
    assert run(_args([str(d), "--out", str(out), "--workers", "1", "--period", "2", "--active", "50", "60"])) == 0
    for k in range(3):
        m = fm.load(out / "meshes" / f"frame_{k:05d}.foam.npz")
        assert m.n_bubbles == mesh.n_bubbles
        assert (out / "overlays" / f"frame_{k:05d}.png").exists()
    assert (out / "vtk" / "frames.pvd").exists() and len(list((out / "vtk").glob("*.vtu"))) == 3
    rows = list(csv.DictReader((out / "tracks.csv").read_text().splitlines()))
    ids = {r["bubble_id"] for r in rows if r["in_mesh"] == "1"}
    assert len(ids) == mesh.n_bubbles  # one id per bubble across the three frames
    assert list(csv.DictReader((out / "t1.csv").read_text().splitlines())) == []
    assert not (tmp_path / "out.partial").exists()
    # the source of every frame, for foam analyze's stroboscopic average of the photographs
    assert read_frame_list(out / FRAMES_FILE) == [FrameRef((d / f"f{k}.png").resolve()) for k in range(3)]
    # the quality report of each frame: scale, polarity, foam region, counts (truth: the drawn foam)
    q = list(csv.DictReader((out / FRAMES_FILE).read_text().splitlines()))
    a = mesh.bubble_areas()[mesh.bubble_ids()]
    d_true = float(np.median(np.sqrt(4 * a / np.pi)))
    for k, row in enumerate(q):
        m = fm.load(out / "meshes" / f"frame_{k:05d}.foam.npz")
        assert int(row["n_bubbles"]) == m.n_bubbles and int(row["n_vertices"]) == m.n_vertices
        assert abs(float(row["bubble_diameter_px"]) / d_true - 1) < 0.1 and row["films"] == "dark"
        assert row["scale_source"] == ("image" if k == 0 else "first frame") and int(row["rejected_border"]) > 0
    # --period 2 (s, 1 frame per s): frames 0, 1 are cycle 0 (inflation, deflation), frame 2 starts cycle 1
    traj = Trajectory.load(out / "trajectory.h5")
    assert traj.cycle.tolist() == [0, 0, 1] and traj.phase.tolist() == [0, 2, 0]
    assert traj.meta["period"] == 2.0 and traj.meta["active_xy"] == [50.0, 60.0]


def test_existing_output_and_bad_frames_fail_cleanly(frames, tmp_path):
    d, _ = frames
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises(SystemExit, match="already exists"):
        run(_args([str(d / "f0.png"), "--out", str(out)]))
    with pytest.raises(SystemExit, match="--period must be > 0"):
        run(_args([str(d / "f0.png"), "--out", str(tmp_path / "o1"), "--period", "0"]))
    with pytest.raises(SystemExit, match="missing.png"):
        run(_args([str(d / "missing.png"), "--out", str(tmp_path / "o2")]))
    blank = tmp_path / "blank.png"
    iio.imwrite(blank, np.full((64, 64), 128, np.uint8))
    with pytest.raises(SystemExit, match="blank.png.*uniform"):
        run(_args([str(d / "f0.png"), str(blank), "--out", str(tmp_path / "o3"), "--workers", "1"]))
    assert not (tmp_path / "o3").exists() and not (tmp_path / "o3.partial").exists()
