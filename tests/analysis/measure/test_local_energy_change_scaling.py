"""The local energy change map: zero for an unchanged foam, ``1/s - 1`` for a foam stretched by ``s``.

Independent truth: film length per area scales as ``1 / s`` when every length of a foam is
multiplied by ``s`` (a honeycomb's is ``2 / (sqrt(3) a)`` for side ``a``), so at the centre of a
stretched honeycomb, with disks of many cells, the film length within the same radius changes
by ``1 / s - 1`` up to the cells the disk's edge cuts (averaged out over a patch of one cell).
"""

import numpy as np
import pytest

import foammesh as fm
from analysis.measure.energy_series import local_energy, local_energy_change


def test_unchanged_foam_gives_zero_inside_and_nan_outside():
    m = fm.honeycomb(12, 12)
    e0 = local_energy(m, 6e-3, resolution=48)
    d = local_energy_change(e0, local_energy(m, 6e-3, grid=(e0.x, e0.y)))
    assert np.isfinite(d).any() and np.isnan(d).any()
    assert np.nanmax(np.abs(d)) == 0.0


def test_stretched_honeycomb_changes_by_one_over_s_minus_one():
    m = fm.honeycomb(16, 16)
    c = m.xy[m.vertex_ids()].mean(axis=0)
    s = 1.1
    m1 = m.copy()
    m1.xy = c + s * (m.xy - c)
    m1.height = s * m.height
    patch = np.linspace(-5e-3, 5e-3, 11)  # one cell about the centre: averages out where the disk cuts cells
    grid = (c[0] + patch, c[1] + patch)
    e0 = local_energy(m, 12e-3, grid=grid)
    d = local_energy_change(e0, local_energy(m1, 12e-3, grid=grid))
    assert np.all(np.isfinite(d))
    assert np.mean(d) == pytest.approx(1 / s - 1, rel=0.03)


def test_maps_on_different_grids_are_refused():
    m = fm.honeycomb(6, 6)
    a = local_energy(m, 6e-3, resolution=16)
    b = local_energy(m, 6e-3, resolution=20)
    with pytest.raises(ValueError, match="one grid"):
        local_energy_change(a, b)
