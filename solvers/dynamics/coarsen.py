"""Quasi-static coarsening: relax, let gas cross the films for a step, relax again.

Gas diffusion is slow next to the films' mechanics (a bubble's area changes in
``A / kappa`` ~ hours, the foam relaxes in ~1 s), so the foam is at mechanical
equilibrium at every instant and only the gas contents evolve:

1. at equilibrium, every bubble's ``d(gas)/dt`` follows from the film fluxes
   (:func:`solvers.dynamics.permeation.face_gas_rates`);
2. the gas takes an explicit step ``dt``;
3. :func:`solvers.relax` finds the new equilibrium at the new contents, with the T1s
   of the films that shrink on the way and the T2s of the bubbles that vanish.

Between 2 and 3 :func:`solvers.dynamics.predictor.predict` moves the foam to the new
equilibrium (the patches where bubbles vanished relaxed alone, the tangent step from the
last equilibrium, chord and Newton steps on one matrix analysis) to relax's own force
criterion. The films it leaves below the T1 length that shrank on the way flip there
(:meth:`_Run._flip_short`, the rule of relax's Newton), and a second predictor pass, on the
same matrix analysis, relaxes the T1s' patches alone and brings the foam back to the
criterion (up to :attr:`_Run.t1_rounds` such passes); relax runs only where the predictor
fell short. Measured on 3000 bubbles: 2-6 factorisations per step with no inertia
correction, against 5-9 Newton iterations and 4-19 factorisations (most of them inertia
corrections where bubbles vanished) from the gas step's geometry. On a 10^4 raft coarsened
to 7961 bubbles (40-60 T2s and 60-90 T1s per step) relax's T1 passes took 9-15 Newton
iterations, one factorisation each, per step; the second predictor pass takes 2
factorisations and 6-7 global steps (4 steps: 19.2 -> 11.6 CPU s, the same T1s and T2s).

The step. Between topological changes von Neumann's law makes each bubble's
``d(gas)/dt = (pi / 3) k g lambda (n - 6)`` depend on its number of sides only, so an
explicit step of the gas is exact for as long as the topology holds (up to the ~1e-4
pressure corrections of :func:`~solvers.dynamics.permeation.von_neumann_rate`). The step
size therefore only bounds how late a T1 or T2 is seen: ``dt = step_fraction <A> / kappa``
with ``<A>`` the mean bubble area, so no bubble's area changes by more than
``|n - 6| step_fraction <A>`` before its new topology is taken into account, and the
number of steps per e-folding of ``<A>`` is constant in the scaling state. Measured on a
150-bubble raft over 2 ``<A> / kappa``: step fractions 0.04, 0.02, 0.01 and 0.005 give the
same bubble count and mean area over time within the noise of single events (60, 55, 57,
64 bubbles left), and the times of the first T2s agree to 0.005 ``<A> / kappa`` between
0.01 and 0.005, so the default 0.01 is converged for the statistics.

Vanishing bubbles. A shrinking bubble that would fall below ``vanish_fraction <A>``
within the step hands its gas to its neighbours at once, in proportion to its outflows
through each film (the route the gas would take), keeping only the gas of a bubble of
area ``t1_length^2 / 4``; the relaxation then squeezes it: its films fall below the T1
length, so a four- or five-sided bubble loses sides by T1s until it is three-sided,
and a T2 removes it (:meth:`foammesh.FoamMesh.t2`). The T2 discards the little gas left,
which is then given to its surviving neighbours: the total gas is conserved to
round-off through every T1 and T2 (T1s move films, not gas). Bubbles on a pinned
container's wall cannot be removed that way (their vertices cannot move; a free
cluster's edge bubbles can, by boundary T1s); once one would fall below the threshold its
films are closed to gas (both sides' fluxes vanish, so the total is still conserved) and
it stays. A relaxation that fails (a film shrinking to nothing against the wall) is
retaken with the bubbles around that film closed to gas from then on.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from foammesh import FoamMesh, T1Error
from foammesh.crossings import first_crossing
from foammesh.trajectory import Trajectory, TrajectoryWriter
from solvers.dynamics.coarsen_io import write_t2
from solvers.dynamics.errors import SimulationError
from solvers.dynamics.newton import flip_films
from solvers.dynamics.newton_blocks import NewtonResult
from solvers.dynamics.params import Params
from solvers.dynamics.permeation import (
    check_permeable,
    face_gas_rates,
    face_pressures,
    film_fluxes,
    interior_bubbles,
    von_neumann_rate,
)
from solvers.dynamics.predictor import predict
from solvers.dynamics.relax import relax
from solvers.dynamics.vanish import vanish

_T2_KEYS = ("time", "bubble", "sides", "xy")
_CLOCK_KEYS = ("time", "bubbles", "steps", "wall_s", "cpu_s")  # summary["progress"], per recorded frame


def coarsen(
    mesh: FoamMesh,
    params: Params,
    duration: float,
    *,
    record_every: float | None = None,
    out: str | Path | None = None,
    step_fraction: float = 0.01,
    vanish_fraction: float = 0.03,
    vtk: bool = True,
    progress: bool = True,
    relax_method: str | None = None,
    stop_bubbles: int | None = None,
    vtk_format: str = "vtkhdf",
    open_outside: bool | None = None,
    predictor: bool = True,
    max_wall: float | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Trajectory:
    """Coarsen ``mesh`` in place quasi-statically for ``duration`` seconds.

    Parameters
    ----------
    mesh : FoamMesh
        The foam; relaxed first, then its gas, geometry and topology evolve in place.
    params : Params
        ``permeability`` (m/s, > 0), tension, gap, ``p_ext``, T1 lengths; ``gamma`` must
        be 1 (an isothermal gas, whose content ``n R T`` is what diffuses).
    duration : float
        Physical time (s) to coarsen for.
    record_every : float, optional
        Interval (s) between recorded frames (default: ``duration / 20``); the first frame
        is the relaxed start, the last the end.
    out : str or Path, optional
        Directory for ``trajectory.h5`` (frames, T1s, and a ``t2`` group of the T2 log),
        the ParaView series (if ``vtk``: ``foam.vtkhdf``, or ``foam.pvd`` + ``.vtu`` frames
        with ``vtk_format="pvd"``) and ``coarsening.json`` (the summary); default: frames
        kept in memory.
    step_fraction : float
        Gas step as a fraction of ``<A> / kappa`` (see the module docstring).
    vanish_fraction : float
        A shrinking interior bubble whose area would fall below this fraction of the mean
        area within a step vanishes in that step.
    vtk : bool
        With ``out``, also write the ParaView series.
    progress : bool
        Show a tqdm bar: over the bubbles to remove with ``stop_bubbles``, else over the
        physical time.
    relax_method : str, optional
        ``method`` passed to :func:`solvers.relax` (default: relax's own).
    stop_bubbles : int, optional
        Stop early (recording the frame) once this few bubbles or fewer are left.
    vtk_format : {"vtkhdf", "pvd"}
        The ParaView series' format (as :class:`solvers.Simulation`'s).
    open_outside : bool, optional
        Whether the films on the outside pass gas (default: a free cluster's do, to the air,
        a pinned container's do not). ``False`` on a free cluster makes a gas-tight raft:
        its total gas is conserved and every bubble, edge ones included (boundary T1s), can
        vanish, the setting for the long-run scaling state.
    predictor : bool
        Start every relaxation from :func:`solvers.dynamics.predictor.predict` (the patches
        where bubbles vanished relaxed alone, then the tangent step from the last
        equilibrium); ``False`` relaxes from the gas step's geometry (the same equilibria,
        several times slower).
    max_wall : float, optional
        Stop after this many seconds of wall-clock time (checked between steps), as if
        ``duration`` had been reached; ``meta["coarsen"]["stopped"]`` then says
        ``"max_wall"``. A ``KeyboardInterrupt`` raised between steps or inside one
        likewise ends the run at the start of the step it interrupted (``"interrupted"``),
        with the frames, logs and files so far.
    should_stop : callable, optional
        Called between steps; once it returns True the run ends there (``"interrupted"``),
        as after ``max_wall`` (a signal handler's flag, say: safer than raising inside a step).

    Returns
    -------
    Trajectory
        The recorded frames and T1s (found by comparing each film's two faces before and
        after every relaxation; a film flipped and flipped back within one is not seen).
        ``meta["t2"]`` is the T2 log (``time`` s, ``bubble`` id, ``sides`` when it was
        doomed, ``xy`` m where it vanished); ``meta["coarsen"]`` the summary: steps,
        T1/T2 counts, gas in the bubbles at the start and end (J), gas given to the
        outside of a free cluster (J), relative drift of the total, unconverged
        relaxations, refused removals, failed (retaken) relaxations, bubbles frozen after them,
        the relaxations' Newton iterations, ``kappa`` (m^2/s), the predictor's tangent and
        chord steps and its patch iterations (:func:`solvers.dynamics.predictor.predict`), the predictions undone
        because they ended with crossing films (``tangled_predictions``; relax took those steps), the
        predictor's fill-reducing orders dropped as their fill grew (``reorders``,
        :data:`solvers.dynamics.predictor.REFILL`),
        ``stopped`` (``""``, ``"max_wall"`` or ``"interrupted"``) and ``progress``: per
        recorded frame its ``time`` (s), ``bubbles``, ``steps`` and the ``wall_s`` and
        ``cpu_s`` (s, this process) since the first frame.

    Raises
    ------
    ValueError
        For a non-positive duration or interval, or parameters that cannot coarsen.
    SimulationError
        If a step's relaxation still fails after closing the bubbles where it failed
        (see :meth:`_Run.step`), with the mesh at the start of that step.
    """
    check_coarsen_args(params, duration, record_every, step_fraction, vanish_fraction)
    if vtk_format not in ("vtkhdf", "pvd"):
        raise ValueError(f"vtk_format must be 'vtkhdf' or 'pvd', got {vtk_format!r}")
    rec_dt = duration / 20.0 if record_every is None else float(record_every)
    run = _Run(mesh, params, out, vtk and vtk_format, {} if relax_method is None else {"method": relax_method})
    run.open_outside = open_outside
    run.predict = predictor and relax_method in (None, "newton")
    run.relax(first=True)
    run.record(0.0)
    n0 = mesh.n_bubbles
    by_bubbles = stop_bubbles is not None and stop_bubbles < n0
    total = n0 - stop_bubbles if by_bubbles and stop_bubbles is not None else duration
    bar = tqdm(total=total, unit="bubble" if by_bubbles else "s", disable=not progress, desc="coarsen")
    t, next_rec = 0.0, rec_dt
    start = time.perf_counter()
    try:
        while t < duration * (1 - 1e-12):
            dt = min(run.step_length(step_fraction), duration - t, next_rec - t)
            run.step(t, dt, vanish_fraction)
            t = next_rec if next_rec - (t + dt) <= 1e-12 * duration else t + dt
            done = stop_bubbles is not None and mesh.n_bubbles <= stop_bubbles
            if max_wall is not None and time.perf_counter() - start >= max_wall:
                run.stopped, done = "max_wall", True
            if should_stop is not None and should_stop():
                run.stopped, done = "interrupted", True
            if done or t >= next_rec * (1 - 1e-12) or t >= duration * (1 - 1e-12):
                run.record(t)
                next_rec = t + rec_dt
            bar.set_postfix(bubbles=mesh.n_bubbles, T2=len(run.t2["time"]), steps=run.steps,
                            t=f"{t * run.kappa / run.area0:.3g} A0/kappa", refresh=False)  # fmt: skip
            bar.update(min(n0 - mesh.n_bubbles, total) - bar.n if by_bubbles else dt)
            if done:
                break
    except KeyboardInterrupt:  # the step undid itself (:meth:`_Run.step`): end with the run so far
        run.stopped = "interrupted"
        run.record(t)
    bar.close()
    return run.finish(t)


def check_coarsen_args(
    params: Params,
    duration: float,
    record_every: float | None = None,
    step_fraction: float = 0.01,
    vanish_fraction: float = 0.03,
) -> None:
    """Raise ``ValueError`` naming the first argument of :func:`coarsen` out of range."""
    check_permeable(params)
    if not duration > 0:
        raise ValueError(f"coarsen duration must be positive (s), got {duration!r}")
    if record_every is not None and not record_every > 0:
        raise ValueError(f"record_every must be positive (s), got {record_every!r}")
    if not 0 < step_fraction <= 0.5:
        raise ValueError(f"step_fraction must be in (0, 0.5], got {step_fraction!r}")
    if not 0 < vanish_fraction < 1:
        raise ValueError(f"vanish_fraction must be in (0, 1), got {vanish_fraction!r}")


class _Run:
    """The state of one coarsening run: gas ledger, logs, writers."""

    def __init__(self, mesh: FoamMesh, params: Params, out: str | Path | None, vtk: str | bool,
                 relax_kw: dict[str, Any]) -> None:  # fmt: skip
        self.mesh, self.params, self.relax_kw = mesh, params, relax_kw
        self.kappa = von_neumann_rate(params)
        self.nb = mesh.n_bubble_slots
        self.gas_start = float(mesh.gas[: self.nb].sum())
        self.area0 = float(np.nanmean(mesh.bubble_areas()))  # m^2, for the progress bar's time unit
        self.clock: list[tuple[float, int, int, float, float]] = []  # per frame: t, bubbles, steps, wall, cpu
        self.clock0 = (0.0, 0.0)
        self.stopped = ""  # why the run ended early: "max_wall" or "interrupted" (coarsen's max_wall)
        self.outside = 0.0  # gas (J) given to the atmosphere around a free cluster
        self.steps = self.unconverged = self.relax_t1 = self.refused = self.failures = self.newton = 0
        self.open_outside: bool | None = None
        self.predict, self.patch_iterations, self.predictor_steps = True, 0, 0
        self.tangled = 0  # predictions that ended with crossing films (undone; relax took the step)
        self.order: tuple | None = None  # the predictor's fill-reducing order, carried from step to step
        self.reorders = 0  # carried orders dropped because their fill grew (predictor.REFILL)
        self.frozen = np.zeros(self.nb, dtype=bool)  # bubbles whose films were closed after a failed relaxation
        self.t1: dict[str, list[Any]] = {k: [] for k in ("time", "cycle", "phase", "film", "lost", "gained", "xy")}
        self.t2: dict[str, list[Any]] = {k: [] for k in _T2_KEYS}
        self.out = None if out is None else Path(out)
        self.frames: list[tuple[float, FoamMesh]] = []
        self.writer: TrajectoryWriter | None = None
        self.series: Any = None
        if self.out is not None:
            self.out.mkdir(parents=True, exist_ok=True)
            meta = dict(units="m", y_axis="up", period=0.0, source="coarsening", params=params.to_dict())
            self.writer = TrajectoryWriter(self.out / "trajectory.h5", meta)
            if vtk == "vtkhdf":
                from foammesh.vtkhdf import VTKHDFWriter

                self.series = VTKHDFWriter(self.out / "foam.vtkhdf")
            elif vtk:
                from foammesh.vtk import SeriesWriter

                self.series = SeriesWriter(self.out / "foam.pvd", background=True)

    # ------------------------------------------------------------ one step
    step_iterations = 150  # a step's relaxation starts near its equilibrium (1-10 Newton iterations, ~90 without
    # the predictor on 10^4 bubbles); one that stalls near round-off stops here, counted in ``unconverged``

    def relax(self, first: bool = False) -> None:
        kw = self.relax_kw if first else {"max_iter": self.step_iterations, **self.relax_kw}
        rep = relax(self.mesh, self.params, **kw)
        self.unconverged += not rep.converged
        self.relax_t1 += rep.t1_count
        self.newton += int(getattr(rep, "newton_iterations", 0))

    def step_length(self, step_fraction: float) -> float:
        """``step_fraction <A> / kappa`` (s)."""
        return step_fraction * float(np.nanmean(self.mesh.bubble_areas())) / self.kappa

    def step(self, t: float, dt: float, vanish_fraction: float, retries: int = 8) -> None:
        """One gas step and relaxation; if the relaxation fails, close the bubbles around the film it failed on.

        A relaxation fails where a film shrinks to nothing and cannot flip (a film with
        an end on a pinned wall, or one whose T1 would cut a free cluster). The step is
        then undone, the (up to four) bubbles around the shortest film of the failed
        state stop exchanging gas for the rest of the run (:attr:`frozen`), and the step
        is retaken, up to ``retries`` times; with the predictor on, the first retake is
        without it (relax from the gas step's geometry) and closes nothing.
        """
        m = self.mesh
        saved = {n: getattr(m, n).copy() for n in FoamMesh.ARRAYS}
        ledger = (self.outside, self.refused, {k: len(v) for k, v in self.t1.items()}, len(self.t2["time"]))
        predict, steps = self.predict, self.steps
        for attempt in range(retries + 1):
            try:
                self._step(t, dt, vanish_fraction)
                self.predict = predict
                return
            except KeyboardInterrupt:  # undo the step, so the run ends in a consistent state
                self._restore(saved, ledger)
                self.predict, self.steps = predict, steps
                raise
            except SimulationError as e:
                bad = e.last_good if e.last_good is not None else m
                self._restore(saved, ledger)
                self.failures += 1
                if predict and attempt == 0:  # first retaken from the gas step's geometry, without the predictor
                    self.predict = False
                    continue
                self.frozen[_faces_of_shortest_film(bad)] = True
        self.predict = predict
        raise SimulationError(f"coarsening step at t = {t:.6g} s: the relaxation failed {retries + 1} times",
                              time=t, last_good=m.copy())  # fmt: skip

    def _restore(self, saved: dict[str, np.ndarray], ledger: tuple) -> None:
        """Undo a step: the mesh arrays, the gas ledger and the logs as :meth:`step` saved them."""
        for n, a in saved.items():
            getattr(self.mesh, n)[...] = a
        self.outside, self.refused = ledger[0], ledger[1]
        for k, n_k in ledger[2].items():
            del self.t1[k][n_k:]
        for k in _T2_KEYS:
            del self.t2[k][ledger[3] :]

    def _step(self, t: float, dt: float, vanish_fraction: float) -> None:
        m, p, nb = self.mesh, self.params, self.nb
        area = m.bubble_areas()
        live = np.isfinite(area)
        done: dict[str, Any] = {"converged": False}
        P = face_pressures(m, p)
        rates = face_gas_rates(m, p, open_outside=self.open_outside)
        with np.errstate(invalid="ignore"):
            dadt = rates[:nb] / (P[:nb] * p.gap)  # d(gas)/dt at fixed pressure: the area's rate to ~1e-4
            low = live & (dadt < 0) & (area + dt * dadt < vanish_fraction * np.nanmean(area))
        removable = interior_bubbles(m) if m.boundary == "pinned" else live  # a free edge can T1 (boundary T1s)
        doomed = low & removable & ~self.frozen
        low |= self.frozen
        q_open = film_fluxes(m, p, open_outside=self.open_outside)
        if low.any():  # doomed bubbles empty at once below; boundary and frozen ones stop exchanging
            rates = face_gas_rates(m, p, low, self.open_outside)
        m.gas[:nb] += dt * rates[:nb]
        self.outside += dt * float(rates[nb:].sum())
        sides = m.bubble_sides()
        for b in np.flatnonzero(doomed):
            self._vanish(int(b), q_open, t + dt, int(sides[b]))
        # Relax, and account for the T1s it did and any T2 of a bubble its flow squeezed out.
        pairs = np.sort(m.he_bubble.reshape(-1, 2), axis=1)
        live = m.b_halfedge[:nb] >= 0
        gas_before = m.gas[:nb].copy()
        sides = m.bubble_sides()
        he = np.flatnonzero(m.he_origin >= 0)
        adj_face, adj_other = m.he_bubble[he], m.he_bubble[he ^ 1]
        centre = m.bubble_centroids()
        if self.predict:  # the geometry is at equilibrium at the start's pressures but where bubbles vanished
            chord0 = _film_chords(m)
            start = {n: getattr(m, n).copy() for n in FoamMesh.ARRAYS}
            with np.errstate(invalid="ignore"):
                gas_ref = np.nan_to_num(P[:nb] * p.gap * m.bubble_areas())
            for _ in range(self.t1_rounds + 1):  # the passes after T1s keep the matrix analysis (same unknowns)
                done = predict(m, p, gas_ref, ftol=self.relax_kw.get("ftol", 1e-10), order=self.order,
                               previous=done.get("foam"))  # fmt: skip
                self.order = done.get("order")
                self.reorders += bool(done.get("reordered"))
                self.patch_iterations += done["patch_iterations"]
                self.predictor_steps += done["steps"]
                if done["converged"] or not done["forces_met"] or not self._flip_short(chord0):
                    break
                gas_ref = m.gas[:nb].copy()  # at equilibrium at its own gas but around the T1s
            if first_crossing(m, near=p.t1_length) is not None:  # the predictor has no crossing guard: relax has
                for n, a in start.items():  # (a 2000-bubble run tangled once in ~130 steps without this, and
                    getattr(m, n)[...] = a  # lost half its bubbles to the tangle 20 steps later)
                done = {"converged": False}
                self.tangled += 1
        if not (self.predict and done["converged"]):  # else relax would stop at once
            self.relax()
        self.steps += 1
        for b in np.flatnonzero(live & (m.b_halfedge[:nb] < 0)):
            others = adj_other[adj_face == b]
            self._hand_over(int(b), gas_before[b], others, centre[b])
            self._log_t2(t + dt, int(b), int(sides[b]), centre[b])
        self._log_t1s(pairs, t + dt)

    t1_rounds = 3  # predictor passes after T1s of the films it left below the T1 length, before relax takes over

    def _flip_short(self, chord0: np.ndarray) -> bool:
        """T1 on every film below the T1 length that shrank since the step's relaxation began (film chords
        ``chord0``, m, per film slot), shortest first; a short film of a three-sided bubble that cannot flip
        removes the bubble (T2). The areas of the bubbles around are restored (a T1 moves films, not gas).
        True if the topology changed. :func:`solvers.dynamics.newton.minimise`'s rule, applied at the
        predictor's equilibrium, so the next predictor pass repairs the T1s' patches locally."""
        m, p = self.mesh, self.params
        films = m.film_ids()
        chord = _film_chords(m)[films]
        pick = (chord < p.t1_length) & (chord < chord0[films])
        short = films[pick][np.argsort(chord[pick])]
        if not short.size:
            return False
        res = NewtonResult()
        changed = flip_films(m, p, short, res, [], fixed_area=False)
        self.relax_t1 += res.t1_count
        return changed

    def _log_t2(self, t: float, b: int, sides: int, xy: np.ndarray) -> None:
        for k, v in zip(_T2_KEYS, (t, b, sides, [float(xy[0]), float(xy[1])]), strict=True):
            self.t2[k].append(v)

    def _vanish(self, b: int, q: np.ndarray, t: float, sides: int) -> bool:
        """Shrink bubble ``b`` to a point (:func:`solvers.dynamics.vanish.vanish`) and share out its gas.

        Its gas goes to its neighbours in proportion to its outflows through each film
        (``q``, :func:`~solvers.dynamics.permeation.film_fluxes` before the step), the
        outside's share to the outside. Returns False (gas untouched, bubble left
        unchanged) if a T1 or the T2 is refused.
        """
        m, p, nb = self.mesh, self.params, self.nb
        he = np.fromiter(m.bubble(b).halfedges(), dtype=np.int64)
        other = m.he_bubble[he ^ 1]
        outflow = np.where(he % 2 == 0, -q[he >> 1], q[he >> 1])
        w = np.maximum(outflow, 0.0)  # zero through closed films
        if not w.sum() > 0:
            w = (other < nb).astype(float)
        try:
            t1s, gas, ev2 = vanish(m, b, p.t1_length, p.t1_new_length)
        except T1Error:
            self.refused += 1
            return False
        for ev in t1s:
            self._log_t1(t, ev.film, ev.lost, ev.gained, ev.position)
        self._share(gas, other, w)
        self._log_t2(t, b, sides, ev2.position)
        return True

    def _share(self, amount: float, faces: np.ndarray, weights: np.ndarray) -> None:
        """Give ``amount`` (J) to ``faces`` in proportion to ``weights``; exterior faces' share goes outside."""
        nb = self.nb
        part = amount * weights / weights.sum()
        inside = faces < nb
        np.add.at(self.mesh.gas, faces[inside], part[inside])
        self.outside += float(part[~inside].sum())

    def _hand_over(self, b: int, gas: float, nbrs: np.ndarray, centre: np.ndarray) -> None:
        """Give the gas a T2 discarded to the live bubbles among ``b``'s former neighbours (or the nearest)."""
        m, nb = self.mesh, self.nb
        alive = np.array([f < nb and m.b_halfedge[f] >= 0 for f in nbrs])
        if alive.any():
            self._share(gas, nbrs[alive], np.ones(int(alive.sum())))
            return
        c = m.bubble_centroids()
        d = np.where(np.isfinite(c[:, 0]), np.hypot(*(c - centre).T), np.inf)
        m.gas[int(np.argmin(d))] += gas

    def _log_t1s(self, pairs: np.ndarray, t: float) -> None:
        """Log the films whose two faces differ from ``pairs`` (the relaxation's T1s)."""
        m = self.mesh
        now = np.sort(m.he_bubble.reshape(-1, 2), axis=1)
        flip = np.flatnonzero((m.he_origin[0::2] >= 0) & (pairs[:, 0] >= 0) & np.any(now != pairs, axis=1))
        mid = 0.5 * (m.xy[m.he_origin[2 * flip]] + m.xy[m.he_origin[2 * flip + 1]])
        for f, x in zip(flip, mid, strict=True):
            self._log_t1(t, int(f), pairs[f], now[f], x)

    def _log_t1(self, t: float, f: int, lost: Any, gained: Any, xy: np.ndarray) -> None:
        nb = self.nb
        row = {"time": t, "cycle": -1, "phase": -1, "film": f, "lost": [int(x) if x < nb else -1 for x in lost],
               "gained": [int(x) if x < nb else -1 for x in gained], "xy": [float(xy[0]), float(xy[1])]}  # fmt: skip
        for k, v in row.items():
            self.t1[k].append(v)

    # ------------------------------------------------------------ recording
    def record(self, t: float) -> None:
        clock = (time.perf_counter(), time.process_time())
        if not self.clock:
            self.clock0 = clock
        row = (t, self.mesh.n_bubbles, self.steps, clock[0] - self.clock0[0], clock[1] - self.clock0[1])
        self.clock.append(row)
        if self.writer is not None:
            self.writer.add_t1_arrays(self._t1_arrays())
            self._t1_written = len(self.t1["time"])
            self.writer.append(self.mesh, time=t)
            if self.series is not None:
                self.series.write(self.mesh, t)
        else:
            self.frames.append((t, self.mesh.copy()))

    _t1_written = 0

    def _t1_arrays(self, start: int | None = None) -> dict[str, np.ndarray]:
        s = self._t1_written if start is None else start
        shapes = {"lost": (-1, 2), "gained": (-1, 2), "xy": (-1, 2)}
        return {k: np.asarray(v[s:], dtype=float if k in ("time", "xy") else np.int64).reshape(shapes.get(k, (-1,)))
                for k, v in self.t1.items()}  # fmt: skip

    def summary(self, t: float) -> dict[str, Any]:
        """The run's figures (see :func:`coarsen`)."""
        gas_end = float(self.mesh.gas[: self.nb].sum())
        drift = (gas_end + self.outside - self.gas_start) / self.gas_start
        return dict(duration=float(t), steps=self.steps, t1_count=len(self.t1["time"]), relax_t1_count=self.relax_t1,
                    t2_count=len(self.t2["time"]), bubbles=self.mesh.n_bubbles, gas_start=self.gas_start,
                    gas_end=gas_end, gas_outside=float(self.outside), gas_drift=float(drift),
                    unconverged=self.unconverged, refused=self.refused, failed_relaxations=self.failures,
                    frozen=int(self.frozen.sum()), newton_iterations=self.newton, kappa=self.kappa,
                    predictor_steps=self.predictor_steps, patch_iterations=self.patch_iterations,
                    tangled_predictions=self.tangled, reorders=self.reorders,
                    stopped=self.stopped,
                    progress={k: [r[i] for r in self.clock] for i, k in enumerate(_CLOCK_KEYS)})  # fmt: skip

    def t2_arrays(self) -> dict[str, np.ndarray]:
        """The T2 log as arrays (``xy`` is ``(n, 2)``)."""
        return {"time": np.asarray(self.t2["time"], dtype=float),
                "bubble": np.asarray(self.t2["bubble"], dtype=np.int64),
                "sides": np.asarray(self.t2["sides"], dtype=np.int64),
                "xy": np.asarray(self.t2["xy"], dtype=float).reshape(-1, 2)}  # fmt: skip

    def finish(self, t: float) -> Trajectory:
        summary = self.summary(t)
        t2 = self.t2_arrays()
        if self.writer is not None:
            assert self.out is not None
            self.writer.add_t1_arrays(self._t1_arrays())
            self.writer.close()
            if self.series is not None:
                self.series.close()
            write_t2(self.out / "trajectory.h5", t2, summary)
            (self.out / "coarsening.json").write_text(json.dumps(summary, indent=1) + "\n")
            traj = Trajectory.load(self.out / "trajectory.h5")
        else:
            times = [f[0] for f in self.frames]
            traj = Trajectory.from_meshes([f[1] for f in self.frames], times, t1_events=self._t1_arrays(0),
                                          meta=dict(period=0.0, source="coarsening"))  # fmt: skip
        traj.meta = {**traj.meta, "t2": t2, "coarsen": summary}
        return traj


def _film_chords(mesh: FoamMesh) -> np.ndarray:
    """Chord (m) of every film slot (NaN on dead ones)."""
    ends = mesh.he_origin.reshape(-1, 2)
    d = mesh.xy[ends[:, 1]] - mesh.xy[ends[:, 0]]
    return np.where(ends[:, 0] >= 0, np.hypot(d[:, 0], d[:, 1]), np.nan)


def _faces_of_shortest_film(mesh: FoamMesh) -> np.ndarray:
    """Bubble ids around the shortest live film of ``mesh``: its two faces and the two at its ends."""
    nb = mesh.n_bubble_slots
    f = mesh.film_ids()
    g = int(f[np.argmin(mesh.film_arcs()[0][f])])
    faces = [mesh.he_bubble[2 * g], mesh.he_bubble[2 * g + 1],
             mesh.he_bubble[mesh.he_next[2 * g] ^ 1], mesh.he_bubble[mesh.he_next[2 * g + 1] ^ 1]]  # fmt: skip
    return np.array([int(x) for x in faces if 0 <= x < nb], dtype=np.int64)
