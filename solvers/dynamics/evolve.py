"""The production time loop: implicit BDF steps on a mesh, with T1s between steps.

:class:`Evolver` advances an overdamped foam with :class:`solvers.dynamics.bdf.FoamBDF` (sparse
Jacobian pattern, see :mod:`solvers.dynamics.integrate`). After every accepted step it
looks for live films (interior, or on a free cluster's boundary) whose chord fell below
``params.t1_length`` (the Plateau border's size, see :class:`solvers.dynamics.params.Params`)
and flips them through :meth:`foammesh.FoamMesh.t1`, giving the new film the chord
``params.t1_new_length`` (the length hysteresis); a short film that cannot flip
because its bubble has three sides removes that bubble by a T2 instead. After a T1
the films among its four faces are re-bent so that each keeps its area and no other
bubble's area moves; after a T2 the vanished bubble's gas goes to its neighbours and their films
are re-bent to their areas plus an equal share of its area
(:func:`solvers.dynamics.conserve.restore_areas`: a T1 moves films, not gas). Two films of one face
that the step brought through each other (further than the T1 length from a vertex they share: nearer,
inside the Plateau border, two films touch without crossing, see :func:`foammesh.check.check_geometry`) make
contact: the film between them flips, or two films of a vertex zip together up to their crossing
(:mod:`solvers.dynamics.contact`), so no accepted state has crossing films. A T1's own films (re-bent to
the areas, the new film's vertices placed across the old one) may cross too: those contacts are made
right after the T1, before it is reported to ``on_t1``, and a film of the same batch of T1s that a
contact flipped or whose ends it moved flips only if it is still short. Then the
implicit solver carries on from the new topology with its step size, order and the
history of the degrees of freedom the change left alone (:meth:`Evolver._carry`). A step whose
state or rate is non-finite, or moves anything faster than ``params.max_speed``, raises
:class:`solvers.SimulationError` naming the element, with the last good mesh.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.integrate import BDF
from scipy.integrate._ivp.bdf import change_D

from foammesh import FoamMesh, T1Error, T1Event, T2Event
from foammesh.crossings import first_crossing
from foammesh.topology import t1_code
from solvers.dynamics.bdf import FoamBDF
from solvers.dynamics.conserve import restore_areas
from solvers.dynamics.contact import film_chord, pressed_film, zip_films
from solvers.dynamics.drive import t2_heirs
from solvers.dynamics.errors import SimulationError
from solvers.dynamics.integrate import jacobian_sparsity
from solvers.dynamics.params import Params
from solvers.dynamics.pardiso import quiet_blas
from solvers.dynamics.stiff import StructuredFoam, install
from solvers.dynamics.system import FoamSystem


@njit(cache=True)
def _maybe_short(xy: np.ndarray, he_origin: np.ndarray, length: float) -> np.ndarray:
    """Live films whose squared chord is below ``(1.001 length)^2``: a superset of those whose chord
    (``np.hypot``) is below ``length``, found without temporaries (it runs after every step)."""
    out = np.empty(he_origin.shape[0] // 2, dtype=np.int64)
    lim = (1.001 * length) ** 2
    k = 0
    for f in range(out.shape[0]):
        a, b = he_origin[2 * f], he_origin[2 * f + 1]
        if a < 0:
            continue
        dx, dy = xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1]
        if dx * dx + dy * dy < lim:
            out[k] = f
            k += 1
    return out[:k]


@dataclass
class StepStats:
    """Counters of an evolution: accepted steps, rate evaluations, solver restarts, solver carries across
    T1s/T2s (:meth:`Evolver._carry`), cold restarts after a carried solver failed, Jacobians, LU
    factorisations, step attempts rejected (Newton failed or the error test), T1s of two films that
    crossed and zips of two films of a vertex (:mod:`solvers.dynamics.contact`), accepted steps that
    end with two films crossed that neither resolves, linear solves, GMRES iterations on an older
    factorisation (``linear_solver="reuse"``), and the factorisations by cause
    (:attr:`solvers.dynamics.bdf.FoamBDF.lu_reasons`)."""

    steps: int = 0
    rate_evals: int = 0
    restarts: int = 0
    carries: int = 0
    fallbacks: int = 0
    jacobians: int = 0
    factorisations: int = 0
    rejected: int = 0
    contact_t1s: int = 0
    zips: int = 0
    crossings_left: int = 0
    solves: int = 0
    gmres_iterations: int = 0
    lu_causes: dict[str, int] = field(default_factory=dict)


class Evolver:
    """Advance ``mesh`` in place under ``params`` (overdamped), with automatic T1s.

    Parameters
    ----------
    mesh : FoamMesh
        The foam; its positions, heights and topology are updated in place.
    params : Params
        Physical and numerical parameters.
    gas_at : callable, optional
        ``gas_at(t, gas)`` writes the gas content (J) at time ``t`` (s) into the
        array ``gas`` (the drive); default: the gas stays as it is.
    t1 : bool
        Do automatic T1s (default True).
    on_t1 : callable, optional
        Called as ``on_t1(event, t)`` for each T1 done, with the mesh after the T1 and the contacts
        (T1s, zips) of the films it made cross: no two films cross beyond the T1 length of a vertex.
    on_t2 : callable, optional
        Called as ``on_t2(event, t)`` for each T2: a three-sided bubble one of whose
        films fell below ``params.t1_length`` (it cannot T1) vanishes into a vertex. Called once
        the step's topology is final (after its T1s and the contact pass), with the mesh the
        solver goes on from.
    on_step : callable, optional
        Called as ``on_step(t)`` after every accepted step, with the mesh holding the
        step's state (the gas exchange of a permeable foam re-anchors there).
    structured : bool
        Solve the implicit steps with the structured Jacobian and its augmented LU
        (:mod:`solvers.dynamics.stiff`, default) rather than a finite-difference Jacobian with
        the bubble-clique sparsity pattern.
    warm : bool
        Carry the structured solver's step size, order and history across T1s and T2s
        (:meth:`_carry`, default) instead of restarting it cold.
    prescribed : sequence of int
        Bubbles whose gas ``gas_at`` prescribes (the drive's active bubbles). A T2 hands
        the vanished bubble's gas (and area) in equal shares to its neighbouring bubbles
        other than these, so the bubbles' total gas is conserved (to all of them if every
        neighbour is prescribed); a prescribed bubble's own gas is the drive's and is not
        handed on.
    """

    def __init__(
        self,
        mesh: FoamMesh,
        params: Params,
        gas_at: Callable[[float, np.ndarray], None] | None = None,
        *,
        t1: bool = True,
        on_t1: Callable[[T1Event, float], None] | None = None,
        structured: bool = True,
        on_t2: Callable[[T2Event, float], None] | None = None,
        on_step: Callable[[float], None] | None = None,
        warm: bool = True,
        prescribed: Sequence[int] = (),
    ) -> None:
        self.mesh = mesh
        self.params = params
        self.system = FoamSystem(mesh, params)
        self.gas_at = gas_at
        self.do_t1 = t1
        self.on_t1 = on_t1
        self.on_t2 = on_t2
        self.on_step = on_step
        self.t2_count = 0
        self.stats = StepStats()
        self.t1_count = 0
        self.structured = structured
        self.warm = warm
        self.prescribed = {int(b) for b in prescribed}
        self._t1_step: float | None = None  # the first step taken after the last carry (s), this segment
        self._foam: StructuredFoam | None = None
        self._foam_topology: tuple[bytes, ...] = ()
        self._resolving = False  # inside _resolve: a contact's T1 leaves the crossings to it
        self._pending: list[T1Event] = []  # T1s done and not yet reported to on_t1
        self._pending_t2: list[T2Event] = []  # T2s of this step, reported to on_t2 once its T1s and contacts are done

    def _fun(self, t: float, y: np.ndarray) -> np.ndarray:
        if self.gas_at is not None:
            self.gas_at(t, self.mesh.gas)
        self.stats.rate_evals += 1
        return self.system.rate(t, y)

    def _solver(self, t0: float, y0: np.ndarray, t_bound: float) -> BDF:
        self.stats.restarts += 1
        self._live = self._make_solver(t0, y0, t_bound)
        return self._live

    def _make_solver(self, t0: float, y0: np.ndarray, t_bound: float) -> BDF:
        p = self.params
        if self.structured:
            solver = FoamBDF(self._fun, t0, y0, t_bound, rtol=p.rtol, atol=p.atol, max_step=p.max_step,
                             jac=sp.csc_matrix((y0.size, y0.size)))  # fmt: skip
            install(solver, self.structured_foam())
            return solver
        return BDF(
            self._fun, t0, y0, t_bound, rtol=p.rtol, atol=p.atol, max_step=p.max_step,
            jac_sparsity=jacobian_sparsity(self.mesh),
        )  # fmt: skip

    def structured_foam(self, inherit: bool = False) -> StructuredFoam:
        """The structured Jacobian's builder, kept across segments while the topology stays the same.

        Its colouring and its matrix pattern's analysis (ordering, symbolic LU) cost
        about as much as tens of steps, and the drive's corners restart the solver
        four times per cycle without any T1. With ``inherit`` (after a T1 within a
        segment) a new topology's factorisation keeps the previous fill-reducing order
        (a T1 changes a few entries of the pattern; the nested dissection is skipped).
        Without it a builder whose order was inherited is rebuilt with a fresh one, so a
        segment's arithmetic depends only on the mesh at its start (a resumed run then
        repeats the uninterrupted one bit for bit).
        """
        m = self.mesh
        key = (m.he_origin.tobytes(), m.he_bubble.tobytes(), m.pinned.tobytes(), m.v_halfedge.tobytes())
        old = self._foam
        if old is None or key != self._foam_topology or (not inherit and old.inherited):
            perm = None
            if inherit and old is not None and old.layout.solver is not None:
                perm = old.layout.solver.perm
            old = self._foam = StructuredFoam(self.system, self.gas_at, perm=perm)
            self._foam_topology = key
        return old

    def _carry(self, solver: BDF) -> None:
        """Continue ``solver`` from the mesh's state after T1s/T2s, keeping its step size, order and history.

        The state vector's layout survives T1s and T2s (slots keep their ids), so the
        backward differences of the degrees of freedom the topology change left alone
        stay valid; those it moved (the flipped films' vertices, the re-bent films'
        heights, a T2's vertices) restart from their new value and rate,
        ``D[1] = h f``, as a fresh BDF's do. The Jacobian is rebuilt on the new
        topology (keeping the previous fill-reducing order). A cold restart would
        instead begin at order 1 from a tiny step, about 40 steps of warm-up per T1.
        """
        t, y = solver.t, self.system.state()
        changed = np.flatnonzero(y != solver.y)
        d = solver.D
        if self._t1_step is not None and solver.h_abs > 2.0 * self._t1_step:
            # Start from twice the first step the last T1's transient allowed, not from a step the
            # error test would reject three or four times over (a ~10^2 smaller step is typical).
            change_D(d, solver.order, 2.0 * self._t1_step / solver.h_abs)
            solver.h_abs = 2.0 * self._t1_step
        f = self._fun(t, y)
        d[0] = y
        d[1:, changed] = 0.0
        d[1, changed] = solver.h_abs * solver.direction * f[changed]
        solver.y = y
        solver.n_equal_steps = 0
        solver.uncap()
        solver.LU = None
        install(solver, self.structured_foam(inherit=True))
        self.stats.carries += 1

    def _fail(self, msg: str, element: str, t: float, y_good: np.ndarray) -> SimulationError:
        self.system.load(y_good)
        good = self.mesh.copy()
        return SimulationError(f"{msg} at t = {t:.6g} s: {element}", element=element, time=t, last_good=good)

    def _t1s(self, y: np.ndarray, t: float) -> bool:
        """Flip the films that fell below the threshold, then those whose films crossed; True if any was flipped."""
        if not self.do_t1:
            return False
        done = self._threshold_t1s(y, t)
        done = self._contact_t1s(y, t, loaded=done) or done
        # The step's T2s are reported once its topology is final (its T1s and contacts done), as its T1s are.
        pending, self._pending_t2 = self._pending_t2, []
        if self.on_t2 is not None:
            for ev2 in pending:
                self.on_t2(ev2, t)
        return done

    def _contact_t1s(self, y: np.ndarray, t: float, *, loaded: bool) -> bool:
        """Two films of one face that crossed in the last step: their contact, a T1 or a zip
        (:mod:`solvers.dynamics.contact`); True if the mesh changed. A crossing neither resolves is
        counted in ``stats.crossings_left``."""
        m, sysm, p = self.mesh, self.system, self.params
        nv, nf = sysm.nv, sysm.nf
        state = sysm.state() if loaded else y
        pair = first_crossing(m, state[: 2 * nv].reshape(nv, 2), state[2 * nv : 2 * nv + nf], p.t1_length)
        if pair is None:
            return False
        if not loaded:
            sysm.load(y)
        done = self._resolve(pair, t, last=True)
        self._report(t)
        return done

    def _resolve(self, pair: tuple[int, int] | None, t: float, *, last: bool) -> bool:
        """Resolve the crossing ``pair`` of the mesh's state and those that follow it (at most 8), each by
        its contact; True if the mesh changed.

        The T1s done here are left in ``self._pending`` for :meth:`_report`. With ``last`` (the step's
        final contact pass, not the one right after a T1) a crossing left is counted in
        ``stats.crossings_left``."""
        m, p = self.mesh, self.params
        done = False
        self._resolving = True
        try:
            for _ in range(8):
                if pair is None:
                    break
                film = pressed_film(m, pair, 3.0 * p.t1_length)
                if film is not None:
                    self._flip(film, t)
                    self.stats.contact_t1s += 1
                else:
                    faces = sorted({int(m.he_bubble[h]) for f in pair for h in (2 * f, 2 * f + 1)})
                    v = int(next(iter(set(m.he_origin[[2 * pair[0], 2 * pair[0] + 1]].tolist())
                                      & set(m.he_origin[[2 * pair[1], 2 * pair[1] + 1]].tolist())), -1))  # fmt: skip
                    around = sorted({int(m.he_bubble[h]) for h in m.vertex(v).halfedges()}) if v >= 0 else faces
                    before = m.bubble_areas()
                    if zip_films(m, pair) is None:
                        break
                    bub = [b for b in around if b < m.n_bubble_slots]
                    restore_areas(m, bub, before[bub], within=around)
                    self.stats.zips += 1
                done = True
                pair = first_crossing(m, np.nan_to_num(m.xy), m.height, p.t1_length)
        finally:
            self._resolving = False
        if pair is not None and last:
            self.stats.crossings_left += 1
        return done

    def _report(self, t: float) -> None:
        """Hand the T1s done since the last report to ``on_t1``, in the order they were done."""
        pending, self._pending = self._pending, []
        if self.on_t1 is not None:
            for ev in pending:
                self.on_t1(ev, t)

    def _flip(self, f: int, t: float) -> None:
        """T1 on film ``f`` (new chord ``t1_new_length``) with the four faces' areas restored.

        Outside a contact pass, the films that cross after it (the new vertices' films, re-bent by the area
        restore, may cross beyond the Plateau border) make contact at once (:meth:`_resolve`), and only
        then are the T1 and those of its contacts reported to ``on_t1``: a callback sees the state the
        solver goes on from, with no films crossed."""
        m = self.mesh
        nb = m.n_bubble_slots
        before = m.bubble_areas()
        ev = m.t1(f, length=self.params.t1_new_length)
        faces = [int(x) for x in (*ev.lost, *ev.gained) if 0 <= x < nb]
        # A T1 moves films, not gas: the four faces get their areas back from the films among them.
        restore_areas(m, faces, before[faces], within=(*ev.lost, *ev.gained))
        self.t1_count += 1
        self._pending.append(ev)
        if self._resolving:
            return
        pair = first_crossing(m, np.nan_to_num(m.xy), m.height, self.params.t1_length)
        if pair is not None:
            self._resolve(pair, t, last=False)
        self._report(t)

    def _threshold_t1s(self, y: np.ndarray, t: float) -> bool:
        """Flip the films that fell below ``params.t1_length`` (T2 for a three-sided bubble's); True if any."""
        nv = self.system.nv
        m = self.mesh
        tail, head = m.he_origin[0::2], m.he_origin[1::2]
        xy = y[: 2 * nv].reshape(nv, 2)
        near = _maybe_short(xy, m.he_origin, self.params.t1_length)  # after most steps: none
        if near.size == 0:
            return False
        chord = np.full(tail.size, np.inf)
        chord[near] = np.hypot(*(xy[head[near]] - xy[tail[near]]).T)
        short = np.flatnonzero(chord < self.params.t1_length)
        if short.size == 0:
            return False
        codes = [t1_code(m.he_origin, m.he_next, m.he_prev, m.he_bubble, m.exterior, m.pinned, int(f)) for f in short]
        todo = [int(f) for f, c in zip(short, codes, strict=True) if c == 0]
        # A short film of a three-sided bubble cannot T1 (the bubble would keep two sides): the bubble vanishes (T2).
        nb = m.n_bubble_slots
        dying: list[int] = []
        if len(todo) < short.size:
            sides = m.bubble_sides()
            dying = sorted({int(b) for f, c in zip(short, codes, strict=True) if c != 0
                            for b in (m.he_bubble[2 * f], m.he_bubble[2 * f + 1])
                            if b < nb and sides[b] == 3})  # fmt: skip
        if not todo and not dying:
            return False
        self.system.load(y)
        done = False
        for b in dying:
            around = [int(m.he_bubble[h ^ 1]) for h in m.bubble(b).halfedges() if m.he_bubble[h ^ 1] < nb]
            areas = m.bubble_areas()
            gas, area = float(m.gas[b]), float(areas[b])
            try:
                ev2 = m.t2(b)
            except T1Error:
                continue
            # The vanished bubble's gas and area go in equal shares to its free neighbouring bubbles
            # (those whose gas no drive prescribes; the films pass no gas, so none goes outside).
            # A bubble whose gas the drive prescribes takes it along (the drive was removing it).
            free = t2_heirs(around, self.prescribed)
            if b in self.prescribed:
                gas = area = 0.0
            for k in free:
                m.gas[k] += gas / len(free)
            target = areas[around] + np.isin(around, free) * (area / len(free))
            restore_areas(m, around, target, within=ev2.neighbors)
            self.t2_count += 1
            done = True
            self._pending_t2.append(ev2)
        if done:
            self.system.refresh()
            todo = [f for f in todo if m.he_origin[2 * f] >= 0]
        contacts = self.stats.contact_t1s + self.stats.zips
        for f in sorted(todo, key=lambda f: chord[f]):
            if self.stats.contact_t1s + self.stats.zips != contacts and not self._still_short(f):
                continue  # a contact after an earlier T1 of this batch flipped it or moved its ends
            if m.can_t1(f):  # an earlier T1 of this batch may have changed its neighbourhood
                self._flip(f, t)
                done = True
        return done

    def _still_short(self, f: int) -> bool:
        """Whether film ``f`` is live and its chord (mesh state) is below ``params.t1_length``."""
        return bool(self.mesh.he_origin[2 * f] >= 0) and film_chord(self.mesh, f) < self.params.t1_length

    def advance(
        self,
        t0: float,
        t1: float,
        *,
        record_times: Sequence[float] = (),
        on_record: Callable[[float], None] | None = None,
    ) -> float:
        """Advance from ``t0`` to ``t1`` (s); ``on_record(t)`` is called with the mesh at each record time.

        Record times outside ``(t0, t1]`` are ignored. Returns ``t1``.
        """
        rec = sorted(float(r) for r in record_times if t0 < r <= t1)
        if self.gas_at is not None:
            self.gas_at(t0, self.mesh.gas)
        self._t1s(self.system.state(), t0)  # films already below the threshold flip before the first step
        y = self.system.state()
        solver = self._solver(t0, y, t1)
        try:
            with quiet_blas():
                return self._run(solver, t1, rec, on_record)
        finally:
            self._count(self._live)

    def _count(self, solver: BDF) -> None:
        self.stats.jacobians += solver.njev
        self.stats.factorisations += solver.nlu
        self.stats.rejected += getattr(solver, "rejected", 0)
        self.stats.solves += getattr(solver, "nsolve", 0)
        self.stats.gmres_iterations += getattr(solver, "ngmres", 0)
        for why, n in getattr(solver, "lu_reasons", {}).items():
            self.stats.lu_causes[why] = self.stats.lu_causes.get(why, 0) + n

    def _run(self, solver: BDF, t1: float, rec: list[float], on_record: Callable[[float], None] | None) -> float:
        ri = 0
        flipped_last = False
        self._t1_step = None
        carried_at: float | None = None
        carried = False  # the live solver went through a carry
        while True:
            t_prev, y_prev = solver.t, solver.y.copy()
            if solver.status != "running":
                break
            msg = solver.step()
            dt = solver.t - t_prev
            failed = solver.status == "failed"
            bad = "" if failed else self.system.first_bad(solver.y, (solver.y - y_prev) / dt if dt > 0 else None)
            if (failed or bad) and carried:
                # A carried history can mislead the first steps after a violent change (a T1 that leaves
                # a tiny three-sided bubble about to vanish): retry cold from the last good state.
                self._count(solver)
                self.system.load(y_prev)
                solver = self._solver(t_prev, y_prev, t1)
                carried, carried_at = False, None
                self.stats.fallbacks += 1
                continue
            if failed:
                raise self._fail(f"implicit step failed ({msg})", self.system.first_bad(y_prev), t_prev, y_prev)
            if bad:
                raise self._fail("non-finite or runaway step", bad, t_prev, y_prev)
            self.stats.steps += 1
            if carried_at is not None:
                self._t1_step, carried_at = solver.t - carried_at, None
            if ri < len(rec) and rec[ri] <= solver.t:
                dense = solver.dense_output()
                while ri < len(rec) and rec[ri] <= solver.t:
                    self.system.load(dense(rec[ri]))
                    if self.gas_at is not None:
                        self.gas_at(rec[ri], self.mesh.gas)
                    if on_record is not None:
                        on_record(rec[ri])
                    ri += 1
            if self.on_step is not None:
                self.system.load(solver.y)
                self.on_step(solver.t)
            if self.gas_at is not None:
                self.gas_at(solver.t, self.mesh.gas)
            if self._t1s(solver.y, solver.t):
                if solver.t < t1:
                    if self.structured and self.warm:
                        self._carry(solver)
                        carried, carried_at = True, solver.t
                    else:
                        self._count(solver)
                        solver = self._solver(solver.t, self.system.state(), t1)
                    continue
                # A T1 on the segment's last step: the mesh holds the flipped state, not solver.y.
                flipped_last = True
                break
        if not flipped_last:
            self.system.load(solver.y)
        if self.gas_at is not None:
            self.gas_at(t1, self.mesh.gas)
        return t1
