"""The solver's benchmarks keep their contract: the last line printed is one JSON object with the named keys."""

import json

import pytest

from foammesh.cli import main


@pytest.mark.parametrize(
    ("argv", "keys"),
    [
        (["bench", "forces", "--bubbles", "40", "--repeat", "3"], {"ns_per_film", "films"}),
        (
            ["bench", "step", "--bubbles", "40"],
            {"jacobian_ms", "lu_ms", "solve_ms", "rate_ms", "crossing_cpu_ms", "unknowns"},
        ),
        (["bench", "step", "--bubbles", "40", "--numbering", "seeds"], {"jacobian_ms", "lu_ms", "crossing_cpu_ms"}),
        (["bench", "relax", "--bubbles", "30"], {"wall_s", "newton_iterations", "energy", "bubbles"}),
        (
            ["bench", "coarsen", "--bubbles", "40", "--left", "0.8", "--no-progress"],
            {"wall_s", "t2_count", "bubbles_left", "mu2", "von_neumann_rel_error"},
        ),
        (
            ["bench", "step", "--bubbles", "40", "--solver", "both"],
            {"lu_ms", "ilu_ms", "gmres_solve_ms", "gmres_iterations", "gmres_rel_error"},
        ),
    ],
    ids=["forces", "step", "step-seeds", "relax", "coarsen", "step-both"],
)
def test_bench_prints_one_json_object_last(argv, keys, capsys):
    assert main(argv) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    figures = json.loads(last)
    if argv[1] == "coarsen":  # strict JSON (no NaN): a growth rate that cannot be fitted is null, with the reason
        json.loads(last, parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))
        assert (figures["growth_over_kappa"] is None) == bool(figures["growth_note"])
    assert keys <= set(figures)
    assert all(figures[k] > 0 for k in keys)
    if figures.get("lu_backend") == "pardiso":  # the heights' elimination is a part of the LU
        assert 0 < figures["reduce_cpu_ms"] < figures["lu_cpu_ms"]
    if "gmres_rel_error" in figures:  # the iterative solve reaches the LU's solution
        assert figures["gmres_rel_error"] < 1e-8


def test_bench_cycles_counts_t1s_by_class_and_pools_seeds(capsys):
    argv = ["bench", "cycles", "--bubbles", "40", "--cycles", "1", "--radius-change", "0.5", "--period", "8",
            "--seeds", "2"]  # fmt: skip
    assert main(argv) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    figures = json.loads(lines[-1])
    assert figures["t1_count"] == figures["t1_reversible"] + figures["t1_irreversible"]
    assert sum(figures["t1_per_cycle"]) == figures["t1_count"]
    assert [a + b for a, b in zip(figures["t1_inflation_per_cycle"], figures["t1_deflation_per_cycle"],
                                  strict=True)] == figures["t1_per_cycle"]  # fmt: skip
    assert figures["seeds"]["n"] == 2 and [r["seed"] for r in figures["runs"]] == [0, 1]
    assert figures["passive_gas_drift"] == 0.0  # a T1 moves films, never gas
    assert figures["relax_method"] == "newton"  # the default relaxation, recorded


def test_bench_cycles_initial_polydisperse_reports_its_foam(capsys):
    argv = ["bench", "cycles", "--bubbles", "30", "--cycles", "1", "--radius-change", "0.5", "--period", "8",
            "--initial", "polydisperse"]  # fmt: skip
    assert main(argv) == 0
    figures = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert figures["initial"] == "polydisperse" and figures["bubbles"] == 30
    assert figures["initial_area_cv"] > 0.4  # log-normal CV 0.8 drawn (a Lloyd foam's is ~0.3)
    assert figures["t1_count"] == figures["t1_reversible"] + figures["t1_irreversible"]
