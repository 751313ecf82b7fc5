"""The solver's benchmarks keep their contract: the last line printed is one JSON object with the named keys."""

import json

import pytest

from foammesh.cli import main


@pytest.mark.parametrize(
    ("argv", "keys"),
    [
        (["bench", "forces", "--bubbles", "40", "--repeat", "3"], {"ns_per_film", "films"}),
        (["bench", "step", "--bubbles", "40"], {"jacobian_ms", "lu_ms", "solve_ms", "rate_ms", "unknowns"}),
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
    ids=["forces", "step", "relax", "coarsen", "step-both"],
)
def test_bench_prints_one_json_object_last(argv, keys, capsys):
    assert main(argv) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    figures = json.loads(last)
    assert keys <= set(figures)
    assert all(figures[k] > 0 for k in keys)
    if "gmres_rel_error" in figures:  # the iterative solve reaches the LU's solution
        assert figures["gmres_rel_error"] < 1e-8
