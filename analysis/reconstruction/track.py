"""Tracking bubbles and vertices across frames, and the tracked sequence as a Trajectory.

Bubbles (every labelled region, border ones included) are matched frame to frame
on predicted position and area (a simple nearest-neighbour tracker, as the
paper's track.m): the predicted position is the last one plus the median drift
of the previous step; a track not seen for up to ``memory`` frames can be picked
up again, so a bubble lost for a frame keeps its id. A vertex is identified by
the ids of the bubbles meeting at it, and keeps its id while that triple persists
and it moves less than the matching radius. Each frame's mesh is then rebuilt
with bubble slot = bubble id and vertex slot = vertex id, so
:meth:`foammesh.trajectory.Trajectory.from_meshes` records it by id.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree
from tqdm import tqdm

import foammesh as fm
from analysis.reconstruction.frames import FrameError, read_frame
from analysis.reconstruction.reconstruct import FrameResult, reconstruct_frame
from analysis.reconstruction.segmentation import OUTSIDE
from analysis.reconstruction.skeleton import _NONE
from analysis.reconstruction.t1detect import detect_t1, t1_arrays
from foammesh.trajectory import Trajectory


def track_bubbles(
    frames: Sequence[FrameResult], *, max_disp: float | None = None, memory: int = 1, area_tol: float = 1.0
) -> list[np.ndarray]:
    """Track ids of the labelled regions of every frame: ``ids[k][label]`` (-1 for label 0 and unmatched).

    ``max_disp`` (px) defaults to 0.4 of the median bubble diameter; a match also needs the
    areas to agree within a factor ``1 + area_tol``. Tracks unseen for ``memory`` frames or fewer
    are candidates, at a cost penalty of half the radius per missed frame.
    """
    seg0 = frames[0].segmentation
    if max_disp is None:
        max_disp = 0.4 * float(np.sqrt(4.0 * seg0.stats["median_area"] / np.pi))
    ids: list[np.ndarray] = []
    last_xy: list[np.ndarray] = []
    last_area: list[float] = []
    last_seen: list[int] = []
    drift = np.zeros(2)
    for k, fr in enumerate(frames):
        seg = fr.segmentation
        n = seg.n_labels
        cur = np.full(n + 1, -1, dtype=np.int64)
        labs = np.arange(1, n + 1)
        xy = seg.centroid[1:]
        area = seg.area[1:]
        cand = np.array([t for t in range(len(last_seen)) if k - last_seen[t] <= memory + 1], dtype=np.int64)
        pairs: list[tuple[float, int, int]] = []
        if cand.size and n:
            pred = np.array([last_xy[t] for t in cand]) + drift
            tree = cKDTree(pred)
            for i, nb in enumerate(tree.query_ball_point(xy, max_disp)):
                for j in nb:
                    t = int(cand[j])
                    ratio = area[i] / last_area[t]
                    if not (1.0 / (1.0 + area_tol) <= ratio <= 1.0 + area_tol):
                        continue
                    cost = float(np.hypot(*(xy[i] - pred[j]))) + 0.5 * max_disp * (k - 1 - last_seen[t])
                    cost += max_disp * abs(np.log(ratio))
                    pairs.append((cost, i, t))
        pairs.sort()
        taken: set[int] = set()
        moves = []
        for _, i, t in pairs:
            if cur[labs[i]] >= 0 or t in taken:
                continue
            cur[labs[i]] = t
            taken.add(t)
            if last_seen[t] == k - 1:
                moves.append(xy[i] - last_xy[t])
        drift = np.median(moves, axis=0) if moves else drift
        for i in range(n):
            t = int(cur[labs[i]])
            if t < 0:
                t = len(last_seen)
                cur[labs[i]] = t
                last_xy.append(xy[i])
                last_area.append(float(area[i]))
                last_seen.append(k)
            else:
                last_xy[t], last_area[t], last_seen[t] = xy[i], float(area[i]), k
        ids.append(cur)
    return ids


def track_vertices(
    frames: Sequence[FrameResult], bubble_ids: Sequence[np.ndarray], max_disp: float
) -> list[np.ndarray]:
    """Vertex ids of each frame's mesh vertices, persistent while the same bubbles meet there."""
    known: dict[tuple[int, ...], list[tuple[int, np.ndarray, int]]] = {}
    n_ids = 0
    out = []
    for k, (fr, bid) in enumerate(zip(frames, bubble_ids, strict=True)):
        vl = fr.network.vertex_labels[fr.vertex_index]
        xy = fr.mesh.xy[: len(fr.vertex_index)]
        vid = np.empty(len(fr.vertex_index), dtype=np.int64)
        taken: set[int] = set()
        for i in range(len(vid)):
            row = vl[i][vl[i] != _NONE]
            key = tuple(sorted(-1 if lab == OUTSIDE else int(bid[lab]) for lab in row))
            best, best_d = -1, max_disp
            for j, (vv, p, seen) in enumerate(known.get(key, [])):
                d = float(np.hypot(*(xy[i] - p)))
                if vv not in taken and k - seen <= 2 and d < best_d:
                    best, best_d = j, d
            if best < 0:
                known.setdefault(key, []).append((n_ids, xy[i], k))
                vid[i] = n_ids
                n_ids += 1
            else:
                vv = known[key][best][0]
                known[key][best] = (vv, xy[i], k)
                vid[i] = vv
            taken.add(int(vid[i]))
        out.append(vid)
    return out


def relabel_mesh(
    mesh: fm.FoamMesh, bubble_ids: np.ndarray, vertex_ids: np.ndarray, n_bubbles: int, n_vertices: int
) -> fm.FoamMesh:
    """A copy of ``mesh`` whose bubble ``k`` sits in slot ``bubble_ids[k]`` and vertex ``i`` in ``vertex_ids[i]``.

    Slots of ids absent from this frame are dead; films keep their order; exterior faces
    follow the ``n_bubbles`` bubble slots.
    """
    nb_old = mesh.n_bubble_slots
    n_ext = int(mesh.exterior.sum())
    fmap = np.concatenate([bubble_ids, n_bubbles + np.arange(n_ext)]).astype(np.int64)
    nfaces = n_bubbles + n_ext
    xy = np.zeros((n_vertices, 2))
    xy[vertex_ids] = mesh.xy
    pinned = np.zeros(n_vertices, dtype=bool)
    pinned[vertex_ids] = mesh.pinned
    v_he = np.full(n_vertices, -1, dtype=np.int64)
    v_he[vertex_ids] = mesh.v_halfedge
    origin = np.where(mesh.he_origin >= 0, vertex_ids[np.maximum(mesh.he_origin, 0)], -1)
    bub = np.where(mesh.he_bubble >= 0, fmap[np.maximum(mesh.he_bubble, 0)], -1)
    b_he = np.full(nfaces, -1, dtype=np.int64)
    b_he[fmap] = mesh.b_halfedge
    gas = np.zeros(nfaces)
    gas[fmap] = mesh.gas
    ext = np.zeros(nfaces, dtype=bool)
    ext[n_bubbles:] = True
    assert nb_old == len(bubble_ids)
    out = fm.FoamMesh(
        xy, pinned, v_he, origin, mesh.he_next.copy(), mesh.he_prev.copy(), bub, mesh.height.copy(), b_he, gas, ext,
        gap=mesh.gap, p_ext=mesh.p_ext, boundary=mesh.boundary,
    )  # fmt: skip
    out.check()
    return out


def film_between(mesh: fm.FoamMesh, a: int, b: int, near: np.ndarray | None = None) -> int:
    """Id of the live film of ``mesh`` separating bubbles ``a`` and ``b``, or -1 if they share none.

    Where two films separate them (rare), the one whose chord midpoint is nearest ``near`` (x, y) px.
    """
    hb = mesh.he_bubble.reshape(-1, 2)
    hit = np.flatnonzero(((hb[:, 0] == a) & (hb[:, 1] == b)) | ((hb[:, 0] == b) & (hb[:, 1] == a)))
    hit = hit[mesh.he_origin[2 * hit] >= 0]
    if hit.size <= 1 or near is None:
        return int(hit[0]) if hit.size else -1
    mid = mesh.xy[mesh.he_origin.reshape(-1, 2)[hit]].mean(axis=1)
    return int(hit[np.argmin(np.hypot(*(mid - np.asarray(near)).T))])


@dataclass
class TrackedSequence:
    """A reconstructed, tracked image sequence.

    Attributes
    ----------
    frames : list of FrameResult
        Per-frame reconstruction (labels, network, untracked mesh).
    meshes : list of FoamMesh
        Per-frame meshes with bubble slot = bubble track id, vertex slot = vertex track id.
    bubble_ids : list of (n_labels + 1,) int arrays
        Track id of each region label, per frame.
    times : (nt,) float
        Frame times (frame / fps).
    events : list of dict
        T1 events (see :func:`analysis.reconstruction.t1detect.detect_t1`), bubble ids are track ids; ``film``
        is the id, in ``meshes[frame]``, of the film separating the two gaining bubbles after the
        swap, or -1 when one of them is not in that frame's mesh (a bubble cut by the image border
        or the region of interest takes part in the adjacency but not in the mesh). Film ids are
        per frame (films are not tracked; a film is identified by its two bubbles).
    trajectory : Trajectory
        The tracked data in the trajectory form (units px, y axis down).
    """

    frames: list[FrameResult]
    meshes: list[fm.FoamMesh]
    bubble_ids: list[np.ndarray]
    vertex_ids: list[np.ndarray]
    times: np.ndarray
    events: list[dict]
    trajectory: Trajectory
    stats: dict[str, Any] = field(default_factory=dict)

    def adjacency(self, k: int) -> set[tuple[int, int]]:
        """Pairs of bubble ids sharing a film in frame ``k`` (border bubbles included)."""
        return _adjacency(self.frames[k], self.bubble_ids[k])


def _adjacency(fr: FrameResult, bid: np.ndarray) -> set[tuple[int, int]]:
    fp = fr.network.film_pair
    fp = fp[(fp > 0).all(axis=1)]
    fp = fp[~fr.segmentation.oversize[fp].any(axis=1)]  # liquid or open space is no bubble
    a, b = bid[fp[:, 0]], bid[fp[:, 1]]
    return {(int(min(x, y)), int(max(x, y))) for x, y in zip(a, b, strict=True) if x != y}


def _uncertain(fr: FrameResult, bid: np.ndarray) -> set[tuple[int, int]]:
    out = set()
    for a, b in fr.network.uncertain:
        if a > 0 and b > 0:
            x, y = int(bid[a]), int(bid[b])
            out.add((min(x, y), max(x, y)))
    return out


def sequence_options(first: FrameResult, options: dict[str, Any]) -> dict[str, Any]:
    """``options`` for the frames after ``first``: the foam region and scale found on the first frame are
    kept for the whole sequence (where the options left them to be found), so bubbles and vertices along
    the region's edge keep their ids.

    Where the scale is fixed for the sequence (found on the first frame, or both ``bubble_diameter`` and
    ``film_width`` given) the film width reported (``film_fwhm``, ``film_width_px`` of ``frames.csv``) is the
    first frame's too, repeated on every frame rather than measured again (its crop, film mask and profiles
    cost about 0.04 CPU s a frame); where it could not be read there (NaN) each frame measures its own."""
    out = dict(options)
    st = first.segmentation.stats
    if out.get("roi", "auto") == "auto":
        out["roi"] = st["roi"]
    if out.get("bubble_diameter") is None and out.get("film_width") is None:
        out["bubble_diameter"], out["film_width"] = st["bubble_diameter"], st["film_width"]
        out["_scale_source"] = "first frame"
    fixed = out.get("bubble_diameter") is not None and out.get("film_width") is not None
    if fixed and out.get("film_fwhm") is None and np.isfinite(st.get("film_fwhm", np.nan)):
        out["film_fwhm"] = st["film_fwhm"]
    return out


def reconstruct_in_sequence(img: Any, options: dict[str, Any]) -> FrameResult:
    """:func:`~analysis.reconstruction.reconstruct.reconstruct_frame` of ``img`` (array or path) with
    ``options`` from :func:`sequence_options`; the quality report says where the scale came from."""
    opts = dict(options)
    src = opts.pop("_scale_source", None)
    r = reconstruct_frame(img, **opts)
    if src is not None:
        r.stats["quality"]["scale_source"] = src
    return r


def reconstruct_sequence(
    frames: Sequence[np.ndarray | str | Path | FrameResult],
    *,
    fps: float = 1.0,
    persistence: int = 2,
    window: int = 2,
    memory: int = 1,
    max_disp: float | None = None,
    progress: bool = False,
    **options: Any,
) -> TrackedSequence:
    """Reconstruct and track an image sequence; find its T1 events.

    Parameters
    ----------
    frames : sequence of images, paths or already reconstructed :class:`FrameResult`
        The frames in time order; all must have one size.
    fps : float
        Frames per second (times are ``frame / fps``).
    persistence, window : int
        T1 filter (see :func:`analysis.reconstruction.t1detect.detect_t1`).
    memory : int
        Frames a bubble may be missing and keep its id.
    max_disp : float, optional
        Largest bubble displacement per frame (px), default 0.4 bubble diameters.
    progress : bool
        Show a tqdm progress bar.
    **options
        Passed to :func:`analysis.reconstruction.reconstruct.reconstruct_frame` (``roi``, ``films``, ...);
        the foam region and the scale found on the first frame are used for all (:func:`sequence_options`).

    Raises
    ------
    FrameError
        For frames of different sizes (naming the frame) or an unreadable one.
    """
    if len(frames) == 0:
        raise FrameError("no frames given")
    results: list[FrameResult] = []
    shape = None
    for k, f in enumerate(tqdm(frames, desc="reconstruct", disable=not progress)):
        if isinstance(f, FrameResult):
            r = f
        else:
            img = read_frame(f, dtype=np.float32) if isinstance(f, (str, Path)) else np.asarray(f)
            if shape is not None and img.shape[:2] != shape:
                raise FrameError(
                    f"frame {k} ({f if isinstance(f, (str, Path)) else 'array'}) has size {img.shape[:2]}, "
                    f"frame 0 has {shape}"
                )
            r = reconstruct_in_sequence(img, options)
        if shape is None:
            shape = r.segmentation.labels.shape
            options = sequence_options(r, options)
        elif r.segmentation.labels.shape != shape:
            raise FrameError(f"frame {k} has size {r.segmentation.labels.shape}, frame 0 has {shape}")
        results.append(r)
    return track_sequence(results, fps=fps, persistence=persistence, window=window, memory=memory, max_disp=max_disp)


def track_sequence(
    results: Sequence[FrameResult],
    *,
    fps: float = 1.0,
    persistence: int = 2,
    window: int = 2,
    memory: int = 1,
    max_disp: float | None = None,
    min_t1_area: float = 0.25,
) -> TrackedSequence:
    """Track already reconstructed frames and detect T1s (the second half of :func:`reconstruct_sequence`).

    ``min_t1_area`` is the smallest area, as a fraction of the median bubble area, of a
    bubble taking part in a reported T1 (smaller regions are segmentation fragments).
    """
    results = list(results)
    if max_disp is None:
        max_disp = 0.4 * float(np.sqrt(4.0 * results[0].segmentation.stats["median_area"] / np.pi))
    bids = track_bubbles(results, max_disp=max_disp, memory=memory)
    vids = track_vertices(results, bids, max_disp)
    n_b = 1 + max(int(b.max()) for b in bids)
    n_v = 1 + max(int(v.max()) if v.size else -1 for v in vids)
    meshes = [relabel_mesh(r.mesh, b[r.bubble_label], v, n_b, n_v) for r, b, v in zip(results, bids, vids, strict=True)]
    times = np.arange(len(results)) / float(fps)
    adjacency = [_adjacency(r, b) for r, b in zip(results, bids, strict=True)]
    present = [set(b[b >= 0].tolist()) for b in bids]
    positions = [
        {int(b[i]): r.segmentation.centroid[i] for i in range(1, len(b))} for r, b in zip(results, bids, strict=True)
    ]
    uncertain = [_uncertain(r, b) for r, b in zip(results, bids, strict=True)]
    areas = [
        {int(b[i]): float(r.segmentation.area[i]) for i in range(1, len(b))} for r, b in zip(results, bids, strict=True)
    ]
    events = detect_t1(
        adjacency, present, positions, uncertain=uncertain, areas=areas, persistence=persistence, window=window,
        min_area=min_t1_area * float(np.median([r.segmentation.stats["median_area"] for r in results])),
    )  # fmt: skip
    for e in events:
        c, d = e["gained"]
        e["film"] = film_between(meshes[e["frame"]], c, d, near=e["xy"])
    t1 = t1_arrays(events, times, films=[e["film"] for e in events])
    traj = Trajectory.from_meshes(
        meshes, times, t1_events=t1, meta={"units": "px", "y_axis": "down", "source": "reconstruction", "period": 0.0}
    )
    stats = {"n_bubble_tracks": n_b, "n_vertex_tracks": n_v, "n_t1": len(events)}
    return TrackedSequence(results, meshes, bids, vids, times, events, traj, stats)
