"""Variable-order BDF with a full-Newton fallback, for the foam's stiff and nonlinear steps.

:class:`FoamBDF` is scipy's :class:`scipy.integrate.BDF` (the same predictor,
error estimate, order and step-size control; the step loop below follows
scipy's ``_step_impl``, BSD-3-Clause, Copyright (c) 2001-2002 Enthought, Inc.
and 2003- SciPy Developers) with one change: the simplified Newton iteration
of the implicit step refreshes the Jacobian *at the current iterate* when it
converges slowly, instead of giving up and halving the step.

Why: the gas makes the pressure modes ~10^3-10^4 times faster than the tension
modes, so any relative error of the iteration matrix is amplified by
``h |lambda|``. Bretherton's film drag is nonlinear (its slope changes across
the step), so a Jacobian frozen at the previous step stalls the iteration
while a fresh one converges in two or three iterations. With scipy's rule
(halve the step) a cycle of the paper's protocol took ~3x more steps and ~5x
more factorisations; with this one the step count is the accuracy-limited one.

A factorisation of ``I - c J`` costs ~18 solves with it at 10^3 bubbles (``foam bench
step``: LU 10.4 ms, solve 0.56 ms, rate 0.17 ms CPU), so iterations are cheap and
factorisations are not. Hence (i) the factors are kept across step-size and order changes
while ``c = h / alpha_k`` stays within a factor :attr:`FoamBDF.lu_ratio` (2) of the ``c`` they
were made with, as CVODE does (the iteration matrix ``I - c_lu J`` still converges, at a rate
of about ``|1 - c / c_lu|`` on the stiff modes; the residual uses the step's own ``c``, so the
converged solution is the same); (ii) a refresh waits until the contraction is above 0.6,
with up to 10 iterations. Measured (10^3 bubbles, one cycle at ``radius_change=1``): 614 ->
429 factorisations, 2494 -> 2942 solves, 555 -> 566 steps, the same T1s. The step-size
controller's safety factor keeps scipy's dependence on the iterations, counted against
:attr:`FoamBDF.safety_iter` (6, the old limit): counted against the new limit it grew steps
that then failed more often (714 steps).

Two further rules cut the factorisations by a quarter (10^3 bubbles, one cycle at
``radius_change=1``: 429 -> 318 LUs, 566 -> 526 steps, 2956 -> 2495 rate evaluations, the
same 2 T1s). (iii) A refresh is not decided on the first contraction estimate (the ratio of
the first two increments) when it lies between :attr:`FoamBDF.slow_rate` and 1: in the
drive's ramps it read ~0.75 on a Jacobian whose drag slopes were within 1% of the iterate's,
and the refresh, which changed almost nothing, was followed by a contraction of ~0.03; the
estimate starts again from the second increment (a divergence, ratio >= 1, still ends the
iteration). (iv) The iteration stops when its estimated remaining error is below
:attr:`FoamBDF.newton_coef` (0.03) of the error test's scale, scipy's bound
``min(0.03, rtol ** 0.5)`` without its shrinking to 1e-3 at ``rtol = 1e-6`` (CVODE uses 0.1):
the iteration's error then stays a few percent of the local error the step is allowed.
The Radau comparisons (smooth drive, and across the ramp-hold drive's corners) hold with
their tolerances unchanged.

What limits the step, measured attempt by attempt (``foam bench cycles --bubbles N --cycles 1
--radius-change 1``, seed 0; every error test, step-size decision and Newton failure of this class
logged; load 4-8). Steps per segment: ramp up, hold, ramp down, hold; "capped": step-size decisions
whose growth the Newton cap held, of all decisions; "err < 0.02": accepted steps whose error estimate
was below 0.02 of the tolerance.

=========  =====  ===================  ====  ===  =================  ==========  ==========
bubbles    steps  rejected (Newton)    LUs   T1s  steps per segment  capped      err < 0.02
=========  =====  ===================  ====  ===  =================  ==========  ==========
10^3       574    16 (14)              361   3    267, 91, 119, 96   9 / 143     11 %
3 10^3     677    36 (30)              480   6    251, 174, 155, 96  10 / 173    12 %
10^4       522    25 (23)              363   3    182, 84, 160, 95   19 / 143    14 %
3 10^4     741    26 (24)              443   4    343, 75, 140, 182  121 / 208   54 %
=========  =====  ===================  ====  ===  =================  ==========  ==========

The error norm is scipy's RMS over all ``2 nv + nf`` unknowns with the scale ``atol + rtol |y|``,
not a max norm: an error confined to the drive's neighbourhood counts less in a larger foam, so no
tolerance tightens with N. The film heights carry it (median share of the squared norm 0.98-0.99):
their scale is ``atol`` (1 nm) everywhere, a vertex's is ``atol + rtol |x|`` with ``x`` measured from
the disk's centre, where the active bubble is (6 nm there, 250 nm 50 D away). No step was limited by a
film near its T1 length (films shorter than three T1 lengths: 0.000 of the norm) or by the free
boundary (0.001). Up to 3 10^3 bubbles 97-98 % of the norm lies within 10 D of the active bubble;
from 10^4 on, in the holds, the far field takes over (36-52 % of the steps have most of the norm
beyond 30 D, spread film by film out to the boundary, the per-film error flat from 10 to 60 D), and
the far field does move: at 10^4, at the start of the hold, vertices 20-60 D away move at 1-4 um/s
and heights at 0.1-2 um/s, ~60 nm of height in a 0.03 s step. Each drive corner restarts the solver
(an accuracy-limited transient: ``docs/active_t1_study.rst``), each T1 drops the step 300-1000 fold
(20-190 steps to grow back), and the rejected attempts are Newton failures, 6-10 halvings in a row at
the first T1 of a segment (the carry keeps the step before it), not the error test (2-6). Up to 10^4
the steps are ~420 + ~45 per T1. What grows from 10^4 to 3 10^4 is the Newton cap: one Newton failure
at the start of the last hold (t = 24 s, ``h`` = 1.5 ms) held all of its 8 s to 3 % growth a step,
182 steps whose iterations converged in 2 iterations and whose error estimates were 0.000-0.005 (the
controller asked for 3-7 times the step), where 10^4's hold took 95. The 10^5 cycle's 3.6 rate
evaluations a step (4.3 at 3 10^4, 5.2 at 10^4) fits more of these easy, capped steps.

Hence (v) an accepted step whose iteration converged at its first test (2 iterations: Newton is
nowhere near failing at this ``h``) grows the cap by :attr:`FoamBDF.easy_growth` (1.5) instead of
:attr:`FoamBDF.cap_growth` (1.03); steps that needed more iterations keep the slow growth, so the cap
still holds where Newton fails again as the step grows (seen at 10^4 in the ramp down: failures at
0.07-0.25 s with 4-10 iterations a step). Measured with it (same runs, load 4-8): 10^3 573 steps
(357 LUs, 17 rejected), 10^4 524 (385, 29), 3 10^4 524 (450, 27; the last hold 74 steps, 45 of 146
decisions capped, 23 % of the errors below 0.02; 418 CPU s against 493), the same T1s;
``--bubbles 1000 --cycles 10``: 4347 steps against 4393, 2507 LUs against 2400, 78 rejected against 59,
54.9 CPU s against 54.5.

Why each factorisation is made (:attr:`FoamBDF.lu_reasons`; one cycle at ``radius_change=1``, seed 0; at
10^3 and 10^4 with a change of the T1 carry's first step since reverted, 357 and 385 LUs without it, see
``docs/active_t1_study.rst``): at 10^3 bubbles, of 349, 154 are refreshes within the iteration ("slow"),
139 follow a failed iteration on an old Jacobian ("fail"), 5 a halved step, 40 a ``c`` out of the
factors' range (18 step-size, 22 order changes), 11 a new solver or a step cut at a segment's end; at
10^4, of 322: 137, 127, 8, 39, 11; at 3 10^4 (before the carry's first-step change), of 450: 205, 167,
25, 41, 12. 125 of the 154 refreshes and 110 of the 139 failures at 10^3 (114 of 137 and 94 of 127 at
10^4) were on factors made for that very ``c`` (``c / c_lu = 1``: made in this step, or in the last one
at the same step size; a median of one accepted step old before the change): the drag's slope moves too
fast across a step for the Jacobian, not the step coefficient. CVODE's rule (refactor when
``|c / c_lu - 1| > 0.3``, or after 20 steps on the same factors; scale each correction; test the first
increment with the contraction carried from the last solve) therefore does not pay here: at 10^3 (before
the carry's change), 394 factorisations (101 for ``c``: growth below 1.5 is not taken, so each step-size
change exceeds 0.3) against 357, 552 steps, and no factors lived 20 steps; carrying the contraction
alone, with the scaling: 375. An option: (vi) CVODE's scaling (:attr:`FoamBDF.gamrat`). A correction
solved with the factors of ``c_lu`` comes out ``r = c / c_lu`` times too large on the stiff modes and
right on the slow ones; scaled by ``2 / (1 + r)`` every mode contracts at most at ``|r - 1| / (r + 1)``
(1/3 over the kept range) instead of ``|1 - r|`` (up to 1), so fewer iterations on kept factors stall
into a refresh. Measured (consecutive runs on one core, with the reverted carry's first step of the T1
transient): 10^3 349 -> 311 factorisations, 146 -> 124 Jacobians, 2722 -> 2740 solves, 564 -> 572 steps,
9 -> 12 rejected, the same 3 T1s within 0.01 D; 10^4 322 -> 313, 134 -> 126, 2620 -> 2543, 511 -> 516, 9
-> 11, 91.6 -> 85.9 CPU s, the same 3 T1s within 0.005 D; passive gas exact in all. Off by default: in
the hard-driven 100-bubble cycle of ``test_many_t1s_keep_the_solver`` (dozens of T1s) the carried and
the cold-restarted runs then see film 204's second T1 0.075 s apart (limit 0.06 s; 0.017 s without), the
gain at 10^4 is 3 %, and at 3 10^4 (before the carry's change) it loses: 450 -> 470 factorisations, 524
-> 532 steps, 2821 -> 2892 solves, 396 -> 429 CPU s, the same 4 T1s.

What the iteration does before a refresh, logged solve by solve (10^3 bubbles, one cycle at
``radius_change=1``): of 128 failures on an old Jacobian, 84 diverge at the second iteration, most at a
contraction of 1.04-1.16 with a first increment 50-150 times the iteration's tolerance, and 76 come in the
step after one that itself failed and recovered on the Jacobian at its predictor (the Jacobian held at a step's
start is then that predictor's, a step old); the 156 refreshes within the iteration come at a median contraction of
0.8 with the increment a median 22 times the tolerance, and only 15 of them could have converged at that
rate within the iteration budget. Hence (vii) a factorisation that a step makes anyway at its start (its
``c`` left the factors' range, it was halved, or cut at ``t_bound``: :attr:`FoamBDF.fresh_causes`) takes
the full Jacobian at the step's predicted state instead of the one held, the same Jacobian a failure on an
old one takes (:attr:`FoamBDF.fresh_jacobian`). Measured (consecutive runs on one core, the same code
otherwise; steps, LUs, Jacobians, solves, rejected): 10^3 573 -> 552, 357 -> 307, 135 -> 172, 2724 -> 2497,
17 -> 16, the same 3 T1s (the same bubble pairs, 0.02-0.06 s apart); 10^4 524 -> 507, 385 -> 319, 142 -> 195,
2762 -> 2603, 29 -> 22, the same 3 T1s (0.00-0.08 s apart), 119.4 -> 94.6 CPU s (load 5); 3 10^4 (with a
first version that, after a failure on these factors, took the same Jacobian again: one LU more at 10^3)
524 -> 513, 450 -> 446, 175 -> 227, 2821 -> 2898, 27 -> 28, the same 4 T1s (the same bubble pairs, 0.00-0.12 s
apart), 524 CPU s at load 6 against main's 471 at load 2 (not comparable; by the counts ~1 % more): at
3 10^4 the refreshes do not drop (slow 205 -> 219, failed 167 -> 158), so the rule's gain shrinks with the
foam and its extra Jacobians (94 ms each there) about cancel it.

Why the old Jacobian fails, logged solve by solve (10^3 bubbles, one cycle at ``radius_change=1``, with (vii)): at
the 102 failures on an old Jacobian the last increment's scaled norm lies 86 % (median) in its 10 largest entries,
film heights (the vertices hold 4 %), of films whose own stiffness ``c |J_ff|`` is only 0.04-0.2 and whose drag
slopes moved 2-5 fold since the factors were made: their stiffness is their bubbles' pressure (the ``U`` coupling),
so a slope that moved on a handful of films leaves one or two modes of the iteration with a factor beyond one while
every other mode has converged. The more films, the more steps have such a handful: the refreshes and failures were
244 of 552 steps at 10^3, 254 of 507 at 10^4 and 463 of 612 at 10^5. Hence (viii) the increments are mixed
(Anderson's type II mixing over :attr:`FoamBDF.anderson` (3) past differences, :mod:`solvers.dynamics.anderson`): a
least-squares secant on the few modes the increments span, for a few dot products an iteration and no solve; with
it a refresh waits for a contraction above :attr:`FoamBDF.slow_rate_mixed` (0.7), and a divergence on an old
Jacobian goes on for one iteration where the mixing's linear model leaves less than :attr:`FoamBDF.mix_diverged`
(0.5) of the increment. Measured (10^3, one cycle at ``radius_change=1``; steps, LUs, Jacobians, solves): 552 ->
555, 307 -> 259 (slow 135 -> 116, failed 109 -> 71), 172 -> 143, 2497 -> 2644, the same 3 T1s (the same bubble
pairs, 0.043, 0.228 and 0.018 s apart: the second, a film shrinking slowly through the threshold, came at 6.13-6.38
s across every variant below). The depth and the refresh threshold at 10^3 (LUs): depth 3 at 0.6, 0.7, 0.8, 0.9,
0.95: 294, 259, 204, 182, 203; depth 4 at 0.9: 217; with the row scaling below, depth 1, 2, 3, 5 at 0.6: 271, 272,
303, 309, and no mixing at 0.8: 288 (failed 127). In the hard-driven 100-bubble cycle of
``test_many_t1s_keep_the_solver`` (LUs of the carried and the cold-restarted runs, and the largest gap between
their times of one film's T1, limit 0.06 s): no mixing 529, 500, 0.049 s; depth 3 at 0.6: 403, 400, 0.022 s; at
0.7: 346, 364, 0.031 s; at 0.8: 308, 328, 0.061 s; at 0.9: 287, 304, 0.055 s (the steps there are 0.045-0.058 s),
and the largest gap between the two runs' final vertices (limit the new film's length, 0.3 mm): 5.6, 1.9, 81, -,
323 um. 0.7 is the largest threshold measured at which that test holds; 0.9 would save a further ~30 % of the
factorisations. At 10^4 (one cycle, the same measure, one core): 507 -> 493 steps, 319 -> 291 LUs, 195 -> 152
Jacobians, 2603 -> 2714 solves, 92.0 CPU s at load 4.8 -> 83.2 at load 2.1 (at 0.9: 513 steps, 215 LUs, 163
Jacobians, 2898 solves, 80.1 CPU s at load 5.2); 10 cycles at 10^3: 4278 -> 4073, 2162 -> 1857, 1385 -> 1120, 17453
-> 17380, 57.3 CPU s at load 5.7 -> 43.0 at load 2.0 (at 0.9: 4167, 1492, 1150, 18223, 51.8 at load 5.9); the same
T1s (the same bubble pairs; 10^4 0.029, 0.124, 0.015 s apart). Not kept: the film rows of the right-hand side
scaled to the drag slopes at the iterate (the row's diagonal of ``I - c J`` at the iterate over the factors'):
alone 307 -> 295 LUs, with the mixing 214 against 182 (a preconditioner that changes every iteration breaks the
secant's premise of one fixed map).

Measured and not kept (10^3, one cycle, against main's 573 steps and 357 LUs): skipping a refresh when the
contraction predicts convergence within the iteration budget: 584 steps, 359 LUs (140 failures against
128); only the drag's slopes at the predictor (:meth:`~solvers.dynamics.stiff.StructuredFoam.reslope`) for
(vii): 551, 327; (vii) with the full Jacobian also at a refresh within the iteration: 569, 306 but 306
Jacobians against 172; (vii) with :attr:`FoamBDF.lu_ratio` 1.5: 566, 334; the slopes alone after a failed
iteration too (no full Jacobian after the start): 3869 steps, 11096 LUs, the geometry's drift makes every
iteration fail.

(ix) Where the refresh would come (contraction above :attr:`FoamBDF.slow_rate_mixed`), the held factors are first
corrected for the drag slopes at the iterate of the :attr:`FoamBDF.reslope_films` (4) films that dominate the
increment (:class:`~solvers.dynamics.resloped.ReslopedLU`, Woodbury's identity: one solve with the held factors
per film, kept with the factors, whose later corrections reuse them); a refresh follows if the iteration is
still slow or the next increment is larger than the last. Logged solve by solve (one cycle at
``radius_change=1``), the films that hold the slow increment lie within 1.5 D of the active bubble (median 0.7 D
at 10^4 of a 51 D disk, 0.85 D at 10^3), and their slopes moved: after the correction the iteration contracts
at a median 0.2-0.3. A full refresh's first contraction is 0.13, and a Jacobian taken fresh at the predicted
state contracts at only 0.24 (at the failures' 0.33 on a held one), so the stall is the drag law's curvature
over the step on those films rather than the Jacobian's age. Measured (steps, LUs, Jacobians, solves; cost in
solves at a LU = 15.7 / 12.3 solves and a Jacobian = 1.5 / 2.9 at 10^3 / 10^4, ``foam bench step``-like CPU
timings): 10^3 555 -> 563, 259 -> 206 (slow 116 -> 55), 143 -> 151, 2644 -> 3217, cost 6925 -> 6678; 10^4
493 -> 502, 291 -> 223 (slow 139 -> 72), 152 -> 151, 2714 -> 3145, cost 6734 -> 6326 (-6 %); the same 3 T1s
(10^4: 0.02, 0.10, 0.04 s apart). Without the check of the next increment 10^4 took 527 steps, 171 LUs, 3564
solves (cost 6120), 10^3 7143. Not kept: the drag slopes of a Jacobian at the predicted state taken at the
step's own rate estimate ``psi / c`` instead of at the predicted state's forces (10^3: 259 -> 294 LUs), the
correction at a divergence too (179 corrections, failures 75 -> 77), the correction from a contraction of 0.4
(262 LUs); :attr:`FoamBDF.newton_coef` 0.1 alone (CVODE's) at 10^4: 276 LUs, 2566 solves (cost 6376).
At 10^5 bubbles (one cycle, seed 0, Hilbert numbering) the correction trades a fifth of the factorisations
for a quarter more solves: off 572 steps, 489 LUs (slow 255, failed 140), 234 Jacobians, 3996 solves; on 579,
389 (149, 147), 240, 5109, the same 7 T1s; 1871 and 1872 CPU s, but at loads of 5.9 and 1.0, so the CPU cost
is not settled there (a LU costs ~15 solves at 3 10^4, ``foam bench step``); it stays on.

Where the refreshes and failures come, logged solve by solve with (ix) (one cycle at ``radius_change=1``, seed 0;
10^4: 503 steps, 214 LUs of which 67 slow and 82 failed, 147 Jacobians, 3276 solves; 3 10^4: 509, 274 (98, 103),
176, 3591). The failed iterations on an old Jacobian diverge at their second or third increment in 29 and 55 of 82
and 103, and run out of the ``NEWTON_MAXITER`` iterations in 25 and 15 (22 and 11 still contracting). Films carry
the diverging increment (75 and 103 of 82 and 103; its 8 largest entries hold 0.8 of its squared norm), 0.8-2.1 D
from the active bubble (median 1.3 and 1.2 D), films of ordinary length (0.36-1.2 D, none near its T1 length); the
early divergences come in the drive's ramps (52 of 57, 86 of 88), from a first increment a median 170 and 460 times
the tolerance; the Jacobian is a median 6 and 2 accepted steps old, 0-1 in 30 and 41 % of the failures and 50 or
more in 37 and 26 % (the holds' long-kept factors). The refreshes within the iteration are as near (median 1.2 and
1.0 D). The correction (ix) is tried 117 and 139 times and converges without a refresh 42 and 40 times; its columns
are 13 and 14 % of the solves, and where it does not converge the next increment grew (56 of 116, 88 of 138).

Hence (x) on the Jacobian at the step's own predicted state, an iteration whose increment is still
:attr:`FoamBDF.hopeless` (10^4) times the tolerance where it would refresh ends there, without the factorisation:
of such refreshes, those that converged had increments of 4-3220 times the tolerance (10^3-3 10^4), and the 3 solves
above 10^4 at each of 10^3, 10^4 and 3 10^4 all failed, the step halved after them as it is now without them. The
trajectory is the same step for step: 10^3 560 steps, 199 -> 195 LUs, 146 Jacobians, 3207 -> 3197 solves; 10
cycles at 10^3 4202, 1620 -> 1616, 1224, 22330 -> 22320; 10^4 503, 214 -> 211, 147, 3276 -> 3272; 3 10^4 509,
274 -> 270, 176, 3591 -> 3575; the same T1s at the same times.

Measured and not kept (steps, LUs, Jacobians, solves; against 560, 199, 146, 3207 at 10^3 and 4202, 1620, 1224,
22330 over 10 cycles at 10^3). A failure is not predictable from the step before: after a step whose held factors
failed the next one's failed 35 times in 76 at 10^4 (47 in 73 at 10^3), so a factorisation ahead of it costs one
more where it would not have failed; ahead after a step that failed and also refreshed within the iteration: 10^3
558, 216, 168, 3151. The correction (ix) at a failure on held factors with the drag slopes at the predicted state,
before the full Jacobian: 566, 197, 134, 3899. An iteration out of its iterations while it still contracts going on
for as many more as its last contraction needs to reach the tolerance, up to 6 more and without a refresh in them
(with (x)): 10^3 563, 189, 143,
3114; 10 cycles at 10^3 4166, 1481, 1135, 21117 (41 rejected against 66); 10^4 495, 213, 148, 3233 (against 503,
214, 147, 3276); 3 10^4 482, 285, 179, 3670 (against 509, 274, 176, 3591), the same T1s (4 at 3 10^4, 0.00-0.05 s
apart): fewer steps but more factorisations at 3 10^4. With refreshes allowed in the extension, 10^4 took 498,
238, 157, 3375; the extension up to 10 more, refreshes allowed in it, without (x): 10^3 554, 207, 153,
3155.
"""

from __future__ import annotations

import weakref
from typing import Any

import numpy as np
from scipy.integrate import BDF
from scipy.integrate._ivp.bdf import MAX_FACTOR, MAX_ORDER, MIN_FACTOR, change_D
from scipy.integrate._ivp.common import norm

from solvers.dynamics.anderson import Anderson
from solvers.dynamics.resloped import ReslopedLU

#: Newton iterations per implicit solve (scipy uses 4; refreshes restart the count of the rate only).
NEWTON_MAXITER = 10


class FoamBDF(BDF):
    """scipy's BDF whose Newton iteration refreshes a slow Jacobian at the iterate.

    Parameters are those of :class:`scipy.integrate.BDF`; ``jac`` must be a
    callable. ``slow_rate`` is the contraction of successive Newton increments
    above which the Jacobian and its factorisation are recomputed at the current
    iterate (0.6; a factorisation costs ~18 solves, see the module docstring).
    ``newton_coef``: the Newton iteration stops when its estimated error is below this fraction
    of the error test's scale (0.03; see the module docstring).
    ``lu_ratio``: the factors of ``I - c_lu J`` serve steps whose ``c`` is within this
    factor of ``c_lu`` (2). ``safety_iter``: the iteration count the step-size safety
    factor ``0.9 (2 s + 1) / (2 s + iterations)`` is taken against (6). ``min_growth``:
    a step-size increase smaller than this factor is not taken (1.5, as CVODE). After Newton's iteration fails at a
    step ``h``, steps are capped at ``newton_cap * h`` (0.8), a cap that grows by
    ``cap_growth`` (1.03) per accepted step, and by ``easy_growth`` (1.5) per accepted step whose
    iteration converged at its first test (``easy_iter``, 2 iterations). ``fresh_jacobian``: a factorisation a
    step makes at its start for one of ``fresh_causes`` takes the Jacobian at the step's predicted state (True;
    see the module docstring, (vii)). ``gamrat``: corrections solved with
    factors of ``c_lu`` are scaled by ``2 / (1 + c / c_lu)`` (CVODE's; False: see the module docstring).
    ``anderson``: the iteration's increments are mixed over this many past differences
    (:class:`~solvers.dynamics.anderson.Anderson`, 3; 0 for the plain iteration); with it a refresh
    waits for a contraction above ``slow_rate_mixed`` (0.7) instead of ``slow_rate``, and a divergence on
    an old Jacobian goes on once where the mixing's linear model leaves under ``mix_diverged`` (0.5) of
    the increment (module docstring, (viii)). ``reslope_films``: before such a refresh the held factors
    are corrected for the slopes of this many films (4; 0 for none), those that dominate the increment among
    the films whose slope moved by more than a factor ``reslope_min`` (1.1), and up to ``reslope_keep`` (8)
    films once later corrections of the same factors keep the earlier ones (module docstring, (ix)); ``reslopes``
    counts the corrections. ``hopeless``: on the Jacobian at the step's own predicted state, an iteration whose
    increment is still this many times the tolerance where it would refresh ends there instead (1e4; 0 for none;
    module docstring, (x)).
    :meth:`uncap` lifts the cap, and keeps the
    failures before the next accepted step from setting one (after a topology change: a
    step that failed on the old state says nothing about the steps on the new one).
    """

    slow_rate = 0.6
    newton_coef = 0.03
    lu_ratio = 2.0
    safety_iter = 6
    _lu_c = np.nan  # the c = h / alpha of the factors held in self.LU
    _lu_order = 0  # the order of the step the factors in self.LU were made for
    gamrat = False
    min_growth = 1.5
    newton_cap = 0.8
    cap_growth = 1.03
    easy_growth = 1.5
    easy_iter = 2
    _h_cap = np.inf
    rejected = 0  # step attempts thrown away (Newton failed, or the error test), this solver
    _cap_free = False  # no Newton cap until the next accepted step (set after a carry across a T1)
    fresh_jacobian = True
    anderson = 3
    mix_diverged = 0.5
    slow_rate_mixed = 0.7
    reslope_films = 4
    reslope_min = 1.1
    reslope_keep = 8
    reslopes = 0
    hopeless = 1e4
    #: Causes of a factorisation at a step's start whose Jacobian is taken afresh at the step's predicted state.
    fresh_causes = ("step", "order", "halve", "bound")

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        #: Factorisations by cause: "start" (a new or carried solver), "step" / "order" (the step's
        #: ``c`` left the factors' range after a step-size / order change),
        #: "slow" (a refresh within Newton's iteration), "fail" (Newton failed on an old Jacobian),
        #: "halve" (after a failed attempt), "bound" (a step cut at t_bound), "singular" (a Jacobian
        #: at the last good state after a singular matrix).
        self.lu_reasons: dict[str, int] = {}
        # scipy's tolerance is min(0.03, rtol ** 0.5) of the error scale, 1e-3 at rtol 1e-6 (see the class doc).
        self.newton_tol = max(10 * np.finfo(float).eps / self.rtol, self.newton_coef)
        # scipy's wrappers close over the solver, a reference cycle that keeps every finished solver
        # (its Jacobian, history and factors) until the cyclic collector runs, which a long run's large
        # heap makes rare: the evolver restarts a solver at every drive corner and T1, so resident memory
        # grew by ~3 MB a cycle at 10^3 bubbles. The same wrappers on a weak proxy free it at once.
        me: Any = weakref.proxy(self)

        def fun(t: float, y: np.ndarray) -> np.ndarray:
            me.nfev += 1
            return me.fun_single(t, y)

        def fun_vectorized(t: float, y: np.ndarray) -> np.ndarray:
            f = np.empty_like(y)
            for i, yi in enumerate(y.T):
                f[:, i] = me._fun(t, yi)
            return f

        self.fun = fun
        if not self.vectorized:
            self.fun_vectorized = fun_vectorized

    # State set by scipy's untyped BDF.__init__ and updated by the step below (annotations only).
    t: float
    y: np.ndarray
    h_abs: float
    order: int
    LU: Any
    J: Any

    def uncap(self) -> None:
        """Drop the Newton cap on the step size; failures until the next accepted step set none."""
        self._h_cap = np.inf
        self._cap_free = True

    def _factorise(self, c: float, why: str, jac: Any = None) -> Any:
        """Factors of ``I - c J`` (``J = jac`` if given, else ``self.J``), counted under ``why``."""
        self.lu_reasons[why] = self.lu_reasons.get(why, 0) + 1
        lu = self.lu(self.I - c * (self.J if jac is None else jac))
        self._lu_c, self._lu_order = c, self.order
        return lu

    def _keeps(self, c: float) -> str | None:
        """None if the factors made for ``c_lu`` serve a step of ``c``, else why they do not."""
        if 1.0 / self.lu_ratio <= c / self._lu_c <= self.lu_ratio:
            return None
        return "order" if self.order != self._lu_order else "step"

    def _newton(self, t_new, y_predict, c, psi, lu, scale, tol, fresh=False):
        d: Any = 0.0  # the iterate less the predictor (an array after the first increment)
        y = y_predict.copy()
        dy_norm_old = None
        first = True  # the first contraction estimate of this solve is still to come
        # CVODE's scaling of a correction solved with the factors of c_lu: the stiff modes' increments
        # come out c / c_lu times too large, the slow modes' right; 2 / (1 + c / c_lu) splits the error.
        gain = 2.0 / (1.0 + c / self._lu_c) if self.gamrat else 1.0
        mix = Anderson(self.anderson, scale) if self.anderson else None
        diverged = False  # a divergence on an old Jacobian already passed to the mixing in this solve
        slow = self.slow_rate if mix is None else self.slow_rate_mixed
        corrected = False  # the kept factors were corrected for moved slopes in this solve
        after_fix = None  # the increment's norm before the correction, until the next increment
        k = 0
        for k in range(NEWTON_MAXITER):  # noqa: B007 (k is returned)
            f = self.fun(t_new, y)
            if not np.all(np.isfinite(f)):
                break
            rhs = c * f - psi - d
            dy = lu.solve(rhs) if isinstance(lu, ReslopedLU) else self.solve_lu(lu, rhs)
            if gain != 1.0:
                dy *= gain
            dy_norm = norm(dy / scale)
            if not np.isfinite(dy_norm):
                break
            rate = None if dy_norm_old is None else dy_norm / dy_norm_old
            step = dy if mix is None else mix.step(y, dy)
            y += step
            d += step
            if dy_norm == 0 or (rate is not None and rate < 1 and rate / (1 - rate) * dy_norm < tol):
                return True, k + 1, y, d, lu
            if rate is not None and rate >= 1 and not fresh:
                if mix is not None and not diverged and mix.predicted < self.mix_diverged:
                    # The mixing's secant cancels the diverging modes: go on once, against the smaller increment.
                    diverged = True
                    continue
                # Diverging on an old Jacobian: a refresh at this iterate starts from a worse point
                # than the caller's full Jacobian at the predictor does.
                break
            if rate is not None and first and slow < rate < 1:
                # The ratio of the first two increments overstates the contraction of the rest (seen in
                # the ramps: 0.75 on a Jacobian whose drag slopes were within 1%, then 0.03 after a
                # refresh that changed almost nothing): measure it again from the second increment on
                # before paying for a refresh.
                first = False
                dy_norm_old = None
                continue
            room = k < NEWTON_MAXITER - 1
            refresh = rate is not None and rate > slow and room
            try_fix = refresh and not corrected  # a correction of the held factors first (module docstring, (ix))
            if after_fix is not None:  # the first increment on the corrected factors: a refresh if it grew
                refresh, after_fix = refresh or (dy_norm > after_fix and room), None
            if refresh and fresh and self.hopeless and dy_norm > self.hopeless * tol:
                break  # far off on the Jacobian at this step's predictor: no refresh saves the step ((x))
            if refresh:
                update = getattr(self, "jac_update", None)
                try:
                    jac = self.jac(t_new, y) if update is None else update(t_new, y, self.J)
                    fixed = self._resloped(lu, jac, dy, scale) if try_fix else None
                    if fixed is None:
                        lu = self._factorise(c, "slow", jac)
                except RuntimeError:  # a singular or non-finite matrix at a wild iterate: let the step shrink
                    break
                if fixed is not None:
                    lu, corrected, after_fix = fixed, True, dy_norm
                else:
                    self.J = jac
                gain = 1.0
                dy_norm_old = None
                if mix is not None:
                    mix.reset()
                continue
            dy_norm_old = dy_norm
        return False, k + 1, y, d, lu

    def _resloped(self, lu, jac, dy, scale):
        """The kept factors corrected for ``jac``'s slopes on the few films that dominate ``dy``, or None."""
        if not self.reslope_films or getattr(jac, "slope", None) is None:
            return None
        ratio = jac.slope / self.J.slope
        weight = np.abs(dy / scale) * np.abs(1.0 - 1.0 / ratio)
        moved = np.abs(np.log(ratio)) > np.log(self.reslope_min)
        weight = np.where(moved, weight, 0.0)
        k = min(self.reslope_films, weight.size)
        rows = np.argpartition(weight, weight.size - k)[weight.size - k :]
        rows = rows[np.argsort(weight[rows])[::-1]]
        rows = rows[moved[rows]]
        if rows.size == 0:
            return None
        columns = None
        if isinstance(lu, ReslopedLU):  # keep the rows still moved, and their solved columns
            old = lu.rows[moved[lu.rows]]
            rows = np.concatenate([rows, np.setdiff1d(old, rows)])[: self.reslope_keep]
            lu, columns = lu.lu, lu.columns
        self.reslopes += 1
        return ReslopedLU(lu, self.solve_lu, rows, ratio[rows], dy.size, columns)

    def _step_impl(self):
        t = self.t
        D = self.D
        max_step = self.max_step
        min_step = 10 * np.abs(np.nextafter(t, self.direction * np.inf) - t)
        if self.h_abs > max_step:
            h_abs = max_step
            change_D(D, self.order, max_step / self.h_abs)
            self.n_equal_steps = 0
        elif self.h_abs < min_step:
            h_abs = min_step
            change_D(D, self.order, min_step / self.h_abs)
            self.n_equal_steps = 0
        else:
            h_abs = self.h_abs
        atol, rtol, order = self.atol, self.rtol, self.order
        alpha, gamma, error_const = self.alpha, self.gamma, self.error_const
        lu = self.LU
        why = "start"  # the cause of the next factorisation, if lu is None
        current_jac = False
        step_accepted = False
        while not step_accepted:
            if h_abs < min_step:
                return False, self.TOO_SMALL_STEP
            h = h_abs * self.direction
            t_new = t + h
            if self.direction * (t_new - self.t_bound) > 0:
                t_new = self.t_bound
                change_D(D, order, np.abs(t_new - t) / h_abs)
                self.n_equal_steps = 0
                if lu is not None:
                    lu, why = None, "bound"
            h = t_new - t
            h_abs = np.abs(h)
            y_predict = np.sum(D[: order + 1], axis=0)
            scale = atol + rtol * np.abs(y_predict)
            psi = np.dot(D[1 : order + 1].T, gamma[1 : order + 1]) / alpha[order]
            converged = False
            c = h / alpha[order]
            if lu is not None:
                stale = self._keeps(c)  # factors of a step too different from this one (CVODE's rule)
                if stale is not None:
                    lu, why = None, stale
            while not converged:
                if lu is None and self.fresh_jacobian and why in self.fresh_causes:
                    # The factors are made anyway: make them of the Jacobian at this step's predicted state, not
                    # the one the drag's slopes had a step or more ago (see the module docstring, (vii)).
                    try:
                        self.J = self.jac(t_new, y_predict)
                        current_jac = True
                    except RuntimeError:  # a wild predictor: keep the Jacobian held
                        pass
                if lu is None:
                    try:
                        lu = self._factorise(c, why)
                    except RuntimeError:  # a singular or non-finite matrix: a Jacobian at the last good state
                        if current_jac:
                            break
                        self.J = self.jac(t, self.y)
                        current_jac = True
                        why = "singular"
                        continue
                converged, n_iter, y_new, d, lu = self._newton(
                    t_new, y_predict, c, psi, lu, scale, self.newton_tol, current_jac
                )
                if not converged:
                    if current_jac:
                        break
                    self.J = self.jac(t_new, y_predict)
                    lu, why = None, "fail"
                    current_jac = True
            if not converged:
                # Newton's failure, not the error, limits h here: without a cap the controller
                # grows straight back to the failing step (seen in the holds, every other step).
                if not self._cap_free:
                    self._h_cap = min(self._h_cap, self.newton_cap * h_abs)
                h_abs *= 0.5
                change_D(D, order, 0.5)
                self.n_equal_steps = 0
                lu, why = None, "halve"
                self.rejected += 1
                continue
            safety = 0.9 * (2 * self.safety_iter + 1) / (2 * self.safety_iter + n_iter)
            scale = atol + rtol * np.abs(y_new)
            error_norm = norm(error_const[order] * d / scale)
            if not np.isfinite(error_norm):  # NaN compares false: never accept it
                h_abs *= 0.5
                change_D(D, order, 0.5)
                self.n_equal_steps = 0
                lu, why = None, "halve"
                continue
            if error_norm > 1:
                self.rejected += 1
                factor = max(MIN_FACTOR, safety * error_norm ** (-1 / (order + 1)))
                h_abs *= factor
                change_D(D, order, factor)
                self.n_equal_steps = 0
            else:
                step_accepted = True
        self.n_equal_steps += 1
        self._cap_free = False
        self._h_cap *= self.easy_growth if n_iter <= self.easy_iter else self.cap_growth
        self.t = t_new
        self.y = y_new
        self.h_abs = h_abs
        self.LU = lu
        # D^{j+1} y_n = D^j y_n - D^j y_{n-1}, with d = D^{k+1} y_n (scipy's update).
        D[order + 2] = d - D[order + 1]
        D[order + 1] = d
        for i in reversed(range(order + 1)):
            D[i] += D[i + 1]
        if self.n_equal_steps < order + 1:
            return True, None
        error_m_norm = norm(error_const[order - 1] * D[order] / scale) if order > 1 else np.inf
        error_p_norm = norm(error_const[order + 1] * D[order + 2] / scale) if order < MAX_ORDER else np.inf
        error_norms = np.array([error_m_norm, error_norm, error_p_norm])
        with np.errstate(divide="ignore"):
            factors = error_norms ** (-1 / np.arange(order, order + 3))
        delta_order = int(np.argmax(factors)) - 1
        factor = min(MAX_FACTOR, safety * np.max(factors))
        if factor > 1.0:
            factor = max(1.0, min(factor, self._h_cap / self.h_abs))
        if delta_order == 0 and 1.0 <= factor < self.min_growth:
            # A small gain is not worth a new factorisation (CVODE's rule): keep h, keep the LU.
            self.n_equal_steps = 0
            return True, None
        order += delta_order
        self.order = order
        self.h_abs *= factor
        change_D(D, order, factor)
        self.n_equal_steps = 0
        return True, None  # the factors stay: the next step keeps them if its c is close (lu_ratio)
