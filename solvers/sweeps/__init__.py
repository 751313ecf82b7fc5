"""solvers.sweeps: parameter sweeps of a model on Dask.

:mod:`~solvers.sweeps.runner` runs a model function over a grid or random sample of
parameters on a Dask cluster, resumably, into one CSV; :mod:`~solvers.sweeps.cli` is
``foam sweep SPEC.toml``, its named models and ``foam bench sweep``.

Imports :mod:`foammesh`, :mod:`solvers.dynamics` and :mod:`solvers.models`; never :mod:`analysis`.
"""
