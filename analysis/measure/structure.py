"""Structure of a foam frame: bubble areas (polydispersity), numbers of sides, film lengths.

Works on one trajectory frame: bubble areas (nb,) and the frame's films as bubble pairs
``film_bubbles (nf, 2)`` (-1 = the outside) with lengths ``film_length (nf,)``. The number of
sides of a bubble is the number of films around it (films on the outside count). Areas are
normalised by their mean, film lengths by the mean film length.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.measure.cycles import label_trajectory, strobe_frames


def polydispersity(area: np.ndarray) -> float:
    """Standard deviation over mean of the finite positive bubble areas (dimensionless)."""
    a = np.asarray(area, dtype=float)
    a = a[np.isfinite(a) & (a > 0)]
    if len(a) < 2:
        raise ValueError(f"polydispersity needs at least 2 bubbles with an area, got {len(a)}")
    return float(np.std(a) / np.mean(a))


def side_numbers(film_bubbles: np.ndarray, n_bubbles: int) -> np.ndarray:
    """Number of films around each bubble id 0..n_bubbles-1 (0 for a bubble with none)."""
    fb = np.asarray(film_bubbles, dtype=np.int64).reshape(-1, 2)
    ids = fb[fb >= 0]
    if np.any(ids >= n_bubbles):
        raise ValueError(f"film_bubbles names bubble {int(ids.max())} but there are {n_bubbles} bubble ids")
    return np.bincount(ids, minlength=n_bubbles)


def side_distribution(sides: np.ndarray, max_sides: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """``(n, p(n))`` for n = 3..max_sides over bubbles with at least 3 sides (p sums to 1 over the range)."""
    s = np.asarray(sides)
    s = s[s >= 3]
    n = np.arange(3, max_sides + 1)
    cnt = np.array([np.sum(s == k) for k in n], dtype=float)
    return n, cnt / max(cnt.sum(), 1.0)


def pdf_cdf(values: np.ndarray, bins: np.ndarray | int = 40) -> dict[str, np.ndarray]:
    """Normalised histogram (``centers``, ``pdf``; integrates to 1) and empirical CDF
    (``sorted``, ``cdf``) of the finite values."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    pdf, edges = np.histogram(v, bins=bins, density=True)
    s = np.sort(v)
    return {
        "centers": 0.5 * (edges[1:] + edges[:-1]),
        "pdf": pdf,
        "edges": edges,
        "sorted": s,
        "cdf": np.arange(1, len(s) + 1) / max(len(s), 1),
    }


def short_film_fraction(film_length: np.ndarray, threshold: float) -> float:
    """Fraction of films shorter than ``threshold`` (length units)."""
    fl = np.asarray(film_length, dtype=float)
    fl = fl[np.isfinite(fl)]
    return float(np.mean(fl < threshold)) if len(fl) else float("nan")


def trajectory_structure(traj: Any, short: float = 0.25) -> dict[str, Any]:
    """Structure of a :class:`~foammesh.trajectory.Trajectory`: at the first frame, polydispersity,
    normalised areas, side numbers and normalised film lengths; at the first frame of each cycle
    (and the last frame), the fraction of films shorter than ``short`` x the first frame's mean film
    length (``short_fraction``, with the frame indices ``strobe``)."""
    cyc, _ = label_trajectory(traj)
    a0 = np.asarray(traj.bubble_area[0], dtype=float)
    act = np.searchsorted(traj.bubble_ids, list(traj.meta.get("active_bubbles", [])))
    a = a0.copy()
    a[act] = np.nan
    fb, fl = traj.films(0)
    mean_l = float(np.mean(fl))
    idx = strobe_frames(cyc)
    return {
        "polydispersity": polydispersity(a),
        "area_norm": a[np.isfinite(a) & (a > 0)] / np.nanmean(a[a > 0]),
        "sides": side_numbers(fb, len(traj.bubble_ids))[np.isfinite(a) & (a > 0)],
        "film_norm": fl / mean_l,
        "mean_film_length": mean_l,
        "strobe": idx,
        "short_fraction": np.array([short_film_fraction(traj.films(k)[1], short * mean_l) for k in idx]),
    }
