"""Sweeps on Dask: every point once, resume skips finished points, failures recorded, worker count irrelevant."""

from __future__ import annotations

import threading
from pathlib import Path

import pytest

from solvers.models.edge_model import simulate
from solvers.sweeps.runner import grid_points, random_points, read_results, run_point, sweep

CALLS: list[tuple[float, float]] = []
_LOCK = threading.Lock()


def ratio_model(a: float, b: float) -> dict[str, float]:
    """A closed-form model that fails (ZeroDivisionError) at b = 0."""
    with _LOCK:
        CALLS.append((a, b))
    return {"ratio": a / b, "product": a * b}


def _by_key(rows):
    return {r["key"]: {k: v for k, v in r.items() if k != "seconds"} for r in rows}


def test_grid_is_the_cartesian_product_and_samples_are_seeded():
    pts = grid_points({"a": [1, 2, 3], "b": [0.5, 1.0]}, fixed={"c": 7})
    assert len(pts) == 6 and pts[1] == {"c": 7, "a": 1, "b": 1.0}
    space = {"x": {"uniform": [0.0, 1.0]}, "k": {"randint": [2, 4]}, "s": {"choice": ["u", "v"]}}
    one, two = random_points(space, 50, seed=5), random_points(space, 50, seed=5)
    assert one == two
    assert all(0 <= p["x"] < 1 and p["k"] in (2, 3, 4) and p["s"] in ("u", "v") for p in one)
    with pytest.raises(ValueError, match="unknown distribution 'normal'"):
        random_points({"x": {"normal": [0, 1]}}, 3)


def test_failing_point_is_recorded_and_the_rest_complete(tmp_path):
    out = tmp_path / "ratio.csv"
    res = sweep(ratio_model, grid={"a": [1.0, 3.0], "b": [0.0, 2.0, 4.0]}, out=out, n_workers=2, processes=False,
                progress=False)  # fmt: skip
    assert (res.n_ok, res.n_failed) == (4, 2)
    rows = read_results(out)
    assert len(rows) == 6
    for r in rows:
        if r["b"] == 0:
            assert r["status"] == "failed" and r["error"].startswith("ZeroDivisionError")
            assert "ratio" not in r
        else:
            assert r["status"] == "ok" and r["ratio"] == r["a"] / r["b"] and r["product"] == r["a"] * r["b"]


def test_resume_runs_only_the_points_not_finished(tmp_path):
    out = tmp_path / "resume.csv"
    CALLS.clear()
    sweep(ratio_model, grid={"a": [1.0, 2.0], "b": [1.0, 0.0]}, out=out, n_workers=1, processes=False, progress=False)
    assert len(CALLS) == 4
    CALLS.clear()
    res = sweep(ratio_model, grid={"a": [1.0, 2.0, 5.0], "b": [1.0, 0.0]}, out=out, n_workers=1, processes=False,
                retry_failed=False, progress=False)  # fmt: skip
    assert sorted(CALLS) == [(5.0, 0.0), (5.0, 1.0)]  # finished and failed points were skipped
    assert (res.n_skipped, res.n_ok, res.n_failed) == (4, 1, 1)
    CALLS.clear()
    sweep(ratio_model, grid={"a": [1.0, 2.0, 5.0], "b": [1.0, 0.0]}, out=out, n_workers=1, processes=False,
          progress=False)  # fmt: skip
    assert sorted(CALLS) == [(1.0, 0.0), (2.0, 0.0), (5.0, 0.0)]  # only the failed ones are retried
    rows = read_results(out)
    assert len(rows) == 6 and len({r["key"] for r in rows}) == 6  # a retried point replaces its row


def test_results_do_not_depend_on_the_number_of_workers(tmp_path):
    grid = {"amplitude": [2.0, 4.0], "seed": [0, 1]}
    fixed = {"n_bubbles": 40, "n_cycles": 3, "steps_per_cycle": 20}
    tables = []
    for workers in (1, 2):
        out = tmp_path / f"w{workers}.csv"
        sweep(simulate, grid=grid, fixed=fixed, out=out, n_workers=workers, processes=False, progress=False)
        tables.append(_by_key(read_results(out)))
    assert tables[0] == tables[1]
    assert all(r["status"] == "ok" and r["flips_total"] > 0 for r in tables[0].values())


def test_bad_sweeps_are_refused_before_running(tmp_path):
    with pytest.raises(ValueError, match="reserved"):
        sweep(ratio_model, grid={"a": [1.0], "status": [1]}, out=tmp_path / "x.csv", progress=False)
    with pytest.raises(ValueError, match="exactly one"):
        sweep(ratio_model, out=tmp_path / "x.csv", progress=False)
    with pytest.raises(ValueError, match="cannot be imported"):
        sweep("solvers.nothing_here:f", grid={"a": [1]}, out=tmp_path / "x.csv", progress=False)


def _spec(tmp_path, text):
    p = tmp_path / "spec.toml"
    p.write_text(text)
    return p


def test_spec_with_a_bad_key_names_it_and_the_allowed_values(tmp_path):
    from solvers.sweeps.cli import load_spec, model_of

    with pytest.raises(SystemExit, match=r"unknown key 'gird' in .*; allowed: cluster, figure, fixed, grid, model"):
        load_spec(_spec(tmp_path, 'model = "edge_model"\n[gird]\nseed = [0]\n'))
    with pytest.raises(SystemExit, match=r"unknown key 'workers' in \[cluster\].*allowed: n_workers, processes"):
        load_spec(_spec(tmp_path, 'model = "edge_model"\n[grid]\nseed = [0]\n[cluster]\nworkers = 2\n'))
    spec = load_spec(_spec(tmp_path, 'model = "edge_model"\n[grid]\namplitud = [1.0]\n'))
    with pytest.raises(SystemExit, match=r"model 'edge_model' has no parameter 'amplitud'; allowed: n_bubbles, .*amp"):
        model_of(spec)
    with pytest.raises(SystemExit, match=r"unknown model 'edge'; allowed: edge_model"):
        model_of(load_spec(_spec(tmp_path, 'model = "edge"\n[grid]\nseed = [0]\n')))


def test_foam_sweep_runs_a_spec_and_draws_its_figure(tmp_path, capsys):
    from foammesh.cli import main

    spec = _spec(
        tmp_path,
        f'model = "{__name__}:ratio_model"\n[fixed]\na = 2.0\n[grid]\nb = [1.0, 2.0, 4.0]\n'
        '[cluster]\nn_workers = 1\nprocesses = false\n[figure]\nx = "b"\ny = "ratio"\n',
    )
    out = tmp_path / "table.csv"
    assert main(["sweep", str(spec), "--out", str(out), "--no-progress"]) == 0
    rows = read_results(out)
    assert sorted(r["ratio"] for r in rows) == [0.5, 1.0, 2.0]
    assert (tmp_path / "table.png").stat().st_size > 0
    assert "3 points, 0 already done, 3 ok, 0 failed" in capsys.readouterr().out


def test_sweep_cut_while_writing_resumes_and_reruns_the_cut_point(tmp_path):
    out = tmp_path / "cut.csv"
    grid = {"a": [1.0, 2.0, 3.0], "b": [2.0]}
    sweep(ratio_model, grid=grid, out=out, n_workers=1, processes=False, progress=False)
    text = out.read_text()
    out.write_text(text[: text.rstrip("\n").rfind(",")])  # the last row loses its end
    CALLS.clear()
    res = sweep(ratio_model, grid=grid, out=out, n_workers=1, processes=False, progress=False)
    assert (res.n_skipped, res.n_ok) == (2, 1) and len(CALLS) == 1
    rows = read_results(out)
    assert sorted(r["ratio"] for r in rows) == [0.5, 1.0, 1.5]


def test_sweep_on_an_existing_scheduler(tmp_path):
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, processes=False, dashboard_address=":0") as cluster:
        res = sweep(ratio_model, grid={"a": [1.0, 4.0], "b": [2.0]}, out=tmp_path / "s.csv",
                    scheduler=cluster.scheduler_address, progress=False)  # fmt: skip
    assert res.n_ok == 2
    assert sorted(r["ratio"] for r in res.rows()) == [0.5, 2.0]


def test_random_sample_runs_each_distinct_point_once(tmp_path):
    space = {"a": {"choice": [1.0, 2.0]}, "b": {"uniform": [1.0, 2.0]}}
    res = sweep(ratio_model, sample=space, n_samples=6, seed=1, out=tmp_path / "r.csv", n_workers=1,
                processes=False, progress=False)  # fmt: skip
    drawn = random_points(space, 6, seed=1)
    assert res.n_ok == len({(p["a"], p["b"]) for p in drawn})
    assert sorted(r["ratio"] for r in res.rows()) == sorted({p["a"] / p["b"] for p in drawn})


EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.mark.parametrize("spec", sorted(EXAMPLES.glob("sweep_*.toml")), ids=lambda p: p.name)
def test_example_spec_is_valid_and_its_first_point_runs(spec):
    from solvers.sweeps.cli import load_spec, model_of

    s = load_spec(spec)
    func = model_of(s)
    point = grid_points(s["grid"], s.get("fixed"))[0] if "grid" in s else None
    assert point is not None, "the example specs are grids"
    if s["model"] == "dynamics":
        pytest.skip("a full dynamic run takes minutes; the spec and its parameters are checked")
    row = run_point(func, point)
    assert row["status"] == "ok", row["error"]
    for fig in s.get("figure", []):
        assert fig["x"] in point and (fig["y"] in row or fig["y"] in point)
        assert "hue" not in fig or fig["hue"] in row or fig["hue"] in point


def echo_model(a: float) -> dict[str, float]:
    return {"a": a, "twice": 2 * a}


def liar_model(a: float) -> dict[str, float]:
    return {"a": a + 1.0}


def test_a_model_may_echo_its_parameters_but_not_contradict_them():
    assert run_point(echo_model, {"a": 1.5}) | {"seconds": 0} == {
        "key": '{"a": 1.5}', "status": "ok", "error": "", "seconds": 0, "a": 1.5, "twice": 3.0,
    }  # fmt: skip
    row = run_point(liar_model, {"a": 1.5})
    assert row["status"] == "failed" and "'a' clashes" in row["error"]
