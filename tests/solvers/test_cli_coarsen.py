"""``foam simulate`` with a ``[coarsen]`` table: HDF5 + ParaView + T2 log, ``foam analyze`` draws the figures."""

import json

import pytest

from foammesh.cli import main
from foammesh.trajectory import Trajectory


@pytest.fixture()
def config(tmp_path, capsys):
    assert main(["simulate", "--example", "coarsen"]) == 0
    text = capsys.readouterr().out
    text = text.replace("n_bubbles = 300", "n_bubbles = 30").replace("duration = 2e5", "duration = 8e3")
    text = text.replace("record_every = 1e4", "record_every = 4e3").replace(
        "# step_fraction = 0.01", "step_fraction = 0.05"
    )
    p = tmp_path / "coarsen.toml"
    p.write_text(text)
    return p


def test_coarsening_run_end_to_end(config, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["simulate", str(config), "--out", str(out), "--no-progress"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["frames"] == 3 and summary["duration"] == pytest.approx(8e3)
    assert abs(summary["gas_drift"]) < 1e-12
    for f in ("trajectory.h5", "foam.vtkhdf", "coarsening.json", "initial.foam.npz", "final.foam.npz"):
        assert (out / f).exists(), f
    tr = Trajectory.load(out / "trajectory.h5")
    assert tr.meta["source"] == "coarsening" and tr.meta["params"]["permeability"] == 1e-3
    assert main(["analyze", str(out), "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["series"]["bubbles"][0] == 30 and s["t2_count"] == summary["t2_count"]
    assert len(s["figures"]) == 5 and all((out / "figures" / f).exists() for f in s["figures"])


def test_coarsen_table_refuses_bad_input(config, tmp_path):
    config.write_text(config.read_text().replace("duration = 8e3", "duration = 8e3\ndurashun = 1"))
    with pytest.raises(SystemExit, match="durashun"):
        main(["simulate", str(config), "--out", str(tmp_path / "o1"), "--no-progress"])
    config.write_text(config.read_text().replace("durashun = 1", "").replace("duration = 8e3", "duration = -1"))
    with pytest.raises(SystemExit, match="duration must be positive"):
        main(["simulate", str(config), "--out", str(tmp_path / "o2"), "--no-progress"])
    assert not (tmp_path / "o1").exists() and not (tmp_path / "o2").exists()  # refused before writing anything
