"""VTK output read back by meshio and pyvista: sampled arcs keep the geometry, ids and counts survive."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest

import foammesh as fm
from foammesh import vtk


def _shoelace(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return float(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _inscribed_deficit(mesh: fm.FoamMesh, n: int) -> np.ndarray:
    """Area between each film's arc and its inscribed n-point polyline (closed form), signed like height."""
    chord, theta, _, _ = mesh.film_arcs()
    out = np.zeros_like(chord)
    curved = np.abs(theta) > 1e-12
    r = chord[curved] / (2 * np.abs(np.sin(theta[curved])))
    phi = 2 * np.abs(theta[curved]) / (n - 1)  # full angle of each sub-arc
    out[curved] = np.sign(theta[curved]) * (n - 1) * 0.5 * r**2 * (phi - np.sin(phi))
    return out


def _curved_foam() -> fm.FoamMesh:
    """A Voronoi foam with dead elements (T1s, a T2) and curved films."""
    m = fm.voronoi_foam(40, seed=3, boundary="pinned")
    done = 0
    for f in m.film_ids():
        if done < 5 and m.can_t1(int(f)):
            m.t1(int(f), length=0.2 * float(m.film_lengths()[f]))
            done += 1
    for b in np.flatnonzero(m.bubble_sides() == 3):
        try:
            m.t2(int(b))
            break
        except fm.T1Error:
            continue
    rng = np.random.default_rng(0)
    chord = m.film_arcs()[0]
    m.height[:] = np.where(m.he_origin[0::2] >= 0, rng.uniform(-0.08, 0.08, chord.size) * chord, 0.0)
    m.check(geometry=True)
    return m


def _expected_polygon_areas(m: fm.FoamMesh, n: int) -> np.ndarray:
    deficit = _inscribed_deficit(m, n)
    a = m.bubble_areas().copy()
    nb = m.n_bubble_slots
    for f in m.film_ids():
        left, right = m.he_bubble[2 * f], m.he_bubble[2 * f + 1]
        if left < nb:
            a[left] -= deficit[f]
        if right < nb:
            a[right] += deficit[f]
    return a


@pytest.mark.parametrize("n", [2, 5, 16])
def test_vtu_round_trip_geometry_and_ids(tmp_path: Path, n: int) -> None:
    m = _curved_foam()
    p = fm_write(m, tmp_path / "foam.vtu", n)
    r = meshio.read(p)
    kind = np.concatenate(r.cell_data["kind"])
    ids = np.concatenate(r.cell_data["id"])
    assert sorted(ids[kind == vtk.BUBBLE]) == m.bubble_ids().tolist()
    assert set(ids[kind == vtk.FILM]) == set(m.film_ids().tolist())
    assert np.sum(kind == vtk.FILM) == m.n_films * (n - 1)
    expected = _expected_polygon_areas(m, n)
    exact = m.bubble_areas()
    sides = m.bubble_sides()
    seen = 0
    for block, bid, area, ns in zip(
        r.cells, r.cell_data["id"], r.cell_data["area"], r.cell_data["n_sides"], strict=True
    ):
        if block.type != "polygon":
            assert block.type == "line"
            continue
        for conn, b, a, k in zip(block.data, bid, area, ns, strict=True):
            poly = r.points[conn, :2]
            assert a == exact[b] and k == sides[b]
            # The sampled polygon misses exactly the inscribed sub-segments of its arcs.
            assert _shoelace(poly) == pytest.approx(expected[b], rel=1e-9, abs=1e-12 * exact[b])
            assert abs(_shoelace(poly) - exact[b]) <= np.sum(np.abs(_inscribed_deficit(m, n))) + 1e-15
            assert len(conn) == k * (n - 1)
            seen += 1
    assert seen == m.n_bubbles
    # Pressure is the ideal gas law gas / (gap * area).
    pb = np.concatenate(r.cell_data["pressure"])[kind == vtk.BUBBLE]
    bb = ids[kind == vtk.BUBBLE]
    assert np.allclose(pb, m.gas[bb] / (m.gap * exact[bb]), rtol=1e-12)


def fm_write(m: fm.FoamMesh, p: Path, n: int) -> Path:
    out = vtk.write_vtk(m, p, points_per_film=n)
    assert out == p and p.exists()
    return p


def test_film_samples_lie_on_their_circle_and_carry_length_and_curvature() -> None:
    m = fm.from_polygons([[(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (2, 0), (2, 1), (1, 1)]])
    n = 9
    mm = vtk.to_meshio(m, n)
    kind = np.concatenate(mm.cell_data["kind"])
    lines = mm.cells[-1]
    assert lines.type == "line"
    fid = np.concatenate(mm.cell_data["id"])[kind == vtk.FILM]
    curv = np.concatenate(mm.cell_data["curvature"])[kind == vtk.FILM]
    length = np.concatenate(mm.cell_data["length"])[kind == vtk.FILM]
    for f in m.film_ids():
        segs = lines.data[fid == f]
        assert len(segs) == n - 1
        assert np.array_equal(segs[1:, 0], segs[:-1, 1])  # a connected polyline
        pts = mm.points[np.r_[segs[:, 0], segs[-1, 1]], :2]
        a, b = m.film_ends()[f]
        assert np.allclose(pts[0], m.xy[a]) and np.allclose(pts[-1], m.xy[b])
        k = curv[fid == f][0]
        lf = length[fid == f][0]
        poly_len = np.sum(np.hypot(*np.diff(pts, axis=0).T))
        if abs(k) < 1e-12:
            assert poly_len == pytest.approx(lf, rel=1e-12)
            continue
        # Circle through the samples: radius 1/|k|; chords of equal sub-arcs.
        R = 1 / abs(k)
        mid = 0.5 * (pts[0] + pts[-1])
        d = pts[-1] - pts[0]
        c = np.hypot(*d)
        normal = np.array([d[1], -d[0]]) / c  # right of a -> b
        sag = m.height[f]
        centre = mid + normal * (sag - np.sign(sag) * R)
        assert np.allclose(np.hypot(*(pts - centre).T), R, rtol=1e-10)
        sub = lf / (n - 1)
        assert poly_len == pytest.approx((n - 1) * 2 * R * np.sin(sub / (2 * R)), rel=1e-10)


def test_pyvista_grid_one_cell_per_bubble_and_film(tmp_path: Path) -> None:
    pv = pytest.importorskip("pyvista")
    m = _curved_foam()
    g = m.to_pyvista(points_per_film=7)
    assert isinstance(g, pv.UnstructuredGrid)
    kind = np.asarray(g.cell_data["kind"])
    assert np.sum(kind == vtk.BUBBLE) == m.n_bubbles and np.sum(kind == vtk.FILM) == m.n_films
    types = np.asarray(g.celltypes)
    assert set(types[kind == vtk.BUBBLE]) == {pv.CellType.POLYGON}
    assert set(types[kind == vtk.FILM]) == {pv.CellType.POLY_LINE}
    ids = np.asarray(g.cell_data["id"])
    expected = _expected_polygon_areas(m, 7)
    for i in np.flatnonzero(kind == vtk.BUBBLE)[:10]:
        pts = np.asarray(g.get_cell(int(i)).points)[:, :2]
        assert _shoelace(pts) == pytest.approx(expected[ids[i]], rel=1e-9)
    # pyvista reads the .vtu that write_vtk writes, with the same cell data.
    p = vtk.write_vtk(m, tmp_path / "f.vtu", points_per_film=7)
    r = pv.read(p)
    assert r.n_cells == m.n_bubbles + m.n_films * 6
    assert np.array_equal(np.sort(np.asarray(r.cell_data["id"])[np.asarray(r.cell_data["kind"]) == 0]), m.bubble_ids())


def test_mesh_methods_delegate() -> None:
    m = fm.honeycomb(2, 2)
    mm = m.to_meshio(points_per_film=3)
    assert isinstance(mm, meshio.Mesh)
    assert sum(len(b) for b in mm.cells if b.type == "polygon") == 4


def test_series_writer_pvd_complete_after_every_frame(tmp_path: Path) -> None:
    m = fm.from_polygons([[(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (2, 0), (2, 1), (1, 1)]])
    pvd = tmp_path / "out" / "run.pvd"
    times = [0.0, 0.5, 1.25]
    with vtk.SeriesWriter(pvd, points_per_film=5) as w:
        for i, t in enumerate(times):
            m.xy[:, 0] += 0.1
            w.write(m, t)
            # The collection on disk is valid and lists exactly the frames so far.
            root = ET.parse(pvd).getroot()
            assert root.tag == "VTKFile" and root.get("type") == "Collection"
            ds = root.find("Collection").findall("DataSet")
            assert [float(d.get("timestep")) for d in ds] == times[: i + 1]
            assert [d.get("file") for d in ds] == [f"run_{k:06d}.vtu" for k in range(i + 1)]
            assert all((pvd.parent / d.get("file")).exists() for d in ds)
    assert sorted(q.name for q in pvd.parent.iterdir()) == ["run.pvd"] + [f"run_{k:06d}.vtu" for k in range(3)]
    # Each frame holds the foam as it was: x shifted by 0.1 per frame.
    xs = [meshio.read(pvd.parent / f"run_{k:06d}.vtu").points[:, 0].min() for k in range(3)]
    assert np.allclose(np.diff(xs), 0.1)
    pv = pytest.importorskip("pyvista")
    reader = pv.get_reader(str(pvd))
    assert np.allclose(reader.time_values, times)
    reader.set_active_time_value(1.25)
    block = reader.read()
    assert block[0].n_cells == 2 + 3 * 4


def test_series_writer_refuses_bad_input(tmp_path: Path) -> None:
    m = fm.honeycomb(1, 1)
    with pytest.raises(ValueError, match="suffix"):
        vtk.SeriesWriter(tmp_path / "x.vtu")
    w = vtk.SeriesWriter(tmp_path / "s.pvd")
    w.write(m, 1.0)
    with pytest.raises(ValueError, match="increase"):
        w.write(m, 1.0)
    with pytest.raises(ValueError, match="finite"):
        w.write(m, float("nan"))
    w.close()
    with pytest.raises(ValueError, match="closed"):
        w.write(m, 2.0)
    assert len(ET.parse(tmp_path / "s.pvd").getroot().find("Collection")) == 1
    with pytest.raises(ValueError, match="suffix"):
        vtk.write_vtk(m, tmp_path / "x.vtk")
    with pytest.raises(ValueError, match="points_per_film"):
        vtk.to_meshio(m, 1)


def test_series_writer_in_the_background_writes_the_same_files(tmp_path: Path) -> None:
    out = {}
    for bg in (False, True):
        m = fm.voronoi_foam(20, seed=3)
        d = tmp_path / ("bg" if bg else "fg")
        w = vtk.SeriesWriter(d / "foam.pvd", background=bg)
        for k in range(3):
            w.write(m, float(k))
            m.xy[:] += 1e-4  # the foam moves on at once: the frame already taken must not see it
        w.close()
        out[bg] = {p.name: p.read_bytes() for p in sorted(d.iterdir())}
    assert out[True] == out[False] and len(out[True]) == 4


def test_series_writer_background_error_surfaces(tmp_path: Path, monkeypatch) -> None:

    def broken(m, path, compression):
        raise OSError(f"disk full writing {path.name}")

    monkeypatch.setattr(vtk, "_write_vtu", broken)
    w = vtk.SeriesWriter(tmp_path / "foam.pvd", background=True)
    w.write(fm.voronoi_foam(9, seed=1), 0.0)
    with pytest.raises(OSError, match="foam_000000.vtu"):
        w.flush()
