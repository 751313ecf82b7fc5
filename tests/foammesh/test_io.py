"""save/load is lossless (bit-identical arrays, dead slots included) and refuses bad files."""

from __future__ import annotations

import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import foammesh as fm
from foammesh import io


def _mesh_with_history() -> fm.FoamMesh:
    """A Voronoi foam after several T1s and one T2, so it has dead elements and moved ids."""
    for seed in range(20):
        m = fm.voronoi_foam(60, seed=seed)
        rng = np.random.default_rng(seed)
        done = 0
        for f in rng.permutation(m.film_ids()):
            if done >= 8:
                break
            if m.can_t1(int(f)):
                m.t1(int(f))
                done += 1
        for b in np.flatnonzero(m.bubble_sides() == 3):
            try:
                m.t2(int(b))
            except fm.T1Error:
                continue
            m.check()
            return m
    raise AssertionError("no foam with an allowed T2 found")


def _assert_identical(a: fm.FoamMesh, b: fm.FoamMesh) -> None:
    for name in fm.FoamMesh.ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype, name
        assert x.shape == y.shape, name
        # equal_nan: dead vertices carry NaN coordinates, which must survive as NaN.
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name
        assert x.tobytes() == y.tobytes(), name
    assert (a.gap, a.p_ext, a.boundary, a.n_bubble_slots) == (b.gap, b.p_ext, b.boundary, b.n_bubble_slots)


def test_round_trip_after_t1s_and_t2_is_bit_identical(tmp_path: Path) -> None:
    m = _mesh_with_history()
    assert m.n_vertices < m.xy.shape[0]  # dead vertices are there
    m.gap, m.p_ext = 7.5e-4, 9.9e4
    p = io.save(m, tmp_path / "foam.dat")  # any name; nothing is appended
    assert p == tmp_path / "foam.dat" and p.exists()
    assert [q.name for q in tmp_path.iterdir()] == ["foam.dat"]  # no temporary file left behind
    m2 = io.load(p)
    _assert_identical(m, m2)
    # The loaded foam behaves the same: same areas, and the same T1 is allowed.
    assert np.array_equal(m.bubble_areas(), m2.bubble_areas(), equal_nan=True)


@pytest.mark.parametrize("boundary", ["free", "pinned"])
def test_round_trip_builders(tmp_path: Path, boundary: str) -> None:
    for m in (
        fm.honeycomb(3, 2, boundary=boundary),
        fm.from_polygons([[(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (2, 0), (2, 1), (1, 1)]], boundary=boundary),
    ):
        _assert_identical(m, io.load(io.save(m, tmp_path / "m.npz")))


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(fm.FoamFormatError, match="nothere"):
        io.load(tmp_path / "nothere.npz")


def test_text_file_is_foreign(tmp_path: Path) -> None:
    p = tmp_path / "notes.txt"
    p.write_text("vertices\n1 0 0\n")
    with pytest.raises(fm.FoamFormatError, match=r"notes\.txt.*not a foammesh file"):
        io.load(p)


def test_foreign_npz(tmp_path: Path) -> None:
    p = tmp_path / "other.npz"
    np.savez(p, x=np.arange(3))
    with pytest.raises(fm.FoamFormatError, match=r"other\.npz.*no 'format' key"):
        io.load(p)
    np.savez(p, format=np.array("meshio"))
    with pytest.raises(fm.FoamFormatError, match="format is"):
        io.load(p)


def test_truncated_file(tmp_path: Path) -> None:
    p = io.save(fm.honeycomb(3, 3), tmp_path / "m.npz")
    raw = p.read_bytes()
    for cut in (len(raw) // 2, len(raw) - 30, 10):
        q = tmp_path / f"cut{cut}.npz"
        q.write_bytes(raw[:cut])
        with pytest.raises(fm.FoamFormatError, match=rf"cut{cut}\.npz"):
            io.load(q)


def _rewrite(p: Path, q: Path, change: dict, rehash: bool) -> None:
    with np.load(p) as z:
        data = {k: z[k] for k in z.files}
    data.update(change)
    if rehash:
        data.pop("sha256")
        data["sha256"] = np.array(io._digest(data))
    with open(q, "wb") as fh:
        np.savez(fh, **data)


def test_damaged_bytes(tmp_path: Path) -> None:
    m = fm.honeycomb(3, 3)
    p = io.save(m, tmp_path / "m.npz")
    raw = bytearray(p.read_bytes())
    # Flip a byte inside the compressed data of every member in turn; each must be caught.
    with zipfile.ZipFile(p) as z:
        infos = z.infolist()
    caught = 0
    for info in infos:
        if info.compress_size < 4:
            continue
        off = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra) + info.compress_size // 2
        bad = bytearray(raw)
        bad[off] ^= 0xFF
        q = tmp_path / "bad.npz"
        q.write_bytes(bytes(bad))
        with pytest.raises(fm.FoamFormatError, match=r"bad\.npz"):
            io.load(q)
        caught += 1
    assert caught >= len(fm.FoamMesh.ARRAYS)


def test_altered_value_caught_by_digest(tmp_path: Path) -> None:
    m = fm.honeycomb(3, 3)
    p = io.save(m, tmp_path / "m.npz")
    xy = m.xy.copy()
    xy[0, 0] += 1e-9
    _rewrite(p, tmp_path / "q.npz", {"xy": xy}, rehash=False)
    with pytest.raises(fm.FoamFormatError, match="digest"):
        io.load(tmp_path / "q.npz")


def test_future_version(tmp_path: Path) -> None:
    p = io.save(fm.honeycomb(2, 2), tmp_path / "m.npz")
    _rewrite(p, tmp_path / "v2.npz", {"version": np.int64(io.VERSION + 1)}, rehash=True)
    with pytest.raises(fm.FoamFormatError, match=r"v2\.npz.*version 2 is newer"):
        io.load(tmp_path / "v2.npz")


def test_wrong_dtype(tmp_path: Path) -> None:
    m = fm.honeycomb(2, 2)
    p = io.save(m, tmp_path / "m.npz")
    _rewrite(p, tmp_path / "f32.npz", {"xy": m.xy.astype(np.float32)}, rehash=True)
    with pytest.raises(fm.FoamFormatError, match="array xy has dtype float32"):
        io.load(tmp_path / "f32.npz")


def test_broken_mesh_reported_as_format_error(tmp_path: Path) -> None:
    m = fm.honeycomb(3, 3)
    p = io.save(m, tmp_path / "m.npz")
    nxt = m.he_next.copy()
    nxt[[0, 1]] = nxt[[1, 0]]  # next no longer inverse of prev
    _rewrite(p, tmp_path / "broken.npz", {"he_next": nxt}, rehash=True)
    with pytest.raises(fm.FoamFormatError, match=r"broken\.npz.*broken mesh.*half-edge"):
        io.load(tmp_path / "broken.npz")
    _rewrite(p, tmp_path / "short.npz", {"height": m.height[:-1].copy()}, rehash=True)
    with pytest.raises(fm.FoamFormatError, match=r"short\.npz.*height"):
        io.load(tmp_path / "short.npz")


def test_missing_key(tmp_path: Path) -> None:
    p = io.save(fm.honeycomb(2, 2), tmp_path / "m.npz")
    with np.load(p) as z:
        data = {k: z[k] for k in z.files if k != "gas"}
    with open(tmp_path / "nogas.npz", "wb") as fh:
        np.savez(fh, **data)
    with pytest.raises(fm.FoamFormatError, match="missing gas"):
        io.load(tmp_path / "nogas.npz")


def test_save_refuses_non_mesh(tmp_path: Path) -> None:
    with pytest.raises(TypeError, match="FoamMesh"):
        io.save({"xy": np.zeros((1, 2))}, tmp_path / "x.npz")  # type: ignore[arg-type]
    assert not any(tmp_path.iterdir())


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), n_t1=st.integers(0, 20), shrink=st.floats(0.05, 1.0), t2=st.booleans())
def test_property_round_trip_after_random_topology_changes(seed: int, n_t1: int, shrink: float, t2: bool) -> None:
    m = fm.voronoi_foam(30, seed=seed, boundary="free" if seed % 2 else "pinned")
    rng = np.random.default_rng(seed)
    for _ in range(n_t1):
        ok = [int(f) for f in m.film_ids() if m.can_t1(int(f))]
        if not ok:
            break
        f = ok[int(rng.integers(len(ok)))]
        m.t1(f, length=shrink * float(m.film_lengths()[f]))
    if t2:
        for b in np.flatnonzero(m.bubble_sides() == 3):
            try:
                m.t2(int(b))
                break
            except fm.T1Error:
                continue
    m.height[:] = np.where(m.he_origin[0::2] >= 0, rng.normal(0, 1e-5, m.height.size), m.height)
    with tempfile.TemporaryDirectory() as d:
        _assert_identical(m, io.load(io.save(m, Path(d) / "m.npz")))
