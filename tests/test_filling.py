"""Initial fills of a hopper: the heap-fill profile conserves the load's fines layer by layer."""

import numpy as np
import pytest

from granseg import filling
from granseg.errors import ParameterError


def _cone(nx=40, ny=60, dx=1e-3, half_angle=15.0, r0=0.0125):
    """Material fraction of a cone (1 inside, 0 outside) on cell centres."""
    x = (np.arange(nx) + 0.5) * dx
    y = (np.arange(ny) + 0.5) * dx
    R = r0 + y * np.tan(np.radians(half_angle))
    return (x[None, :] <= R[:, None]).astype(float), x


@pytest.mark.parametrize("geometry", ["axisymmetric", "planar"])
def test_heap_fill_conserves_each_layer_and_is_fines_rich_on_the_axis(geometry):
    mf, x = _cone()
    c = filling.heap_fill(mf, x, mean=0.1, amplitude=0.4, geometry=geometry)
    w = mf * (x[None, :] if geometry == "axisymmetric" else 1.0)
    rows = np.sum(w * c, axis=1) / np.sum(w, axis=1)
    np.testing.assert_allclose(rows, 0.1, rtol=1e-13)  # every layer holds the mean exactly
    on = mf > 0.5
    assert np.all(c[on] >= 0.0) and np.all(c[on] <= 1.0)
    # richest on the axis, poorest by the wall, falling monotonically with r in each row
    for j in range(mf.shape[0]):
        cj = c[j, on[j]]
        assert cj[0] > 0.1 > cj[-1] and np.all(np.diff(cj) < 0)
    # on the axis c0 = mean (1 + a phi(0)), phi(0) near +1 on a resolved row
    assert c[-1, 0] == pytest.approx(0.1 * (1 + 0.4), rel=0.02)


def test_zero_amplitude_is_well_mixed_and_bad_values_are_named():
    mf, x = _cone()
    np.testing.assert_array_equal(filling.heap_fill(mf, x, mean=0.2, amplitude=0.0), 0.2)
    assert filling.initial_fines(None, mf, x, mean=0.2) == 0.2
    assert filling.initial_fines({"model": "well_mixed"}, mf, x, mean=0.2) == 0.2
    arr = filling.initial_fines({"model": "heap", "amplitude": 0.5}, mf, x, mean=0.2)
    assert arr.shape == mf.shape
    with pytest.raises(ParameterError, match="amplitude 3.0"):
        filling.heap_fill(mf, x, mean=0.5, amplitude=3.0)
    with pytest.raises(ParameterError, match="-0.1"):
        filling.heap_fill(mf, x, mean=0.5, amplitude=-0.1)
    with pytest.raises(ParameterError, match="'pile'"):
        filling.initial_fines({"model": "pile"}, mf, x, mean=0.2)
