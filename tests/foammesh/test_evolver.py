"""Surface Evolver relaxes the exported foam to the known equilibria (double bubble, honeycomb)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import foammesh as fm
from foammesh.evolver import write_evolver

SQUARES = [[(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (2, 0), (2, 1), (1, 1)]]


def _printf(name: str, expr: str) -> str:
    return f'printf "RESULT_{name} %.15g\\n", {expr}'


def _standard_double_bubble_length(area: float) -> tuple[float, float]:
    """Perimeter and outer radius of the standard double bubble of two equal areas.

    Three arcs meet at 120 degrees at two vertices; by symmetry the middle film is
    straight (length s). An outer arc leaves a vertex at 30 degrees to the
    perpendicular of the middle film, so its centre lies s / (2 sqrt 3) beyond the
    middle film and its radius is R = s / sqrt 3; it spans 240 degrees. Each
    bubble is the circle minus the 120-degree segment:
    A = R^2 (2 pi / 3 + sqrt(3) / 4), and the perimeter is 2 (4 pi / 3) R + sqrt(3) R.
    """
    R = np.sqrt(area / (2 * np.pi / 3 + np.sqrt(3) / 4))
    return (8 * np.pi / 3 + np.sqrt(3)) * R, R


def test_datafile_structure(tmp_path: Path) -> None:
    m = fm.from_polygons(SQUARES)
    fe = write_evolver(m, tmp_path / "db.fe", tension=2.0, segments_per_film=3, unit=1.0)
    text = fe.read_text()
    assert "STRING" in text and "SPACE_DIMENSION 2" in text
    sections = {name: [] for name in ("vertices", "edges", "faces", "bodies")}
    cur = None
    for line in text.splitlines():
        s = line.split("//")[0].strip()
        if s in sections:
            cur = s
        elif s and cur:
            sections[cur].append(s.split())
    assert len(sections["vertices"]) == 2 + 3 * 2  # foam vertices, then 2 interior points per film
    assert len(sections["edges"]) == 3 * 3
    assert all(e[3:] == ["tension", "2"] for e in sections["edges"])
    # Each face is a closed loop of oriented edges (head of each edge = tail of the next).
    ends = {int(e[0]): (int(e[1]), int(e[2])) for e in sections["edges"]}
    for f in sections["faces"]:
        seq = [ends[abs(int(x))] if int(x) > 0 else ends[abs(int(x))][::-1] for x in f[1:]]
        assert all(a[1] == b[0] for a, b in zip(seq, seq[1:] + seq[:1], strict=True))
    vols = [float(b[3]) for b in sections["bodies"]]
    assert np.allclose(vols, 1.0, rtol=1e-12)
    # The interior points lie on the arcs: each polygon is its bubble less the 3 inscribed
    # sub-segments R^2 (phi - sin phi) / 2 of its outer arc (the middle film is straight).
    chord, theta, _, _ = m.film_arcs()
    outer = int(np.argmax(np.abs(theta)))
    R = chord[outer] / (2 * np.sin(abs(theta[outer])))
    phi = 2 * abs(theta[outer]) / 3
    expected = 1.0 - 3 * R**2 * (phi - np.sin(phi)) / 2
    pts = {int(v[0]): (float(v[1]), float(v[2])) for v in sections["vertices"]}
    for f in sections["faces"]:
        ring = np.array([pts[ends[abs(int(x))][0 if int(x) > 0 else 1]] for x in f[1:]])
        shoelace = 0.5 * np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1])
        assert shoelace == pytest.approx(expected, rel=1e-12)  # counter-clockwise: positive


def test_refusals(tmp_path: Path) -> None:
    m = fm.from_polygons(SQUARES)
    with pytest.raises(ValueError, match="two sides"):
        write_evolver(m, tmp_path / "x.fe", segments_per_film=1)
    with pytest.raises(ValueError, match="tension"):
        write_evolver(m, tmp_path / "x.fe", tension=-1.0)
    with pytest.raises(ValueError, match="unit"):
        write_evolver(m, tmp_path / "x.fe", unit=0.0)
    assert not (tmp_path / "x.fe").exists()


def test_double_bubble_relaxes_to_the_standard_double_bubble(run_evolver, tmp_path: Path) -> None:
    m = fm.from_polygons(SQUARES)  # boundary free: a cluster of two unit areas in air
    fe = write_evolver(m, tmp_path / "db.fe", unit=1.0)
    cmds = ["g 10", "r", "g 10", "r", "g 10", "hessian", "hessian"]
    cmds += ["r", "hessian", "hessian"] * 3  # 128 edges per film, Newton-converged
    cmds += [_printf("L", "total_energy"), _printf("A1", "body[1].volume"), _printf("P1", "body[1].pressure")]
    cmds += [_printf("P2", "body[2].pressure")]
    res = run_evolver(fe, cmds)
    L, R = _standard_double_bubble_length(1.0)
    # Polygonal arcs with N edges exceed the circle by ~pi^2/(6 N^2) relative: ~1e-4 here.
    assert res["L"] == pytest.approx(L, rel=2e-4)
    assert res["L"] > L * (1 - 1e-9)  # the smooth standard double bubble is the minimum
    assert res["A1"] == pytest.approx(1.0, rel=1e-9)
    # Laplace: both bubbles are at the pressure tension / R of their outer arcs (relative to outside).
    assert res["P1"] == pytest.approx(1 / R, rel=2e-4)
    assert res["P2"] == pytest.approx(res["P1"], rel=1e-6)


def test_pinned_honeycomb_is_already_in_equilibrium(run_evolver, tmp_path: Path) -> None:
    # Straight films meeting at 120 degrees with equal pressures: Evolver finds nothing to lower.
    m = fm.honeycomb(4, 3)  # SI units, 5 mm bubbles, pinned container
    fe = write_evolver(m, tmp_path / "hc.fe", segments_per_film=2)  # default unit = mean diameter = 5 mm
    res = run_evolver(fe, ["g 20", "hessian", "hessian", _printf("L", "total_energy")])
    assert res["L"] * 5e-3 == pytest.approx(m.total_film_length(), rel=1e-9)


def test_perturbed_foam_relaxes_to_lower_length(run_evolver, tmp_path: Path) -> None:
    m = fm.voronoi_foam(30, seed=2)
    fe = write_evolver(m, tmp_path / "v.fe", segments_per_film=2)
    unit = float(np.sqrt(4 * np.nanmean(m.bubble_areas()) / np.pi))
    res = run_evolver(
        fe, [_printf("L0", "total_energy"), "g 50", _printf("L", "total_energy"), _printf("V", "body[3].volume")]
    )
    # Start: the exported polygon; a relaxed Voronoi foam is shorter but not by much.
    assert res["L0"] * unit == pytest.approx(m.total_film_length(), rel=1e-12)
    assert res["L"] < res["L0"]
    assert res["V"] * unit**2 == pytest.approx(m.bubble_areas()[m.bubble_ids()[2]], rel=1e-6)
