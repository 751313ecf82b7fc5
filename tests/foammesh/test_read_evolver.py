"""Surface Evolver datafiles read into foams: exact arcs, target volumes, Laplace gas, round trips, clear refusals."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import foammesh as fm
from foammesh.evolver import read_evolver_data, write_evolver

# The unit disc cut by its vertical diameter and the radius to (1, 0): a half disc and two
# quarter discs, written as an Evolver user writes it, every film refined into two or
# four edges through points on the circle (3-4-5 triangles) or on the radii.
TRIPLE = """\
// Three bubbles in a unit disc: a half and two quarters (string model).
/* Films refined by hand:
   the radii into two edges, the arcs into three or four. */
STRING
SPACE_DIMENSION 2
PARAMETER small = 0.8   // target of the two quarter discs

vertices
1   0    0      // the centre, where three films meet
2   0    1
3   0   -1
4   1    0
5   0    0.5
6   0   -1/2
7   0.5  0
8  -0.6  0.8
9  -1    0
10 -0.6 -0.8
11  0.6  0.8
12  0.8  0.6
13  0.8 -0.6
14  0.6 -0.8

edges
1   1  5
2   5  2
3   1  6   tension 1
4   6  3
5   1  7   density 1
6   7  4
7   2  8
8   8  9
9   9 10
10 10  3
11  4 12
12 12 11
13 11  2
14  3 14
15 14 13
16 13  4

faces
1   7 8 9 10 -4 -3 1 2   color red
2   5 6 11 12 13 \\
    -2 -1
3   5 6 -16 -15 -14 -4 -3  // clockwise: its body takes it reversed

bodies
1   1   volume 1.6
2   2   volume small
3  -3   volume small
"""

AREAS = np.array([np.pi / 2, np.pi / 4, np.pi / 4])


def write(tmp_path: Path, text: str, name: str = "foam.fe") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def line_of(text: str, start: str) -> int:
    return next(i for i, s in enumerate(text.splitlines(), start=1) if s.startswith(start))


def test_refined_films_become_exact_arcs_and_the_gas_holds_the_target_volumes(tmp_path: Path) -> None:
    d = read_evolver_data(write(tmp_path, TRIPLE))
    m = d.mesh
    m.check(geometry=True)
    assert (m.n_vertices, m.n_films, m.n_bubbles, m.boundary) == (4, 6, 3, "free")
    assert d.vertex_ids == {1: 0, 2: 1, 3: 2, 4: 3} and d.bubble_ids == {1: 0, 2: 1, 3: 2}
    assert len(set(d.film_ids.values())) == 6 and d.film_ids[1] == d.film_ids[2] and d.film_ids[7] == d.film_ids[10]
    assert m.xy == pytest.approx(np.array([[0, 0], [0, 1], [0, -1], [1, 0]]), abs=1e-15)
    # Arcs through points on the unit circle: sagittas 1 (half circle over chord 2) and
    # 1 - 1/sqrt 2 (quarter over chord sqrt 2); radii straight. Areas are then exact.
    h = np.sort(np.abs(m.height))
    assert h == pytest.approx([0, 0, 0, 1 - 1 / np.sqrt(2), 1 - 1 / np.sqrt(2), 1], abs=1e-14)
    assert m.bubble_areas() == pytest.approx(AREAS, rel=1e-14)
    assert d.volumes == pytest.approx([1.6, 0.8, 0.8], rel=1e-15)
    # Laplace: every outer film has curvature 1 and the radii none: every bubble is 1 above outside.
    assert d.pressures == pytest.approx([1, 1, 1], rel=1e-12)
    assert m.gas[:3] == pytest.approx((fm.P_ATM + 1.0) * 1.0 * d.volumes, rel=1e-15)


def test_scale_tension_and_gap_give_si_units(tmp_path: Path) -> None:
    d = read_evolver_data(write(tmp_path, TRIPLE), scale=2e-3, tension=0.05, gap=1e-3, p_ext=1e5)
    m = d.mesh
    assert m.bubble_areas() == pytest.approx(AREAS * 4e-6, rel=1e-14)
    assert d.volumes == pytest.approx(np.array([1.6, 0.8, 0.8]) * 4e-6, rel=1e-15)
    assert d.pressures == pytest.approx(0.05 / 2e-3, rel=1e-12)  # lambda / R, R = 2 mm
    assert d.tension == 0.05 and m.gap == 1e-3 and m.p_ext == 1e5
    # At the target areas the ideal gas is at the Laplace pressure: the equilibrium of these films.
    assert m.gas[:3] / (m.gap * d.volumes) == pytest.approx(1e5 + 25.0, rel=1e-15)


def compare(m: fm.FoamMesh, r: fm.FoamMesh) -> None:
    for name in ("he_origin", "he_next", "he_prev", "he_bubble", "exterior", "pinned"):
        assert np.array_equal(getattr(r, name), getattr(m, name)), name
    assert r.xy == pytest.approx(m.xy, abs=1e-15 * np.abs(m.xy).max())
    assert r.height == pytest.approx(m.height, abs=1e-13 * m.film_arcs()[0].max())
    assert r.boundary == m.boundary


@pytest.mark.parametrize("segments", [2, 5])
@pytest.mark.parametrize(
    "make",
    [
        lambda: fm.voronoi_foam(40, seed=3, boundary="free", lloyd=1),
        lambda: fm.voronoi_foam(40, seed=4),
        lambda: fm.from_polygons([[(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (2, 0), (2, 1), (1, 1)]]),
    ],
)
def test_write_then_read_gives_the_same_foam(tmp_path: Path, make, segments: int) -> None:
    m = make()
    unit = 3e-3
    d = read_evolver_data(write_evolver(m, tmp_path / "w.fe", segments_per_film=segments, unit=unit), scale=unit)
    compare(m, d.mesh)
    assert d.volumes == pytest.approx(m.bubble_areas(), rel=1e-14)
    assert d.mesh.bubble_areas() == pytest.approx(m.bubble_areas(), rel=1e-12)


def test_dead_elements_are_left_out_and_the_rest_read_back(tmp_path: Path) -> None:
    m = fm.voronoi_foam(300, seed=11)
    b = next(int(b) for b in np.flatnonzero(m.bubble_sides() == 3) if not m.bubble(b).on_boundary)
    m.t2(b)
    d = read_evolver_data(write_evolver(m, tmp_path / "t2.fe", unit=1.0))
    m.compact()
    compare(m, d.mesh)


# (line replaced, its replacement, the message, the start of the line the error names)
BAD = [
    ("2   5  2", "2   5  99", "edge 2 refers to vertex 99, which is not defined", "2   5  99"),
    ("6   0   -1/2", "6   0   -1/two", "vertex 6: cannot read '-1/two'", "6   0"),
    ("1   7 8 9 10 -4 -3 1 2", "1   7 8 9 10 -3 -4 1 2", "face 1 does not close", "1   7 8"),
    ("2   2   volume small", "2   2", "body 2 has volume None", "2   2"),
    ("STRING", "SOAPFILM", "soapfilm", "SOAPFILM"),
    ("SPACE_DIMENSION 2", "SPACE_DIMENSION 3", "2D foams only", "SPACE_DIMENSION"),
    ("9   9 10", "9   9 10   constraint 1", "edge 9 has a constraint", "9   9 10"),
    ("3   5 6 -16", "3   -6 -5 -16", "face 3 does not close", "3   -6 -5"),
    (
        "2   5 6 11 12 13 \\\n    -2 -1",
        "2   7 8 9 10 -4 -3 1 2",
        "edge 7 is run the same way by faces 1 and 2",
        "7   2",
    ),
    ("16 13  4", "16 13  4  tension 2", "edge 16 has tension 2.0, edge 1 1.0", "16 13"),
    ("1   1   volume 1.6", "1   2   volume 1.6", "face 2 belongs to bodies 1 and 2", "2   2   volume"),
    ("12 12 11", "12 12 11 wobble 3", "unknown attribute 'wobble'", "12 12 11"),
]


@pytest.mark.parametrize(("old", "new", "msg", "at"), BAD, ids=[b[2][:24] for b in BAD])
def test_bad_files_name_the_file_line_and_element(tmp_path: Path, old: str, new: str, msg: str, at: str) -> None:
    text = TRIPLE.replace(old, new, 1)
    assert text != TRIPLE
    path = write(tmp_path, text, "bad.fe")
    with pytest.raises(fm.FoamFormatError) as err:
        fm.read_evolver(path)
    assert str(err.value).startswith(f"{path}:{line_of(text, at)}: ") and msg in str(err.value), str(err.value)


def test_a_vertex_of_four_films_and_a_dangling_edge_are_refused(tmp_path: Path) -> None:
    # Four squares around one corner: the centre joins four films.
    text = "STRING\nSPACE_DIMENSION 2\nvertices\n" + "".join(
        f"{i + 1} {x} {y}\n"
        for i, (x, y) in enumerate([(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1), (0, 2), (1, 2), (2, 2)])
    )
    edges = [(1, 2), (2, 3), (4, 5), (5, 6), (7, 8), (8, 9), (1, 4), (4, 7), (2, 5), (5, 8), (3, 6), (6, 9)]
    text += "edges\n" + "".join(f"{i + 1} {a} {b}\n" for i, (a, b) in enumerate(edges))
    text += "faces\n1 1 9 -3 -7\n2 2 11 -4 -9\n3 3 10 -5 -8\n4 4 12 -6 -10\nbodies\n"
    text += "".join(f"{i} {i} volume 1\n" for i in range(1, 5))
    with pytest.raises(fm.FoamFormatError, match=r"bad4\.fe:\d+: vertex 5 joins 4 edges"):
        fm.read_evolver(write(tmp_path, text, "bad4.fe"))
    dangling = TRIPLE.replace("16 13  4\n", "16 13  4\n17 13 1\n")
    with pytest.raises(fm.FoamFormatError, match="edge 17 belongs to no face"):
        fm.read_evolver(write(tmp_path, dangling, "dangling.fe"))


def test_fixed_vertices_make_a_container(tmp_path: Path) -> None:
    text = TRIPLE.replace("2   0    1\n", "2   0    1   fixed\n").replace("3   0   -1\n", "3   0   -1 fixed\n")
    text = text.replace("4   1    0\n", "4   1    0 fixed\n")
    m = fm.read_evolver(write(tmp_path, text))
    assert m.boundary == "pinned" and m.pinned.tolist() == [False, True, True, True]
    m.check()


def test_the_hand_written_file_is_one_evolver_runs(run_evolver, tmp_path: Path) -> None:
    fe = write(tmp_path, TRIPLE)
    res = run_evolver(
        fe, ["g 20", 'printf "RESULT_V3 %.15g\\n", body[3].volume', 'printf "RESULT_V1 %.15g\\n", body[1].volume']
    )
    assert res["V3"] == pytest.approx(0.8, rel=1e-6) and res["V1"] == pytest.approx(1.6, rel=1e-6)


def test_an_evolver_dump_of_the_double_bubble_reads_as_the_standard_double_bubble(run_evolver, tmp_path: Path) -> None:
    m = fm.from_polygons([[(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (2, 0), (2, 1), (1, 1)]])
    fe = write_evolver(m, tmp_path / "db.fe", unit=1.0)
    dump = tmp_path / "db.dmp"
    cmds = ["g 10", "r", "g 10", "r", "g 10", "hessian", "hessian"] + ["r", "hessian", "hessian"] * 2
    run_evolver(fe, [*cmds, f'dump "{dump}"'])
    d = read_evolver_data(dump)
    r = d.mesh
    r.check(geometry=True)
    assert (r.n_vertices, r.n_films, r.n_bubbles) == (2, 3, 2)
    # The standard double bubble of two unit areas: outer arcs of radius R, pressures 1/R, 120 degrees.
    R = np.sqrt(1 / (2 * np.pi / 3 + np.sqrt(3) / 4))
    assert d.volumes == pytest.approx([1, 1], rel=1e-12)
    assert d.pressures == pytest.approx(1 / R, rel=1e-3)  # arcs fitted to 32 edges per film
    assert r.total_film_length() == pytest.approx((8 * np.pi / 3 + np.sqrt(3)) * R, rel=1e-3)
    assert np.degrees(r.vertex_angles()[r.vertex_ids()]) == pytest.approx(120, abs=0.1)


def test_the_double_bubble_of_two_squares_reads_as_two_arcs_and_a_straight_film() -> None:
    # Two unit squares, target areas 1 (a datafile from outside the project, with a 'read'
    # section). The outer corners meet two edges each: each bubble's three outer sides are one
    # film, the circle through its four corners (centre half-way out, radius sqrt(1/2)).
    d = read_evolver_data(Path(__file__).parent / "data" / "double_bubble_2d.fe")
    m = d.mesh
    m.check(geometry=True)
    assert (m.n_vertices, m.n_films, m.n_bubbles) == (2, 3, 2)
    assert np.sort(np.abs(m.height)) == pytest.approx([0, 0.5 + np.sqrt(0.5), 0.5 + np.sqrt(0.5)], abs=1e-15)
    assert m.bubble_areas() == pytest.approx(3 * np.pi / 8 + 0.25, rel=1e-14)
    assert d.volumes == pytest.approx([1, 1]) and d.pressures == pytest.approx(np.sqrt(2), rel=1e-14)


def test_a_lone_bubble_with_no_junction_becomes_two_half_circles(tmp_path: Path) -> None:
    # Eight points on the unit circle, keywords in capitals, Windows line ends.
    ang = 2 * np.pi * np.arange(8) / 8
    lines = ["STRING", "SPACE_DIMENSION 2", "VERTICES"]
    lines += [f"{i + 1} {float(np.cos(a))!r} {float(np.sin(a))!r}" for i, a in enumerate(ang)]
    lines += ["EDGES"] + [f"{i + 1} {i + 1} {(i + 1) % 8 + 1}" for i in range(8)]
    lines += ["FACES", "1 " + " ".join(str(i + 1) for i in range(8)), "BODIES", "1 1 VOLUME 3"]
    d = read_evolver_data(write(tmp_path, "\r\n".join(lines) + "\r\n"))
    d.mesh.check(geometry=True)
    assert (d.mesh.n_vertices, d.mesh.n_films) == (2, 2)
    assert d.mesh.height == pytest.approx([1, 1], abs=1e-15)
    assert d.mesh.bubble_areas() == pytest.approx([np.pi], rel=1e-14) and d.pressures == pytest.approx([1.0])
