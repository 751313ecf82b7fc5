"""analysis.measure: the paper's measurements on a :class:`foammesh.trajectory.Trajectory`.

The same code runs on simulations and reconstructions: cycles and their phases
(:mod:`~analysis.measure.cycles`), displacement fields (:mod:`~analysis.measure.displacement`),
vertex hysteresis loops (:mod:`~analysis.measure.hysteresis`), swirl and the lock-in
(:mod:`~analysis.measure.swirl`), T1 statistics (:mod:`~analysis.measure.t1stats`), mean
squared displacements (:mod:`~analysis.measure.msd`), size and side distributions
(:mod:`~analysis.measure.structure`), energy per cycle and maps
(:mod:`~analysis.measure.energy_series`), stroboscopic averages (:mod:`~analysis.measure.strobe`);
:mod:`~analysis.measure.pipeline` runs them all and writes ``summary.json``, and
:mod:`~analysis.measure.figures` draws the paper's figures.

Imports :mod:`foammesh` only (and :mod:`analysis.reconstruction.frames` to read an
experiment's own frames for the stroboscopic figure); never :mod:`solvers`.
"""
