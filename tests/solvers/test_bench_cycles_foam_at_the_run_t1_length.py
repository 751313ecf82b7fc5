"""``foam bench cycles`` builds its foam with the run's T1 lengths and area spread, and reports how far the
deflation leaves each irreversible T1's new film from the threshold.

Invariants: a foam relaxed with threshold ``l_c`` has no interior film shorter than ``l_c`` (any such film is
flipped), and a film between an irreversible T1's gained faces at a cycle's end is at least ``l_c`` long
(a shorter one would have been flipped back, making the T1 reversible).
"""

import json

import pytest

from foammesh.cli import main
from solvers.dynamics.params import wet_t1_length


def test_wet_threshold_foam_and_new_film_margins(capsys):
    lc = wet_t1_length(0.09)  # 0.58 mm, 0.12 mean diameters of 5 mm: the borders at 9 % liquid
    argv = ["bench", "cycles", "--bubbles", "40", "--cycles", "2", "--radius-change", "1", "--period", "8",
            "--initial", "polydisperse", "--area-cv", "0.5", "--liquid-fraction", "0.09"]  # fmt: skip
    assert main(argv) == 0
    f = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert f["t1_length_m"] == lc and f["t1_new_length_m"] == 3 * lc and f["area_cv_target"] == 0.5
    assert f["initial_lengths_diameters"][-1] == 0.1 and lc > 0.1 * f["initial_diameter_m"]
    assert f["initial_fraction"][-1] == 0.0  # relaxed at l_c: no interior film below 0.1 D < l_c
    assert f["initial_area_cv"] == pytest.approx(0.5, rel=0.4)  # the drawn spread, not the default 0.8
    margins = f["t1_irreversible_new_film_deflated_m"]
    assert len(margins) == f["t1_irreversible"]
    assert all(m is None or m >= lc for m in margins)
