"""Tracking keeps bubble ids across drifting frames, also across a frame where a bubble is missing,
and the tracked meshes carry those ids into the Trajectory."""

import numpy as np

from analysis.reconstruction.reconstruct import FrameResult
from analysis.reconstruction.segmentation import Segmentation
from analysis.reconstruction.synth import pixel_foam, render_foam
from analysis.reconstruction.track import reconstruct_sequence, track_bubbles


def _fake(xy, area):
    n = len(xy)
    seg = Segmentation(
        labels=np.zeros((2, 2), np.int32), films="dark", area=np.r_[0.0, area], centroid=np.vstack([[0, 0], xy]),
        border=np.zeros(n + 1, bool), oversize=np.zeros(n + 1, bool), fill=np.ones(n + 1),
        stats={"median_area": float(np.median(area))},
    )  # fmt: skip
    return FrameResult(seg, None, None, None, None, None)


def test_ids_survive_drift_shuffling_and_a_missing_frame():
    rng = np.random.default_rng(3)
    g = np.stack(np.meshgrid(np.arange(10), np.arange(10)), -1).reshape(-1, 2) * 30.0
    xy0 = g + rng.normal(0, 3, g.shape)
    area = rng.uniform(500, 900, len(g))
    frames, perms = [], []
    for k in range(6):
        xy = xy0 + k * np.array([4.0, -2.0]) + rng.normal(0, 0.5, xy0.shape)
        keep = np.arange(len(g)) if k != 3 else np.delete(np.arange(len(g)), [17, 42])
        p = rng.permutation(keep)
        perms.append(p)
        frames.append(_fake(xy[p], area[p]))
    ids = track_bubbles(frames, memory=1)
    truth_to_id = dict(zip(perms[0].tolist(), ids[0][1:].tolist(), strict=True))
    for k in range(1, 6):
        for lab, t in enumerate(perms[k], start=1):
            assert ids[k][lab] == truth_to_id[int(t)]
    assert 1 + max(int(i.max()) for i in ids) == len(g)  # no bubble got a second id


def test_tracked_meshes_record_ids_in_the_trajectory():
    mesh, size = pixel_foam(40, bubble_diameter=30.0, margin=12.0, seed=4)
    frames = []
    for k in range(4):
        m = mesh.copy()
        m.xy += 1.5 * k
        frames.append(render_foam(m, (size + 8, size + 8), seed=k))
    seq = reconstruct_sequence(frames)
    traj = seq.trajectory
    assert traj.meta["units"] == "px" and traj.meta["y_axis"] == "down"
    for m in seq.meshes:
        m.check()
    # every bubble of the foam is present in all frames under one id and moves by 1.5 px per frame
    full = np.isfinite(traj.bubble_area).all(axis=0)
    assert full.sum() == mesh.n_bubbles
    step = np.diff(traj.bubble_xy[:, full], axis=0)
    assert np.allclose(np.median(step, axis=1), 1.5, atol=0.2)
    # vertices keep their ids too
    vfull = np.isfinite(traj.vertex_xy[..., 0]).all(axis=0)
    assert vfull.sum() >= 0.9 * seq.meshes[0].n_vertices
