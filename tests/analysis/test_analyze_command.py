"""``foam analyze`` on a synthetic run whose answers are known, and its errors on bad input."""

import json

import numpy as np
import pytest

import foammesh as fm
from foammesh.cli import main

KEYS = {
    "t1_per_cycle",
    "displacement_exponent",
    "swirl_flips_per_cycle",
    "energy_per_cycle",
    "non_closing_median_per_cycle",
    "swirl_correlation_length_diameters_per_cycle",
    "msd",
    "polydispersity",
}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, make_synthetic):
    d = tmp_path_factory.mktemp("run")
    traj, mesh, _ = make_synthetic(n_bubbles=60, n_cycles=2)
    traj.save(d / "trajectory.h5")
    fm.save(mesh, d / "initial.foam.npz")
    return d


def test_analyze_writes_figures_and_known_summary(run_dir, capsys):
    assert main(["analyze", str(run_dir), "--quiet"]) == 0
    out = run_dir
    s = json.loads((out / "summary.json").read_text())
    assert set(s) >= KEYS
    # scripted T1s: one reversible pair per cycle, one irreversible event in cycle 0
    assert s["t1_per_cycle"]["reversible"] == [2, 2]
    assert s["t1_per_cycle"]["irreversible"] == [1, 0]
    # the vertices follow the potential flow: |u| ~ 1/r far from the source
    assert s["displacement_exponent"] == pytest.approx(-1.0, abs=0.05)
    # the loops' lock-in sense and their enclosed-area sign agree everywhere
    assert s["swirl_area_sign_agreement"] == 1.0
    assert s["swirl_flips_per_cycle"] == [0]
    for name in ("fig2_displacement", "fig4_t1", "fig5_swirl", "fig5c_swirl_cycles", "fig6_energy", "figS_msd",
                 "figS_structure"):  # fmt: skip
        for ext in ("png", "svg"):
            assert (out / "figures" / f"{name}.{ext}").stat().st_size > 1000
    assert "displacement exponent" in capsys.readouterr().out


def test_image_coordinates_give_the_same_swirl_map(make_synthetic):
    from analysis.measure.swirl import trajectory_swirl

    up, _, sense = make_synthetic(n_bubbles=40, n_cycles=1)
    down, _, _ = make_synthetic(n_bubbles=40, n_cycles=1, y_axis="down")
    s_up, s_down = trajectory_swirl(up)["swirl"], trajectory_swirl(down)["swirl"]
    np.testing.assert_array_equal(s_up, s_down)
    assert len(np.unique(s_up[s_up != 0])) == 2


def test_not_a_run_directory(tmp_path, capsys):
    assert main(["analyze", str(tmp_path)]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a run directory" in err[0]
    (tmp_path / "trajectory.h5").write_text("not hdf5")
    assert main(["analyze", str(tmp_path)]) != 0
    assert "trajectory" in capsys.readouterr().err
    assert main(["analyze", str(tmp_path / "missing")]) != 0


def test_report_of_a_run_too_small_for_the_displacement_fit_says_so(tmp_path):
    from analysis.measure.pipeline import report

    s = {"n_cycles": 1, "n_frames": 33, "n_vertices": 38, "mean_bubble_diameter": 4.7e-3, "units": "m",
         "displacement_exponent": None, "displacement_exponent_stderr": None,
         "t1_per_cycle": {"reversible": [0], "irreversible": [13], "inflation": [8], "deflation": [5]},
         "swirl_flips_per_cycle": [], "energy_unit": "J", "energy_per_cycle": [1.0, 0.98],
         "energy_relative_change": -0.02, "figures": []}  # fmt: skip
    assert "displacement exponent not fitted" in report(s, tmp_path)
