"""The solver's one error type."""

from __future__ import annotations

from typing import Any


class SimulationError(RuntimeError):
    """A step went non-finite or ran away.

    Attributes
    ----------
    element : str
        What went wrong first, e.g. ``"vertex 17"`` or ``"film 42"``.
    time : float
        Simulated time (s) of the last good state.
    last_good : Any
        The last good state (a :class:`foammesh.FoamMesh` copy, or the state
        vector for the small models), for inspection or a restart.
    """

    def __init__(self, message: str, *, element: str = "", time: float = float("nan"), last_good: Any = None) -> None:
        super().__init__(message)
        self.element = element
        self.time = time
        self.last_good = last_good
