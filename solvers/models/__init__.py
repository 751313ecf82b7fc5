"""solvers.models: the paper's reduced models.

The three-film model (:mod:`~solvers.models.three_film`), the four-bubble cluster and its
phase diagram (:mod:`~solvers.models.four_bubble`), the spring network
(:mod:`~solvers.models.springs`), and the statistical edge-length model with its figures
(:mod:`~solvers.models.edge_model`, :mod:`~solvers.models.edge_model_figures`).

Imports :mod:`foammesh` and :mod:`solvers.dynamics`; never :mod:`analysis`.
"""
