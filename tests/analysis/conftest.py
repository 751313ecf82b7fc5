"""A synthetic trajectory with known ingredients: a Voronoi foam whose vertices follow the
potential-flow pathlines of a ramp-hold source plus a loop of known sense, and scripted T1s."""

import numpy as np
import pytest

import foammesh as fm
from analysis.measure.cycles import cycles_from_period, phases_from_period
from analysis.measure.displacement import potential_flow_pathlines, ramp_hold
from foammesh.trajectory import Trajectory, frame_record

PERIOD, NPC = 32.0, 16


def synthetic_trajectory(n_bubbles=80, n_cycles=3, seed=2, loop=0.05, y_axis="up"):
    mesh = fm.voronoi_foam(n_bubbles, seed=seed)
    cent = mesh.bubble_centroids()
    bids = mesh.bubble_ids()
    mid = cent[bids].mean(axis=0)
    act = int(bids[np.argmin(np.hypot(*(cent[bids] - mid).T))])
    a0 = float(np.sqrt(mesh.bubble_areas()[act] / np.pi))
    t = np.arange(n_cycles * NPC) * PERIOD / NPC
    a = np.sqrt(ramp_hold(t, PERIOD, a0**2, (1.5 * a0) ** 2))
    xy0 = mesh.xy.copy()
    path = potential_flow_pathlines(xy0, cent[act], a)
    # a loop: tangential offset a quarter period behind the radial motion, CCW for vertices with x > centre
    d = xy0 - cent[act]
    r = np.hypot(*d.T)
    et = np.stack([-d[:, 1], d[:, 0]], 1) / np.maximum(r, 1e-12)[:, None]
    sense = np.where(d[:, 0] > 0, 1.0, -1.0)
    radial = np.hypot(*(path - xy0).transpose(2, 0, 1))
    lag = np.roll(radial, NPC // 4, axis=0)
    path = path + loop * sense[None, :, None] * lag[:, :, None] * et[None] * 4
    rec = frame_record(mesh)
    nt = len(t)
    if y_axis == "down":
        path = path * np.array([1.0, -1.0])
        cent = cent * np.array([1.0, -1.0])
    area = np.repeat(rec["bubble_area"][None], nt, 0)
    area[:, act] = np.pi * a**2
    fb, fl = rec["film_bubbles"], rec["film_length"]
    nf = len(fl)
    # scripted T1s: per cycle one reversible pair (inflation, then deflation) near the site;
    # one irreversible event in cycle 0 only
    rows = []
    for c in range(n_cycles):
        rows.append((c * PERIOD + 2, c, 0, (1, 2), (3, 4)))
        rows.append((c * PERIOD + 18, c, 2, (3, 4), (1, 2)))
    rows.append((5.0, 0, 0, (5, 6), (7, 8)))
    t1 = {
        "time": np.array([r_[0] for r_ in rows]),
        "cycle": np.array([r_[1] for r_ in rows]),
        "phase": np.array([r_[2] for r_ in rows], np.int8),
        "film": np.zeros(len(rows), int),
        "lost": np.array([r_[3] for r_ in rows]),
        "gained": np.array([r_[4] for r_ in rows]),
        "xy": np.repeat(cent[act][None] + 1e-3, len(rows), 0),
    }
    traj = Trajectory(
        time=t,
        cycle=cycles_from_period(t, PERIOD),
        phase=phases_from_period(t, PERIOD),
        vertex_ids=np.arange(len(xy0)),
        vertex_xy=path,
        bubble_ids=np.arange(len(rec["bubble_area"])),
        bubble_xy=np.repeat(cent[None], nt, 0),
        bubble_area=area,
        bubble_pressure=np.full_like(area, np.nan),
        total_film_length=np.full(nt, fl.sum()) * (1 - 0.01 * np.arange(nt) / nt),
        film_offsets=np.arange(nt + 1) * nf,
        film_bubbles=np.tile(fb, (nt, 1)),
        film_length=np.tile(fl, nt),
        t1=t1,
        meta={
            "units": "m",
            "y_axis": y_axis,
            "period": PERIOD,
            "active_bubbles": [act],
            "active_xy": list(cent[act]),
            "source": "synthetic",
        },
    )
    return traj, mesh, sense


@pytest.fixture(scope="session")
def make_synthetic():
    """The factory :func:`synthetic_trajectory` (tests import nothing from this file directly)."""
    return synthetic_trajectory
