"""T1s during a driven run are logged with their context, and the trajectory file holds the same events.

A relaxed free Voronoi cluster of 40 bubbles has its central bubble inflated to
five times its volume (``fraction=4``) over the first quarter of an 8 s
ramp-hold cycle: its neighbours' films shrink and flip. Each logged T1 is
checked against the mesh as it is just before and just after the flip, against
the drive protocol at the logged time, and against the events and frames read
back from ``trajectory.h5``.
"""

import numpy as np
import pytest

import foammesh as fm
from foammesh.trajectory import PHASES, Trajectory
from solvers import Params, RampHold, Simulation, relax
from solvers.dynamics.drive import Drive
from solvers.dynamics.evolve import Evolver
from solvers.dynamics.simulation import T1Record, central_bubble

PERIOD = 8.0
FRACTION = 4.0
PHASE_NAMES = {v: k for k, v in PHASES.items()}


@pytest.fixture(scope="module")
def relaxed():
    m = fm.voronoi_foam(40, seed=8, boundary="free", lloyd=2)
    assert relax(m).converged
    return m


def film_pairs(m):
    """Set of frozensets of the two faces of every live film (exterior faces as -1)."""
    nb = m.n_bubble_slots
    faces = m.he_bubble.reshape(-1, 2)[m.film_ids()]
    faces = np.where(faces >= nb, -1, faces)
    return {frozenset(p) for p in faces.tolist()}


def outside_as_minus_one(m, faces):
    return tuple(int(f) if f < m.n_bubble_slots else -1 for f in faces)


def test_driven_t1s_are_logged_with_context_and_written_to_the_trajectory(relaxed, tmp_path, monkeypatch):
    m = relaxed.copy()
    n_slots = (m.xy.shape[0], m.height.shape[0], m.b_halfedge.shape[0])
    params = Params()
    sim = Simulation(m, params, RampHold(period=PERIOD), fraction=FRACTION, out=tmp_path, record_every=0.5,
                     vtk=False, progress=False)  # fmt: skip
    assert sim.active == [central_bubble(m)]
    active_xy = m.bubble_centroids()[sim.active[0]]

    # Spy on the mesh's T1 (the faces of the film just before) and on the log callback (the mesh just after).
    before, after = [], []
    real_t1 = m.t1

    def spy_t1(film, length=None):
        f = int(film)
        before.append((f, frozenset(m.he_bubble[2 * f : 2 * f + 2].tolist()), film_pairs(m)))
        return real_t1(film, length=length)

    monkeypatch.setattr(m, "t1", spy_t1)
    logged = sim.evolver.on_t1

    def check_after(ev, t):
        logged(ev, t)
        assert sim.t1_log[-1].event is ev and sim.t1_log[-1].time == t
        m.check()
        assert (m.xy.shape[0], m.height.shape[0], m.b_halfedge.shape[0]) == n_slots  # ids persist, no new slots
        f = ev.film
        # The film keeps its id and its two vertices; it now separates the gained pair.
        assert sorted(m.film_ends()[f].tolist()) == sorted(ev.vertices)
        assert set(m.he_bubble[2 * f : 2 * f + 2].tolist()) == set(ev.gained)
        # Turned about its midpoint (the logged position) and given the new length.
        a, b = m.film_ends()[f]
        assert 0.5 * (m.xy[a] + m.xy[b]) == pytest.approx(ev.position, abs=1e-12)
        assert np.hypot(*(m.xy[b] - m.xy[a])) == pytest.approx(params.t1_new_length, rel=1e-9)
        after.append((film_pairs(m), m.bubble_graph()))

    sim.evolver.on_t1 = check_after
    traj = sim.run(1)
    sim.close()

    log = sim.t1_log
    assert len(log) >= 2, "the inflation should force T1s"
    assert len(before) == len(after) == len(log)
    m.check(geometry=True, near=sim.params.t1_length)
    assert (m.xy.shape[0], m.height.shape[0], m.b_halfedge.shape[0]) == n_slots

    proto = sim.protocol
    for rec, (f_before, pair_before, pairs_before), (pairs_after, graph_after) in zip(log, before, after, strict=True):
        assert isinstance(rec, T1Record)
        ev = rec.event
        assert isinstance(ev, fm.T1Event)
        # When: within the first cycle; the phase is the protocol's at that time, and matches the profile.
        assert 0 < rec.time < PERIOD
        assert rec.cycle == 0
        assert rec.phase == sim.drive.phase(rec.time) == proto.phase(rec.time)
        name = PHASE_NAMES[rec.phase]
        # Phases are half-open intervals [start, end): compare with the profile just ahead of the time.
        s, ds = proto.profile(rec.time), proto.profile(rec.time + 1e-6 * PERIOD) - proto.profile(rec.time)
        expected = {"inflation": ds > 0, "hold_inflated": s == 1 and ds == 0, "deflation": ds < 0,
                    "hold_deflated": s == 0 and ds == 0}  # fmt: skip
        assert expected[name], (rec.time, name, s, ds)
        # What: the film, its four distinct faces, and who lost and gained contact.
        assert ev.film == f_before
        assert len(set(ev.bubbles)) == 4 and ev.bubbles == ev.lost + ev.gained
        assert set(ev.lost) == pair_before  # they shared the film just before
        lost = frozenset(outside_as_minus_one(m, ev.lost))
        gained = frozenset(outside_as_minus_one(m, ev.gained))
        assert lost in pairs_before and gained not in pairs_before
        assert gained in pairs_after and lost not in pairs_after
        if -1 not in gained:
            assert graph_after.has_edge(*gained) and ev.film in graph_after.edges[tuple(gained)]["films"]
        if -1 not in lost:
            assert not graph_after.has_edge(*lost)
        # Where: the film's midpoint, near the inflated bubble (radius ~ sqrt(5) * 2.5 mm at full inflation).
        assert ev.position.shape == (2,)
        assert np.hypot(*(ev.position - active_xy)) < 4 * 5e-3

    # The trajectory written to disk holds the same events, with the outside as -1.
    disk = Trajectory.load(tmp_path / "trajectory.h5")
    t1 = disk.t1
    assert len(t1["time"]) == len(log)
    assert np.array_equal(t1["time"], [r.time for r in log])
    assert np.array_equal(t1["cycle"], [r.cycle for r in log])
    assert np.array_equal(t1["phase"], [r.phase for r in log])
    assert np.array_equal(t1["film"], [r.event.film for r in log])
    assert np.array_equal(t1["lost"], [outside_as_minus_one(m, r.event.lost) for r in log])
    assert np.array_equal(t1["gained"], [outside_as_minus_one(m, r.event.gained) for r in log])
    assert np.array_equal(t1["xy"], [r.event.position for r in log])
    assert {k: v.tolist() for k, v in traj.t1.items()} == {k: v.tolist() for k, v in t1.items()}

    # The frames agree: the first frame after a T1 (and before the next one) has the gained contact, not the lost.
    assert disk.n_frames == int(PERIOD / 0.5) + 1
    times = [r.time for r in log] + [np.inf]
    for k, rec in enumerate(log):
        frame = int(np.searchsorted(disk.time, rec.time, side="right"))
        if frame >= disk.n_frames or disk.time[frame] >= times[k + 1]:
            continue
        fb, _ = disk.films(frame)
        pairs = {frozenset(p) for p in fb.tolist()}
        assert frozenset(t1["gained"][k].tolist()) in pairs
        assert frozenset(t1["lost"][k].tolist()) not in pairs
        assert disk.phase[frame] == proto.phase(disk.time[frame]) and disk.cycle[frame] == 0


def test_t1_on_the_last_step_of_a_segment_survives_the_end_of_the_segment(relaxed):
    """A T1 that happens on the step ending a segment must leave the post-T1 geometry in the mesh.

    The segment is ended exactly at the time of a T1 seen in a longer segment
    (the steps before it are the same), so the T1 falls on its last step.
    """

    def advance_to(t_end):
        m = relaxed.copy()
        drive = Drive(m, RampHold(period=PERIOD), [central_bubble(m)], fraction=FRACTION)
        log = []

        def on_t1(ev, t):
            log.append((t, ev, m.xy.copy(), m.height.copy()))

        Evolver(m, Params(), drive.gas_at, on_t1=on_t1).advance(0.0, t_end)
        return m, log

    _, log = advance_to(PERIOD / 4)  # the inflation ramp
    if not log:
        pytest.skip("no T1 during the inflation ramp")
    t_first = log[0][0]
    m, log = advance_to(t_first)
    if not log or log[-1][0] != t_first:
        pytest.skip("could not place the T1 on the last step of the segment")
    _, ev, xy_after, height_after = log[-1]
    a, b = m.film_ends()[ev.film]
    assert np.hypot(*(m.xy[b] - m.xy[a])) == pytest.approx(Params().t1_new_length, rel=1e-9)
    assert np.array_equal(m.xy, xy_after) and np.array_equal(m.height, height_after)
