"""Figure of docs/active_t1_study.rst, "Films pressed into each other": the active bubble of a
100-bubble foam (Lloyd, seed 1) on deflation at 3 D, at the first accepted step whose films cross,
without the contacts (left) and with them (right, same time).

Run from the repository root: ``python docs/figures/active_t1_contact.py`` (about 20 s of CPU).
"""

from __future__ import annotations

import contextlib
from pathlib import Path

import matplotlib.pyplot as plt

from analysis.measure.figures import draw_foam
from foammesh.crossings import first_crossing
from solvers import Params, Simulation
from solvers.dynamics.drive import RampHold
from solvers.dynamics.initial import initial_foam


def state_at_first_crossing(contacts: bool, at: float | None = None):
    """Drive the foam; return (time, mesh copy, crossing pair) at the first accepted state with crossing
    films (``contacts=False``) or at the first accepted state after time ``at``."""
    m = initial_foam(100, "lloyd", seed=1)
    p = Params()
    sim = Simulation(m, p, RampHold(period=32.0), radius_change=3.0, record_every=8.0, vtk=False, progress=False)
    ev = sim.evolver
    if not contacts:
        ev._contact_t1s = lambda y, t, loaded: False
    orig = ev._t1s
    found: list = []

    class StopError(Exception):
        pass

    def t1s(y, t):
        d = orig(y, t)
        if not d:
            ev.system.load(y)
        pair = first_crossing(m, near=p.t1_length)
        if (at is None and pair is not None) or (at is not None and t >= at):
            found.append((t, m.copy(), pair, sim.active[0]))
            raise StopError
        return d

    ev._t1s = t1s
    with contextlib.suppress(StopError):
        sim.run(1)
    return found[0]


def main() -> None:
    t, crossed, pair, b = state_at_first_crossing(False)
    t2, resolved, pair2, _ = state_at_first_crossing(True, at=t)
    fig, axs = plt.subplots(1, 2, figsize=(9, 4.6))
    c = crossed.bubble_centroids()[b]
    right = "no crossing" if pair2 is None else f"films {pair2} cross"
    panels = ((axs[0], crossed, f"no contacts, t = {t:.3f} s: films {pair} cross"),
              (axs[1], resolved, f"with contacts, t = {t2:.3f} s: {right}"))  # fmt: skip
    for ax, m, title in panels:
        draw_foam(ax, m, lw=0.9, color="0.3")
        if m is crossed:
            for f, col in zip(pair, ("tab:red", "tab:blue"), strict=True):
                pts = m.sample_films(64)[f]
                ax.plot(*pts.T, color=col, lw=1.8)
        ax.set_xlim(c[0] - 6e-3, c[0] + 4e-3)
        ax.set_ylim(c[1] - 3e-3, c[1] + 6e-3)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    out = Path(__file__).with_name("active_t1_contact.png")
    fig.savefig(out, dpi=110)
    print(out, t, pair, t2, pair2)


if __name__ == "__main__":
    main()
