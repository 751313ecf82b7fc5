"""Physical and numerical parameters of the dynamic model, in SI units.

Defaults match the paper's experiment (Kroo, Bull, Prakash, "Active Foam"):
5 mm bubbles in a 1 mm Hele-Shaw gap, a soap film of tension twice a surface
tension of ~25 mN/m, atmospheric gas (ideal, isothermal), and plate drags that
give relaxation times of 0.1-1 s (the paper's range). With these drags a
vertex on films of length ``l`` relaxes in ``tau_v ~ vertex_drag * l / (lambda g)``
(0.3 s at l = 3 mm) and a film's bulge in ``tau_f ~ film_drag c^2 |dh/dt|^(-1/3) / (8 lambda g)``
(with Bretherton's 2/3 drag, ~0.1 s for a 3 mm film moving at 1 mm/s).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

#: Force models (see :mod:`solvers.dynamics.forces`).
MODELS = ("paper", "variational")


#: Choices of :attr:`Params.linear_solver`.
LINEAR_SOLVERS = ("auto", "direct", "reuse", "iterative")


@dataclass
class Params:
    """Parameters of the force model and the integration (SI units).

    Attributes
    ----------
    tension : float
        Film tension lambda (N/m), twice the liquid's surface tension (two faces).
    gap : float
        Plate gap g (m); bubble volume is ``gap * area``. Overrides the mesh's.
    p_ext : float
        Pressure outside the foam (Pa): the atmosphere around a free cluster, and
        beyond the boundary films of a pinned container (see :mod:`solvers.dynamics.forces`).
    gamma : float
        Polytropic exponent of the gas, ``P V**gamma = gas``; 1 is isothermal (the paper).
    vertex_drag : float
        Linear plate drag on a vertex, beta_v (N s/m): force ``-beta_v * velocity``.
    film_drag : float
        Film drag coefficient beta_f (N s**a / m**(1+a), a = ``film_drag_exponent``):
        force ``-beta_f * c * |dh/dt|**a * sign(dh/dt)`` on a film of chord c (the
        default gives a 3 mm film's bulge a ~0.1 s relaxation at 1 mm/s).
    film_drag_exponent : float
        Exponent a of the film drag: 2/3 is Bretherton's law (the paper), 1 is linear.
    film_drag_crossover : float
        Speed u0 (m/s) below which the film drag turns linear (the secant of the power
        law at u0): ``D(w) = beta_f c w (w^2 + u0^2)^((a - 1) / 2)``. Bretherton's law holds
        at finite capillary number; at rest a pure power law would make the overdamped
        rate non-smooth. 1e-5 m/s is ~1% of the drive's speed near the active bubble.
    vertex_mass : float
        Vertex mass m_v (kg), inertial model only.
    film_mass : float
        Film mass m_f (kg), inertial model only.
    model : {"paper", "variational"}
        ``"paper"``: the SI's force balance (vertex: tensions along the arc tangents;
        film: pressure on the chord minus the tension's normal component).
        ``"variational"``: minus the exact gradient of the free energy (same equilibria).
    t1_length : float
        A film whose chord falls below this (m) is flipped by a T1. Physically the
        critical length of a wet foam's T1: a film shorter than about the Plateau
        border's radius r_pb cannot stand between two borders (they touch and merge
        into a four-fold vertex, which is unstable). In the paper's dry Hele-Shaw
        foam (liquid fraction of a few per cent, 5 mm bubbles, 1 mm gap) r_pb is
        ~0.1-0.5 mm; the default 0.1 mm is the dry end, 1/50 of a bubble diameter.
        Measured (400 bubbles, radius change 1 D): 7 T1s in 4 cycles at 0.1 mm, 9
        at 0.3 mm, 14 at 0.5 mm. The same length is the border's size within which two
        films of a vertex may meet again without crossing (the evolver's contacts act
        beyond it; :func:`foammesh.check.check_geometry` with ``near=t1_length``).
    t1_new_length : float
        Chord (m) given to a film after its T1: larger than ``t1_length`` so it does
        not flip back at once (the length hysteresis): the two borders separate at
        about their own size, and the new film then grows on the vertices'
        relaxation time (0.1-1 s) far faster than the drive (8 s ramps) shortens
        it. Measured: new films reach 1-5 mm within ~0.3 s, and 0.15 mm instead of
        0.3 mm changes no T1 of the run above.
    rtol, atol : float
        Relative tolerance and absolute tolerance (m) of the adaptive integrators.
    max_step : float
        Largest time step (s) the adaptive integrators may take.
    max_speed : float
        A vertex or film faster than this (m/s) is a runaway: the step raises
        :class:`solvers.SimulationError`.
    permeability : float
        Gas permeability k of the films (m/s): gas flux per film area per pressure
        difference, ``d(n R T)/dt = k (l g) (P_other - P_own)`` through a film of arc
        length ``l`` (Princen and Mason's k; ~1e-4 to 1e-3 m/s for air through soap films).
        0 (the default) is an impermeable foam; see :mod:`solvers.dynamics.permeation`.
    linear_solver : {"auto", "direct", "reuse", "iterative"}
        The implicit step's linear solve (:mod:`solvers.dynamics.stiff`): ``"direct"``
        sparse LU (PARDISO; SuperLU without MKL) of every step matrix; ``"reuse"``
        GMRES preconditioned by the solver's last LU, a new LU only once the iterations
        cost one (:mod:`solvers.dynamics.reuse`); ``"iterative"`` GMRES preconditioned
        by an incomplete LU of the same matrix; ``"auto"`` chooses by size
        (:func:`solvers.dynamics.krylov.choose`): ``"direct"`` below
        :data:`solvers.dynamics.krylov.REUSE_FROM` unknowns (~1.25·10^5 bubbles), ``"reuse"``
        from there, where an LU costs many GMRES iterations.
    """

    tension: float = 0.05
    gap: float = 1e-3
    p_ext: float = 101325.0
    gamma: float = 1.0
    vertex_drag: float = 5e-3
    film_drag: float = 0.5
    film_drag_exponent: float = 2.0 / 3.0
    film_drag_crossover: float = 1e-5
    vertex_mass: float = 1e-7
    film_mass: float = 1e-7
    model: str = "paper"
    t1_length: float = 1e-4
    t1_new_length: float = 3e-4
    rtol: float = 1e-6
    atol: float = 1e-9
    max_step: float = 1.0
    max_speed: float = 100.0
    permeability: float = 0.0
    linear_solver: str = "auto"

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first parameter out of range."""
        positive = ("tension", "gap", "gamma", "vertex_drag", "film_drag", "film_drag_exponent", "vertex_mass",
                    "film_drag_crossover")  # fmt: skip
        for name in positive + ("film_mass", "t1_length", "rtol", "atol", "max_step", "max_speed"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and v == v and v > 0 and v != float("inf")):
                raise ValueError(f"parameter {name} must be a positive finite number, got {v!r}")
        k = self.permeability
        if not (isinstance(k, int | float) and k == k and 0 <= k < float("inf")):
            raise ValueError(f"parameter permeability must be a finite number >= 0 (m/s), got {k!r}")
        if not self.p_ext >= 0:
            raise ValueError(f"parameter p_ext must be >= 0 Pa, got {self.p_ext!r}")
        if self.t1_new_length <= self.t1_length:
            raise ValueError(f"parameter t1_new_length ({self.t1_new_length}) must exceed t1_length ({self.t1_length})")
        if self.model not in MODELS:
            raise ValueError(f"parameter model must be one of {MODELS}, got {self.model!r}")
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(f"parameter linear_solver must be one of {LINEAR_SOLVERS}, got {self.linear_solver!r}")

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (for TOML/JSON/HDF5 metadata)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Params:
        """Build from a dict, refusing unknown keys by name."""
        known = {f.name for f in fields(cls)}
        bad = sorted(set(d) - known)
        if bad:
            raise ValueError(f"unknown parameter {bad[0]!r} (known: {', '.join(sorted(known))})")
        return cls(**d)


def plateau_border_radius(liquid_fraction: float, diameter: float = 5e-3, gap: float = 1e-3) -> float:
    """Radius r (m) of the Plateau borders of a Hele-Shaw foam holding ``liquid_fraction`` of its volume.

    The liquid of a dry-ish foam between two plates sits in the surface Plateau borders, where each
    film meets each plate: a meniscus of radius r on either side of the film, of cross-section
    ``2 (1 - pi/4) r^2``, along every film at both plates. For a honeycomb of bubbles of equivalent
    diameter ``D`` (area ``A = pi D^2 / 4``, film of length ``s = sqrt(2 A / (3 sqrt 3))``, film length
    per area ``2 / (sqrt(3) s)``) the liquid per foam volume is

    ``phi = 2 * 2 (1 - pi/4) r^2 * 2 / (sqrt(3) s) / gap``.

    The vertical borders at the vertices (``(sqrt 3 - pi/2) r^2`` each, two a bubble) add ~5 % at
    5 mm bubbles in a 1 mm gap and are left out; the borders cannot be wider than the half gap (the
    two menisci of a film then meet), so a ``liquid_fraction`` needing ``r > gap / 2`` is refused.

    Parameters
    ----------
    liquid_fraction : float
        Liquid volume over foam volume, in (0, 1) (the paper's foams: "under ten percent").
    diameter : float
        Mean equivalent bubble diameter D (m).
    gap : float
        Plate gap g (m).

    Returns
    -------
    float
        The borders' radius of curvature r (m).

    Raises
    ------
    ValueError
        For a fraction outside (0, 1), a non-positive size, or a border wider than ``gap / 2``.
    """
    if not 0 < liquid_fraction < 1:
        raise ValueError(f"liquid_fraction must be in (0, 1), got {liquid_fraction!r}")
    if not (diameter > 0 and gap > 0):
        raise ValueError(f"diameter and gap must be positive (m), got {diameter!r}, {gap!r}")
    area = np.pi * diameter**2 / 4
    side = np.sqrt(2 * area / (3 * np.sqrt(3)))
    per_r2 = 2 * 2 * (1 - np.pi / 4) * 2 / (np.sqrt(3) * side) / gap  # phi / r^2 (1/m^2)
    r = float(np.sqrt(liquid_fraction / per_r2))
    if r > gap / 2:
        raise ValueError(f"liquid_fraction {liquid_fraction} needs borders of radius {r:.3g} m, wider than the "
                         f"half gap {gap / 2:.3g} m: not a dry Hele-Shaw foam")  # fmt: skip
    return r


def wet_t1_length(liquid_fraction: float, diameter: float = 5e-3, gap: float = 1e-3) -> float:
    """T1 threshold chord (m) of a Hele-Shaw foam at ``liquid_fraction``: the Plateau borders' size.

    A border of radius r at a vertex, where films meet at 120 degrees, covers a length ``r / sqrt 3``
    of each film from the vertex (the meniscus arcs are tangent to the two films bounding it); the
    borders at a film's two ends touch, and the film cannot stand between them, once its chord is
    below ``2 r / sqrt 3``. That is the value returned, with r from :func:`plateau_border_radius`;
    use it as :attr:`Params.t1_length` (and a :attr:`Params.t1_new_length` above it). At 5 mm
    bubbles in a 1 mm gap: 0.27 mm at 2 % liquid, 0.43 mm at 5 %, 0.56 mm at 8.5 %.

    Parameters
    ----------
    liquid_fraction, diameter, gap : float
        As :func:`plateau_border_radius` (dimensionless, m, m).

    Returns
    -------
    float
        The chord ``2 r / sqrt(3)`` (m).
    """
    return 2 * plateau_border_radius(liquid_fraction, diameter, gap) / np.sqrt(3)
