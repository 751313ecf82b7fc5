"""A bubble narrower than its films' dark bands still holds gas; a wide cell of liquid does not.

Truth by construction: strips of cells between straight films 6 px wide (level 0.27 on bubbles of level
1, blurred 1 px), one-pixel watershed lines on the films' centres. One strip is a squeezed bubble 6 px
between film centres: its bright gap (1 px) is lost in the blur of its two films, and its brightest point (0.40 of the way)
stays under half the way from the films' level to the cells' (as the squeezed small bubbles of a 1:10
bidisperse foam with 6 px films), which flagged it as holding no gas. One wide strip is liquid (level
0.35 all across): it must stay flagged.
"""

import numpy as np
from scipy import ndimage

from analysis.reconstruction.gas import gas_levels
from analysis.reconstruction.segmentation import LINE

W = 6.0  # film width (px)


def _strips():
    lines = [0, 34, 68, 102, 108, 142, 176, 210, 244, 278, 312]  # film centres (x, px); 102-108 the narrow one
    liquid = (210, 244)
    x = np.arange(lines[-1] + 1, dtype=float)
    g = np.ones(x.size)
    g[liquid[0] : liquid[1]] = 0.35
    for c in lines:
        g[np.abs(x - c) < W / 2] = 0.27
    img = ndimage.gaussian_filter(np.tile(g, (60, 1)), 1.0, mode="nearest").astype(np.float32)
    labels = np.zeros(img.shape, dtype=np.int32)
    for k, (a, b) in enumerate(zip(lines[:-1], lines[1:], strict=True), start=1):
        labels[:, a + 1 : b] = k
    labels[:, lines] = LINE
    narrow = labels[0, 105]
    wet = labels[0, 227]
    return img, labels, int(narrow), int(wet)


def test_a_narrow_bubble_holds_gas_and_a_wide_liquid_cell_does_not():
    img, labels, narrow, wet = _strips()
    n = int(labels.max())
    whole = np.ones(n + 1, dtype=bool)
    whole[0] = False
    no_gas, _ = gas_levels(img, labels, 1, 1, whole, 0.0, film_width=W)
    assert not no_gas[narrow]
    assert no_gas[wet]
    assert no_gas.sum() == 1
