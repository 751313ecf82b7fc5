"""``foam simulate``: the example config runs, records HDF5 + ParaView, resumes to the same frames, refuses bad input."""

import json

import h5py
import numpy as np
import pytest

from foammesh.cli import main
from foammesh.trajectory import Trajectory


@pytest.fixture()
def config(tmp_path, capsys):
    assert main(["simulate", "--example"]) == 0
    text = capsys.readouterr().out
    text = text.replace("n_bubbles = 100", "n_bubbles = 12").replace('shape = "disk"', 'shape = "box"')
    text = text.replace("period = 32.0", "period = 3.0").replace("cycles = 2", "cycles = 1")
    p = tmp_path / "run.toml"
    p.write_text(text)
    return p


def test_simulate_example_records_and_resumes(config, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["simulate", str(config), "--out", str(out), "--no-progress"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["cycles"] == 1
    assert (out / "trajectory.h5").exists() and (out / "foam.vtkhdf").exists()
    assert (out / "initial.foam.npz").exists() and (out / "final.foam.npz").exists()
    t1 = Trajectory.load(out / "trajectory.h5")
    assert t1.n_frames == 4 and np.allclose(t1.time, [0, 1, 2, 3])
    config.write_text(config.read_text().replace("cycles = 1", "cycles = 2"))
    assert main(["simulate", str(config), "--out", str(out), "--resume", "--no-progress"]) == 0
    t2 = Trajectory.load(out / "trajectory.h5")
    assert t2.n_frames == 7 and np.array_equal(t2.vertex_xy[:4], t1.vertex_xy)
    with h5py.File(out / "foam.vtkhdf") as f:  # the ParaView series resumed with the trajectory: one frame a record
        assert np.allclose(f["VTKHDF/Steps/Values"][:], t2.time)


def test_simulate_refuses_unknown_parameter(config, tmp_path):
    config.write_text(config.read_text().replace("tension = 0.05", "tension = 0.05\nsurface_tenshun = 1"))
    with pytest.raises(SystemExit, match="surface_tenshun"):
        main(["simulate", str(config), "--out", str(tmp_path / "x"), "--no-progress"])


def test_a_reconstructed_foam_seeds_a_simulation(config, tmp_path, capsys):
    # A synthetic photograph -> reconstructed mesh (px) -> rescaled to metres -> relaxed and driven.
    import foammesh as fm
    from analysis import reconstruct
    from analysis.reconstruction.synth import pixel_foam, render_foam

    truth, size = pixel_foam(16, bubble_diameter=40.0, margin=12.0, seed=3)
    mesh = reconstruct(render_foam(truth, (size, size), seed=1))
    fm.save(mesh, tmp_path / "photo.npz")
    px = 5e-3 / 40.0  # metres per pixel: 40 px bubbles are 5 mm bubbles
    text = config.read_text().replace('builder = "voronoi"', 'builder = "file"\npath = "photo.npz"\nscale = 1.25e-4')
    text = "\n".join(line for line in text.splitlines() if not line.startswith(("n_bubbles", "seed", "shape", "lloyd")))
    text = "\n".join(line for line in text.splitlines() if not line.startswith(("boundary", "bubble_diameter")))
    config.write_text(text)
    out = tmp_path / "run"
    assert main(["simulate", str(config), "--out", str(out), "--no-progress"]) == 0
    traj = Trajectory.load(out / "trajectory.h5")
    assert traj.n_frames >= 2
    areas = traj.bubble_area[0][np.isfinite(traj.bubble_area[0])]
    # The reconstructed areas, rescaled, are the synthetic foam's 5 mm bubbles (to segmentation accuracy).
    assert np.median(areas) == pytest.approx(np.median(mesh.bubble_areas()) * px**2, rel=0.05)
    assert np.median(areas) == pytest.approx(np.pi * 5e-3**2 / 4, rel=0.25)
    with pytest.raises(SystemExit, match="scale"):
        config.write_text(text.replace("scale = 1.25e-4", "scale = -1"))
        main(["simulate", str(config), "--out", str(tmp_path / "bad"), "--no-progress"])


@pytest.mark.parametrize(
    ("edit", "named"),
    [
        ("fraction = 1.0", "fraction = 1.0\nradius_change = 1.0"),
        ('protocol = "ramp_hold"', 'protocol = "square"'),
    ],
)
def test_a_refused_drive_writes_nothing(config, tmp_path, edit, named):
    config.write_text(config.read_text().replace(edit, named))
    out = tmp_path / "refused"
    with pytest.raises(SystemExit, match=r"\[drive\]"):
        main(["simulate", str(config), "--out", str(out), "--no-progress"])
    assert not out.exists() or not any(out.iterdir())
