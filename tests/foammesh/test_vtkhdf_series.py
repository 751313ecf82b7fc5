"""The one-file VTKHDF series read back by VTK's own reader: every frame is the mesh it was written from
(points on the films' exact arcs, cells by id, the mesh's areas and pressures), across a T1 and a T2; each
topology is stored once; a file cut back and continued reads as the one written straight through."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

import foammesh as fm
from foammesh import vtk as fvtk
from foammesh.arcs import sample_arc
from foammesh.vtkhdf import VTKHDFWriter

vtk = pytest.importorskip("vtk")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

if (vtk.vtkVersion.GetVTKMajorVersion(), vtk.vtkVersion.GetVTKMinorVersion()) < (9, 3):
    pytest.skip("VTK reads transient VTKHDF from 9.3 on", allow_module_level=True)

N = 6  # samples per film


def _frames() -> list[fm.FoamMesh]:
    """Six frames of a curved pinned foam: moves, a T1 (same counts, new wiring), a T2 (fewer cells)."""
    m = fm.voronoi_foam(30, seed=5, boundary="pinned", lloyd=0)
    rng = np.random.default_rng(1)
    live = m.he_origin[0::2] >= 0
    m.height[live] = rng.uniform(-0.05, 0.05, live.sum()) * m.film_arcs()[0][live]
    out = []
    for k in range(6):
        inner = (m.v_halfedge >= 0) & ~m.pinned
        m.xy[inner] += rng.normal(0.0, 2e-4, (inner.sum(), 2))
        if k == 2:
            m.t1(next(int(f) for f in m.film_ids() if m.can_t1(int(f))))
        if k == 4:
            m.t2(_removable(m))
        m.check()
        out.append(m.copy())
    return out


def _removable(m: fm.FoamMesh) -> int:
    for b in np.flatnonzero(m.bubble_sides() == 3):
        try:
            m.copy().t2(int(b))
            return int(b)
        except fm.FoamError:
            continue
    raise AssertionError("no three-sided bubble to remove")


def _read(path: Path, k: int):
    r = vtk.vtkHDFReader()
    r.SetFileName(str(path))
    r.UpdateInformation()
    r.SetStep(k)
    r.Update()
    return r, r.GetOutput()


def _cycle(m: fm.FoamMesh, b: int) -> list[int]:
    h0 = h = int(m.b_halfedge[b])
    vs = []
    while True:
        vs.append(int(m.he_origin[h]))
        h = int(m.he_next[h])
        if h == h0:
            return vs


def _check_frame(out, m: fm.FoamMesh, resolution: float) -> None:
    pts = vtk_to_numpy(out.GetPoints().GetData()).astype(float)
    conn = vtk_to_numpy(out.GetCells().GetConnectivityArray())
    off = vtk_to_numpy(out.GetCells().GetOffsetsArray())
    types = np.array([out.GetCellType(i) for i in range(out.GetNumberOfCells())])
    cd = {k: vtk_to_numpy(out.GetCellData().GetArray(k)) for k in ("kind", "id", "area", "pressure", "length")}
    vid = vtk_to_numpy(out.GetPointData().GetArray("vertex_id"))
    assert np.allclose(pts[:, 2], 0.0)
    bub = cd["kind"] == fvtk.BUBBLE
    assert cd["id"][bub].tolist() == m.bubble_ids().tolist()
    assert cd["id"][~bub].tolist() == m.film_ids().tolist()
    assert np.all(types[bub] == vtk.VTK_POLYGON) and np.all(types[~bub] == vtk.VTK_POLY_LINE)
    # Points: rounded to the writer's grid (error <= resolution / 2), then to single precision.
    tol = 0.5 * resolution + 1e-7 * np.abs(m.xy[m.v_halfedge >= 0]).max()
    ends = m.film_ends()
    _, _, length, _ = m.film_arcs()
    for c in np.flatnonzero(~bub):  # a film: its points lie on its exact arc, end to end
        f = int(cd["id"][c])
        ids = conn[off[c] : off[c + 1]]
        ref = sample_arc(m.xy[ends[f, 0]], m.xy[ends[f, 1]], float(m.height[f]), N)
        assert np.allclose(pts[ids, :2], ref, rtol=0, atol=tol), f
        assert vid[ids[0]] == ends[f, 0] and vid[ids[-1]] == ends[f, 1]
        assert np.isclose(cd["length"][c], length[f], rtol=1e-6)
    area, pressure = m.bubble_areas(), m.bubble_pressures()
    for c in np.flatnonzero(bub):  # a bubble: its ring passes its vertices in cycle order, N - 1 samples apart
        b = int(cd["id"][c])
        ring = conn[off[c] : off[c + 1]]
        assert vid[ring[:: N - 1]].tolist() == _cycle(m, b)
        assert np.isclose(cd["area"][c], area[b], rtol=1e-6)
        assert cd["pressure"][c] == pressure[b]  # stored in double


def test_every_frame_reads_back_as_its_mesh_across_t1_and_t2(tmp_path: Path) -> None:
    frames = _frames()
    times = [0.0, 0.5, 1.0, 2.0, 2.5, 4.0]
    path = tmp_path / "run" / "foam.vtkhdf"
    with VTKHDFWriter(path, points_per_film=N) as w:
        for m, t in zip(frames, times, strict=True):
            w.write(m, t)
    lengths = frames[0].film_lengths()[frames[0].film_ids()]
    assert w.resolution is not None and lengths.mean() / 8192 < w.resolution <= lengths.mean() / 4096
    r, _ = _read(path, 0)
    assert r.GetNumberOfSteps() == len(frames)
    assert np.allclose(r.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS()), times)
    for k, m in enumerate(frames):
        _, out = _read(path, k)
        _check_frame(out, m, w.resolution)
    with h5py.File(path) as f:  # three topologies (start, after the T1, after the T2), each stored once
        root = f["VTKHDF"]
        assert root["NumberOfCells"].shape == (3,)
        assert root["Steps/PartOffsets"][:].tolist() == [0, 0, 1, 1, 2, 2]
        assert root["Types"].shape[0] == sum(root["NumberOfCells"][:])
        assert root["Points"].shape[0] == sum(root["NumberOfPoints"][p] for p in root["Steps/PartOffsets"][:])
        assert np.allclose(root["Steps/Values"][:], times)


def test_pyvista_reads_the_first_frame_exactly_in_double(tmp_path: Path) -> None:
    pv = pytest.importorskip("pyvista")
    frames = _frames()[:3]
    path = tmp_path / "foam.vtkhdf"
    with VTKHDFWriter(path, points_per_film=N, precision="double", resolution=None) as w:
        for k, m in enumerate(frames):
            w.write(m, float(k))
    grid = pv.read(str(path))
    ref = fvtk.to_pyvista(frames[0], points_per_film=N)
    assert np.array_equal(grid.points, ref.points)  # double precision: exact
    assert np.array_equal(grid.cell_connectivity, ref.cell_connectivity)


def test_truncated_and_continued_file_reads_as_one_written_straight(tmp_path: Path) -> None:
    frames = _frames()
    straight, cut = tmp_path / "a.vtkhdf", tmp_path / "b.vtkhdf"
    with VTKHDFWriter(straight, points_per_film=N) as w:
        for k, m in enumerate(frames):
            w.write(m, float(k))
    with VTKHDFWriter(cut, points_per_film=N) as w:
        for k, m in enumerate(frames[:5]):
            w.write(m, float(k))
    with VTKHDFWriter(cut, points_per_film=N, append=True) as w:
        w.truncate(3)  # back to just after the T1: frames 3 and 4 are written again
        assert w.n_frames == 3
        for k in range(3, 6):
            w.write(frames[k], float(k))
    with h5py.File(straight) as fa, h5py.File(cut) as fb:
        assert fb["VTKHDF/NumberOfCells"].shape == (3,)
        for name in ("Points", "Connectivity", "Offsets", "Types", "CellData/area", "Steps/PartOffsets",
                     "Steps/PointOffsets", "Steps/CellOffsets", "Steps/Values"):  # fmt: skip
            assert np.array_equal(fa["VTKHDF/" + name][:], fb["VTKHDF/" + name][:], equal_nan=True), name


def test_writer_refuses_bad_input(tmp_path: Path) -> None:
    m = fm.honeycomb(2, 2)
    with pytest.raises(ValueError, match="suffix"):
        VTKHDFWriter(tmp_path / "x.h5")
    with pytest.raises(ValueError, match="precision"):
        VTKHDFWriter(tmp_path / "x.vtkhdf", precision="half")
    with pytest.raises(ValueError, match="resolution"):
        VTKHDFWriter(tmp_path / "x.vtkhdf", resolution=-1.0)
    w = VTKHDFWriter(tmp_path / "s.vtkhdf")
    w.write(m, 1.0)
    with pytest.raises(ValueError, match="increase"):
        w.write(m, 1.0)
    with pytest.raises(ValueError, match="finite"):
        w.write(m, float("inf"))
    with pytest.raises(ValueError, match="truncate"):
        w.truncate(2)
    w.close()
    with pytest.raises(ValueError, match="closed"):
        w.write(m, 2.0)
    assert VTKHDFWriter(tmp_path / "s.vtkhdf", append=True).n_frames == 1
    (tmp_path / "t.vtkhdf").write_bytes(b"")
    with pytest.raises((ValueError, OSError)):
        VTKHDFWriter(tmp_path / "t.vtkhdf", append=True)
