"""The segmentation of one frame: its labels, per-region flags and measures, and its errors.

:func:`analysis.reconstruction.segment.segment` makes a :class:`Segmentation`;
:func:`analysis.reconstruction.film_network.check_film_network` checks it;
:mod:`~analysis.reconstruction.skeleton` and :mod:`~analysis.reconstruction.track` read its labels
(:data:`LINE` on the watershed lines, :data:`OUTSIDE` outside the region of interest).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

OUTSIDE = -1
LINE = 0


class SegmentationError(ValueError):
    """An image in which no foam can be segmented (uniform, empty, no bubbles, no film network)."""


class NoFilmNetworkError(SegmentationError):
    """The bubbles are not separated by a connected network of thin films (e.g. a bubbly liquid)."""


@dataclass
class Segmentation:
    """Labelled bubbles of one frame (pixel units: x = column, y = row of the pixel centre).

    Attributes
    ----------
    labels : (rows, cols) int32
        Bubble label 1..n, 0 on the one-pixel watershed lines, -1 outside the region of interest.
    films : {"dark", "bright"}
        The polarity used.
    area : (n + 1,) float
        Pixel count of each label (index 0 unused).
    centroid : (n + 1, 2) float
        Centroid (x, y) of each label.
    border : (n + 1,) bool
        Label cut by the image border or the edge of the region of interest.
    oversize : (n + 1,) bool
        Label larger than ``max_area_factor`` times the median bubble area.
    fill : (n + 1,) float
        Fraction of each region brighter than half the local film depth (the rest is film or liquid).
    no_gas : (n + 1,) bool
        Region whose brightest point stays under :data:`~analysis.reconstruction.gas.MIN_GAS_LEVEL`
        of the way from the films' level to the whole cells' median brightest level: no gas behind
        it (a liquid pool between separated bubbles, a textured band), so no bubble
        (:func:`~analysis.reconstruction.gas.gas_levels`). Default: no region flagged.
    pool : (n + 1,) bool
        Region of the frame's liquid pool: its cells without gas and the cells on its rim that run
        into the liquid (:func:`~analysis.reconstruction.pools.liquid_pools`, set by
        :func:`~analysis.reconstruction.segment.segment`). Default: no region flagged.
    liquid : (n + 1,) float
        Fraction of each region darker than half the local film depth and farther than
        :func:`~analysis.reconstruction.cells.off_film_distance` from every watershed line: liquid that no
        thin film explains (Plateau borders, liquid between separated bubbles).
    stats : dict
        Thresholds and counts, for reports.
    levels : (rows, cols) uint8, optional
        The levels the labels were flooded on (films high, 0 at the bubbles' level), from which
        :mod:`~analysis.reconstruction.filmcentre` reads the films' centre lines. None: not kept.
    """

    labels: np.ndarray
    films: str
    area: np.ndarray
    centroid: np.ndarray
    border: np.ndarray
    oversize: np.ndarray
    fill: np.ndarray
    liquid: np.ndarray = field(default_factory=lambda: np.zeros(1))
    stats: dict[str, Any] = field(default_factory=dict)
    no_gas: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    pool: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    levels: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.no_gas.size == 0:  # no gas levels read (a segmentation made elsewhere): every region may hold gas
            self.no_gas = np.zeros(self.border.shape, dtype=bool)
        if self.pool.size == 0:
            self.pool = np.zeros(self.border.shape, dtype=bool)

    @property
    def n_labels(self) -> int:
        """Number of labelled regions (bubbles, border bubbles and oversize regions)."""
        return int(self.area.shape[0] - 1)

    @property
    def bubbles(self) -> np.ndarray:
        """Labels of the whole bubbles: neither cut by the border, nor oversize, nor without gas, nor in a pool."""
        ok = ~(self.border | self.oversize | self.no_gas | self.pool)
        ok[0] = False
        return np.flatnonzero(ok)
