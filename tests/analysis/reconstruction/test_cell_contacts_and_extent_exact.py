"""The cells' contacts and a set of cells' extent, computed in one pass over the labels, are exactly what
their definitions give when evaluated pixel by pixel with numpy: two labels touch where both lie in the
3x3 neighbourhood of one watershed-line pixel or side by side; the extent is the pixel count and the
bounding box of the chosen labels' pixels."""

import numpy as np
import pytest

from analysis.reconstruction.components import labels_extent
from analysis.reconstruction.pools import touching

RNG = np.random.default_rng(11)


def _many_neighbours() -> np.ndarray:
    """One region above a row of line pixels, 40 narrow regions below it: a label with 40 neighbours."""
    lab = np.zeros((30, 200), np.int32)
    lab[:14] = 1
    for j in range(40):
        lab[15:, 5 * j : 5 * j + 4] = j + 2
    return lab


LABELS = [
    RNG.integers(-1, 30, (60, 70)).astype(np.int32),  # noise: lines, outside and labels everywhere
    np.where(RNG.random((50, 40)) < 0.3, 0, RNG.integers(1, 6, (50, 40))).astype(np.int32),
    _many_neighbours(),
    np.zeros((5, 6), np.int32),
    np.full((4, 4), -1, np.int32),
]


def _pairs_by_definition(lab: np.ndarray) -> set[tuple[int, int]]:
    rows, cols = lab.shape
    pad = np.pad(lab, 1, constant_values=-1)
    out = set()
    for r, c in zip(*np.nonzero(lab == 0), strict=True):
        around = pad[r : r + 3, c : c + 3].ravel()
        vals = sorted({int(v) for i, v in enumerate(around) if i != 4 and v > 0})
        out |= {(a, b) for i, a in enumerate(vals) for b in vals[i + 1 :]}
    for a, b in ((lab[:, :-1], lab[:, 1:]), (lab[:-1], lab[1:])):
        sel = (a > 0) & (b > 0) & (a != b)
        out |= {(min(x, y), max(x, y)) for x, y in zip(a[sel].tolist(), b[sel].tolist(), strict=True)}
    return out


@pytest.mark.parametrize("lab", LABELS)
def test_touching_pairs_are_the_defined_contacts_each_once(lab):
    n = max(int(lab.max()), 0)
    got = touching(lab, n)
    assert got.shape[1] == 2
    assert [tuple(p) for p in got.tolist()] == sorted(_pairs_by_definition(lab))


@pytest.mark.parametrize("lab", LABELS)
def test_extent_is_the_chosen_labels_pixels_and_box(lab):
    n = max(int(lab.max()), 0)
    for keep in (RNG.random(n + 1) < 0.5, np.ones(n + 1, dtype=bool), np.zeros(n + 1, dtype=bool)):
        inside = (lab > 0) & keep[np.maximum(lab, 0)]
        rr, cc = np.nonzero(inside)
        px, box = labels_extent(lab, keep)
        assert px == rr.size
        assert box == (None if rr.size == 0 else (cc.min(), rr.min(), cc.max() + 1, rr.max() + 1))
