"""solvers.dynamics: the force-based dynamics of a foam and its equilibrium.

Parameters (:mod:`~solvers.dynamics.params`), the force kernels and their energy
(:mod:`~solvers.dynamics.forces`, :mod:`~solvers.dynamics.energy`), the state vector
(:mod:`~solvers.dynamics.system`), the structured Jacobian and the linear algebra of the
implicit steps (:mod:`~solvers.dynamics.stiff`, :mod:`~solvers.dynamics.pardiso`), the
integrators (:mod:`~solvers.dynamics.bdf`, :mod:`~solvers.dynamics.integrate`), the time loop
with T1/T2 (:mod:`~solvers.dynamics.evolve`), gas-area conservation after topology changes
(:mod:`~solvers.dynamics.conserve`), drive protocols (:mod:`~solvers.dynamics.drive`),
relaxation to equilibrium (:mod:`~solvers.dynamics.relax`; Newton's method in
:mod:`~solvers.dynamics.newton` on the exact Hessian of :mod:`~solvers.dynamics.hessian`
and the saddle-point matrix of :mod:`~solvers.dynamics.saddle`; Surface Evolver side by
side in :mod:`~solvers.dynamics.surface_evolver`) and the recorded run
(:mod:`~solvers.dynamics.simulation`). ``foam bench forces|step|cycles`` is
:mod:`~solvers.dynamics.bench`.

Imports :mod:`foammesh` only; never :mod:`analysis`.
"""
