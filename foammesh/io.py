"""Saving and loading a `FoamMesh` losslessly, in one versioned file format.

The format (version 1) is a NumPy ``.npz`` archive (a zip of ``.npy`` members,
no pickles) holding:

==================  ============================================================
key                 content
==================  ============================================================
``format``          the string ``"foammesh"`` (the magic that marks the file)
``version``         the format version, an integer (this module reads ``<= 1``)
``<array>``         every array of :attr:`FoamMesh.ARRAYS`, dead slots included,
                    with its exact dtype and shape
``gap``, ``p_ext``  plate gap (m) and outside pressure (Pa), float64 scalars
``boundary``        ``"pinned"`` or ``"free"``
``n_bubble_slots``  number of bubble slots (faces before the exterior faces)
``sha256``          hex digest of all the above arrays' bytes, in key order
==================  ============================================================

A round trip gives bit-identical arrays, so ids, dead elements and the
half-edge order survive. Any file that is not such an archive, is truncated
or damaged, has a newer version, or holds a mesh that fails
:meth:`FoamMesh.check` raises :class:`~foammesh.errors.FoamFormatError`
naming the file and what is wrong. Any file name is accepted (``.npz`` is not
appended); the suggested suffix is ``.foam.npz``.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numpy as np

from .errors import FoamFormatError, TopologyError
from .mesh import FoamMesh

#: Magic value of the ``format`` key.
MAGIC = "foammesh"
#: Version written by :func:`save`; :func:`load` reads this one and older ones.
VERSION = 1

_DTYPES = {
    "xy": np.float64,
    "pinned": np.bool_,
    "v_halfedge": np.int64,
    "he_origin": np.int64,
    "he_next": np.int64,
    "he_prev": np.int64,
    "he_bubble": np.int64,
    "height": np.float64,
    "b_halfedge": np.int64,
    "gas": np.float64,
    "exterior": np.bool_,
}
_NDIM = {name: (2 if name == "xy" else 1) for name in _DTYPES}
_SCALARS = ("gap", "p_ext", "n_bubble_slots")


def _digest(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _payload(mesh: FoamMesh) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for name in FoamMesh.ARRAYS:
        out[name] = np.ascontiguousarray(getattr(mesh, name))
    out["gap"] = np.array(mesh.gap, dtype=np.float64)
    out["p_ext"] = np.array(mesh.p_ext, dtype=np.float64)
    out["boundary"] = np.array(mesh.boundary)
    out["n_bubble_slots"] = np.array(mesh.n_bubble_slots, dtype=np.int64)
    out["format"] = np.array(MAGIC)
    out["version"] = np.array(VERSION, dtype=np.int64)
    return out


def save(mesh: FoamMesh, path: str | os.PathLike[str]) -> Path:
    """Write ``mesh`` to ``path`` in the foammesh format (version :data:`VERSION`).

    The file is written to a temporary name beside ``path`` and renamed into
    place, so an interrupted save never leaves a half-written file under
    ``path``. Every array is stored with its dtype, shape and dead slots, so
    :func:`load` returns a mesh with bit-identical arrays. Returns the path.

    Raises
    ------
    TypeError
        If ``mesh`` is not a :class:`FoamMesh`.
    """
    if not isinstance(mesh, FoamMesh):
        raise TypeError(f"save() needs a FoamMesh, got {type(mesh).__name__}")
    path = Path(path)
    data = _payload(mesh)
    data["sha256"] = np.array(_digest({k: v for k, v in data.items()}))
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez_compressed(fh, **data)  # type: ignore[arg-type]  # (numpy stubs type **kwds as bool)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load(path: str | os.PathLike[str]) -> FoamMesh:
    """Read a mesh written by :func:`save`, verifying it completely.

    Checks, in order: the file is a zip archive of ``.npy`` members; it has the
    magic ``format = "foammesh"``; its version is one this module reads; every
    array is present with the right dtype and dimension; the content digest
    matches (damage inside a member); and the mesh passes
    :meth:`FoamMesh.check`.

    Raises
    ------
    FoamFormatError
        Naming the file and what is wrong, for a missing, foreign, truncated,
        damaged or newer-version file, or one holding a broken mesh.
    """
    path = Path(path)

    def fail(what: str) -> FoamFormatError:
        return FoamFormatError(f"{path}: {what}")

    try:
        with open(path, "rb") as fh:
            head = fh.read(4)
    except OSError as e:
        raise fail(f"cannot be read ({e.strerror or e})") from None
    if head != b"PK\x03\x04":
        raise fail("not a foammesh file (not an .npz/zip archive)")
    try:
        with np.load(path, allow_pickle=False) as z:
            keys = set(z.files)
            if "format" not in keys:
                raise fail("not a foammesh file (no 'format' key; a foreign .npz archive?)")
            fmt = z["format"]
            if fmt.shape != () or fmt.dtype.kind != "U" or str(fmt) != MAGIC:
                raise fail(f"not a foammesh file (format is {fmt!r}, expected {MAGIC!r})")
            if "version" not in keys:
                raise fail("damaged foammesh file: no 'version' key")
            ver = z["version"]
            if ver.shape != () or ver.dtype.kind not in "iu":
                raise fail(f"damaged foammesh file: version {ver!r} is not an integer")
            ver = int(ver)
            if ver > VERSION:
                raise fail(f"format version {ver} is newer than this foammesh reads (<= {VERSION}); upgrade foammesh")
            if ver < 1:
                raise fail(f"unknown format version {ver}")
            missing = [k for k in (*FoamMesh.ARRAYS, *_SCALARS, "boundary", "sha256") if k not in keys]
            if missing:
                raise fail(f"damaged foammesh file: missing {', '.join(missing)}")
            data = {k: z[k] for k in keys}
    except FoamFormatError:
        raise
    except Exception as e:  # zipfile, zlib, numpy and struct all have their own errors for damage
        raise fail(f"truncated or damaged archive ({type(e).__name__}: {e})") from None

    stored = data.pop("sha256")
    if _digest(data) != str(stored):
        raise fail("damaged foammesh file: content digest does not match (the data were altered)")
    for name, dt in _DTYPES.items():
        a = data[name]
        if a.dtype != dt or a.ndim != _NDIM[name]:
            raise fail(
                f"array {name} has dtype {a.dtype} and {a.ndim} dimensions, expected {np.dtype(dt)} and {_NDIM[name]}"
            )
    boundary = str(data["boundary"])
    if boundary not in ("pinned", "free"):
        raise fail(f"boundary is {boundary!r}, expected 'pinned' or 'free'")
    try:
        mesh = FoamMesh(
            *(data[name] for name in FoamMesh.ARRAYS),
            gap=float(data["gap"]),
            p_ext=float(data["p_ext"]),
            boundary=boundary,
        )
    except (TopologyError, ValueError) as e:
        raise fail(f"holds an invalid mesh: {e}") from None
    if mesh.n_bubble_slots != int(data["n_bubble_slots"]):
        raise fail(f"n_bubble_slots is {int(data['n_bubble_slots'])} but the exterior flags give {mesh.n_bubble_slots}")
    try:
        mesh.check()
    except TopologyError as e:
        raise fail(f"holds a broken mesh: {e}") from None
    except (IndexError, ValueError) as e:
        raise fail(f"holds a broken mesh (inconsistent arrays: {e})") from None
    return mesh
