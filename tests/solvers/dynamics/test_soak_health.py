"""The soak's checks on a small foam: four driven cycles stay finite, keep the passive bubbles' gas exactly,
keep the cycle-end line energy, hold their memory, and a run resumed from the middle cycle's checkpoint ends
bit for bit where the uninterrupted one does."""

from solvers.dynamics.bench_soak import soak


def test_four_cycles_pass_every_soak_check(tmp_path):
    res = soak(200, 4, tmp_path / "run", radius_change=None, progress=False)  # one bubble volume: cheap
    assert [r["cycle"] for r in res["per_cycle"]] == [1, 2, 3, 4]
    assert res["ok_finite"]
    assert res["gas_drift_max"] <= 1e-12 and res["ok_gas_conserved"]
    assert res["ok_energy_bounded"], res["energy_range_rel"]
    assert res["ok_memory_flat"], res["rss_mb_first_mid_last"]
    assert res["resume_differs_in"] == [] and res["ok_resume_identical"]


def test_resume_alongside_ends_where_the_uninterrupted_run_does(tmp_path):
    rows = []
    res = soak(120, 2, tmp_path / "run", radius_change=None, progress=False, resume_alongside=True,
               on_cycle=rows.append)  # fmt: skip
    assert [r["cycle"] for r in rows] == [1, 2] and res["resume_alongside"]
    assert res["resume_differs_in"] == [] and res["ok_resume_identical"]
