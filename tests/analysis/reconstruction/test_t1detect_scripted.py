"""T1 detection: scripted T1s in rendered frames are found with >= 95% recall and precision,
and the persistence filter rejects segmentation flicker."""

import numpy as np
import pytest

from analysis.reconstruction.synth import scripted_t1s
from analysis.reconstruction.t1detect import detect_t1
from analysis.reconstruction.track import reconstruct_sequence


@pytest.fixture(scope="module", params=[11, 12])
def scripted(request):
    s = scripted_t1s(150, n_frames=10, t1_frames=(3, 7), per_frame=7, seed=request.param, film_width=3.0, noise=0.04)
    return s, reconstruct_sequence(s.images)


_COUNTS: dict[int, tuple[int, int, int]] = {}


def _track_id(s, seq, b, k):
    c = s.meshes[k].bubble_centroids()[b]
    lab = seq.frames[k].segmentation.labels[int(round(c[1])), int(round(c[0]))]
    return int(seq.bubble_ids[k][lab])


def test_each_sequence_finds_its_t1s(scripted):
    s, seq = scripted
    assert len(s.events) >= 12
    truth = set()
    for k, lost, gained, _ in s.events:
        ids = [tuple(sorted(_track_id(s, seq, b, k) for b in p)) for p in (lost, gained)]
        truth.add((k, ids[0], ids[1]))
    found = {(e["frame"], tuple(e["lost"]), tuple(e["gained"])) for e in seq.events}
    _COUNTS[id(s)] = (len(truth), len(found), len(truth & found))
    assert len(truth & found) >= len(truth) - 1 and len(found) <= len(truth) + 1
    # each detected true event is placed at its film (within a bubble radius of the scripted midpoint)
    pos = {(k, tuple(sorted(_track_id(s, seq, b, k) for b in lost))): xy for k, lost, _, xy in s.events}
    for e in seq.events:
        if (e["frame"], tuple(e["lost"])) in pos:
            assert np.hypot(*(e["xy"] - pos[(e["frame"], tuple(e["lost"]))])) < 20.0


def test_pooled_recall_and_precision_at_least_95_percent():
    if len(_COUNTS) < 2:
        pytest.skip("needs both scripted sequences")
    n_true, n_found, tp = (sum(c[i] for c in _COUNTS.values()) for i in range(3))
    assert tp / n_true >= 0.95
    assert tp / n_found >= 0.95


def test_events_reach_the_trajectory(scripted):
    _, seq = scripted
    t1 = seq.trajectory.t1
    assert len(t1["time"]) == len(seq.events)
    assert set(t1) >= {"time", "cycle", "phase", "film", "lost", "gained", "xy"}


def test_t1_film_is_the_new_film_between_the_gaining_bubbles(scripted):
    # after a T1 the two gaining bubbles share one new film, ending at two vertices each shared
    # by both of them and by one of the two losing bubbles
    _, seq = scripted
    t1 = seq.trajectory.t1
    assert len(t1["film"]) and (t1["film"] >= 0).all()
    for k, f, gained, lost in zip(
        seq.times.searchsorted(t1["time"]), t1["film"], t1["gained"], t1["lost"], strict=True
    ):
        mesh = seq.meshes[k]
        assert set(mesh.he_bubble[2 * f : 2 * f + 2].tolist()) == set(gained.tolist())
        u, v = mesh.he_origin[2 * f], mesh.he_origin[2 * f + 1]
        around = [set(mesh.he_bubble[np.flatnonzero(mesh.he_origin == w)].tolist()) for w in (u, v)]
        assert all(set(gained.tolist()) <= s_ for s_ in around)
        assert {next(iter(s_ - set(gained.tolist()))) for s_ in around} == set(lost.tolist())


def _adj(pairs):
    return {tuple(sorted(p)) for p in pairs}


# a quartet: a=1, b=2 share a film; c=3, d=4 on either side; plus a ring of others
BEFORE = _adj([(1, 2), (1, 3), (1, 4), (2, 3), (2, 4), (3, 5), (4, 6)])
AFTER = _adj([(3, 4), (1, 3), (1, 4), (2, 3), (2, 4), (3, 5), (4, 6)])
ALL = set(range(1, 7))
POS = {i: np.array([float(i), 0.0]) for i in ALL}


def test_a_persisting_swap_is_one_event():
    adj = [BEFORE] * 4 + [AFTER] * 4
    ev = detect_t1(adj, [ALL] * 8, [POS] * 8, persistence=2)
    assert [(e["frame"], e["lost"], e["gained"]) for e in ev] == [(4, (1, 2), (3, 4))]


def test_flicker_and_unconfirmed_swaps_are_rejected():
    flicker = [BEFORE] * 3 + [AFTER] + [BEFORE] * 4  # the swap lasts one frame
    assert detect_t1(flicker, [ALL] * 8, [POS] * 8, persistence=2) == []
    late = [BEFORE] * 7 + [AFTER]  # cannot be confirmed after
    assert detect_t1(late, [ALL] * 8, [POS] * 8, persistence=2) == []
    lost_bubble = [ALL] * 5 + [ALL - {4}] + [ALL] * 2  # bubble d missing just after the swap
    assert detect_t1([BEFORE] * 4 + [AFTER] * 4, lost_bubble, [POS] * 8, persistence=2) == []


def test_a_swap_undone_within_a_few_frames_is_flicker():
    adj = [BEFORE] * 3 + [AFTER] * 3 + [BEFORE] * 4  # swapped at 3, back at 6: both pass persistence 2
    assert [e["frame"] for e in detect_t1(adj, [ALL] * 10, [POS] * 10, persistence=2, reversal_gap=0)] == [3, 6]
    assert detect_t1(adj, [ALL] * 10, [POS] * 10, persistence=2) == []


def test_fragments_and_area_jumps_are_no_t1():
    adj = [BEFORE] * 4 + [AFTER] * 4
    areas = [{i: 500.0 for i in ALL}] * 8
    assert len(detect_t1(adj, [ALL] * 8, [POS] * 8, areas=areas, min_area=100.0)) == 1
    small = [{**a, 3: 60.0} for a in areas]  # bubble c is a sliver
    assert detect_t1(adj, [ALL] * 8, [POS] * 8, areas=small, min_area=100.0) == []
    jump = areas[:4] + [{**a, 1: 1000.0} for a in areas[4:]]  # bubble a doubles across the event
    assert detect_t1(adj, [ALL] * 8, [POS] * 8, areas=jump) == []
