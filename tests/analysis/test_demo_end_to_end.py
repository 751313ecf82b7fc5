"""``foam demo`` end to end on a small foam: the run's files and the summary's keys."""

import json

import pytest

pytest.importorskip("solvers.dynamics.simulation")

from foammesh.cli import main  # noqa: E402


def test_small_demo(tmp_path, capsys):
    out = tmp_path / "demo"
    args = [
        "demo",
        "--out",
        str(out),
        "--bubbles",
        "100",
        "--cycles",
        "2",
        "--record-every",
        "2",
        "--quiet",
        "--fraction",
        "1",
    ]  # a small amplitude: few T1s, a fast run
    assert main(args) == 0
    for name in ("trajectory.h5", "foam.vtkhdf", "initial.foam.npz", "final.foam.npz", "summary.json"):
        assert (out / name).is_file(), name
    s = json.loads((out / "summary.json").read_text())
    t1 = s["t1_per_cycle"]
    for key in ("reversible", "irreversible", "inflation", "deflation"):
        assert len(t1[key]) == 2
    # every T1 of a cycle is in its inflation or its deflation half, and reversible or not
    assert [a + b for a, b in zip(t1["inflation"], t1["deflation"], strict=True)] == t1["total"]
    assert [a + b for a, b in zip(t1["reversible"], t1["irreversible"], strict=True)] == t1["total"]
    assert len(s["swirl_flips_per_cycle"]) == 1
    assert len(s["energy_per_cycle"]) == 3 and s["energy_unit"] == "J"
    # a radial source in a 2-D incompressible foam: |u| falls off close to 1/r
    assert -1.6 < s["displacement_exponent"] < -0.5
    for f in ("fig2_displacement", "fig4_t1", "fig5_swirl", "fig6_energy"):
        assert f"figures/{f}.png" in s["figures"] and (out / "figures" / f"{f}.svg").is_file()
    assert "displacement exponent" in capsys.readouterr().out


def test_demo_rejects_bad_options(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--bubbles", "3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--bubbles 3" in err[0]
