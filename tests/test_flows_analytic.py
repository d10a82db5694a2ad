"""Analytic flow sources: the formulas of granseg.flows.analytic and their contract datasets."""

import numpy as np
import pytest

from granseg import io
from granseg.errors import ParameterError
from granseg.flows import analytic


def test_lens_drum_kinematics():
    """gamma = omega R^2 / delta0^2 (19.3 1/s for the Schlick drum), surface speed gamma delta0,
    v_y continuous at the layer base, solid-body rotation below, half-disk material."""
    R, d0, w = 0.075, 0.0148, 0.75
    ds = analytic.lens_drum(radius=R, delta0=d0, omega=w, nx=200, ny=400)
    gamma = w * R**2 / d0**2
    assert ds.attrs["flow_shear_rate_per_s"] == pytest.approx(gamma)
    assert gamma == pytest.approx(19.26, abs=0.01)
    x, y = ds.x.values, ds.y.values
    vx, vy = ds.velocity_x.values, ds.velocity_y.values
    j = np.argmin(np.abs(x))  # column nearest the centre
    i = np.nonzero(y < 0)[0][-1]  # first row below the surface
    delta = d0 * np.sqrt(1 - x[j] ** 2 / R**2)
    assert vx[i, j] == pytest.approx(gamma * (delta + y[i]))
    assert vy[i, j] == pytest.approx(w * x[j] * y[i] / delta)
    ib = np.nonzero(y < -0.05)[0][-1]  # deep in the bed: clockwise solid-body rotation
    assert vx[ib, j] == pytest.approx(w * y[ib])
    assert vy[ib, j] == pytest.approx(-w * x[j])
    assert np.all(vx[y > 0] == 0) and np.all(ds.material_fraction.values[y > 0] == 0)
    area = ds.material_fraction.values.sum() * (x[1] - x[0]) * (y[1] - y[0])
    assert area == pytest.approx(np.pi * R**2 / 2, rel=2e-3)


def test_lens_drum_layer_flux_balances_return_flow():
    """Thin-layer mass balance: the layer flux gamma delta^2 / 2 equals the solid-body return
    flux omega (R^2 - x^2 - delta^2) / 2 up to the neglected delta^2 term."""
    R, d0, w = 0.075, 0.0148, 0.75
    ds = analytic.lens_drum(radius=R, delta0=d0, omega=w, nx=64, ny=3000)
    y = ds.y.values
    dy = y[1] - y[0]
    j = 32
    q = ds.velocity_x.values[:, j] * ds.material_fraction.values[:, j]
    net = q.sum() * dy
    scale = np.abs(q).sum() * dy
    assert abs(net) / scale < 0.05


def test_solid_body_rotation_and_sheared_layer():
    ds = analytic.solid_body_rotation(radius=0.05, omega=2.0, nx=40, ny=40)
    X, Y = np.meshgrid(ds.x.values, ds.y.values)
    inside = ds.material_fraction.values > 0
    np.testing.assert_allclose(ds.velocity_x.values[inside], -2.0 * Y[inside])
    np.testing.assert_allclose(ds.velocity_y.values[inside], 2.0 * X[inside])
    sl = analytic.sheared_layer(height=0.02, length=0.01, shear_rate=5.0, nx=3, ny=8)
    np.testing.assert_allclose(sl.velocity_x.values[:, 0], 5.0 * sl.y.values)
    assert sl.attrs["periodic"] == "x" and sl.attrs["geometry"] == "planar"
    ax = analytic.sheared_layer(height=0.02, length=0.01, shear_rate=5.0, nx=4, ny=8,
                                geometry="axisymmetric", periodic_x=False)
    assert ax.x.values[0] == pytest.approx(0.01 / 8)


def test_analytic_fields_follow_the_contract(tmp_path):
    for ds in (analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=16, ny=16),
               analytic.solid_body_rotation(radius=0.05, omega=1.0, nx=8, ny=8),
               analytic.sheared_layer(height=0.01, length=0.01, shear_rate=1.0, nx=2, ny=4)):
        path = io.write_netcdf(ds, tmp_path / "f.nc")
        flow = io.load_flow(path)
        np.testing.assert_array_equal(flow.velocity_x[0], ds.velocity_x.values)


@pytest.mark.parametrize("kwargs, word", [
    ({"radius": 0.075, "delta0": 0.1, "omega": 0.75, "nx": 8, "ny": 8}, "delta0"),
    ({"radius": -1, "delta0": 0.01, "omega": 0.75, "nx": 8, "ny": 8}, "radius"),
    ({"radius": 0.075, "delta0": 0.01, "omega": 0.75, "nx": 1, "ny": 8}, "nx"),
])
def test_lens_drum_rejects_bad_parameters(kwargs, word):
    with pytest.raises(ParameterError, match=word):
        analytic.lens_drum(**kwargs)
