"""The flow-field / concentration file contract: round trip and one-line validation errors."""

import numpy as np
import pytest
import xarray as xr

from granseg import io
from granseg.errors import ContractError


def _dataset(nx=5, ny=4, **kw):
    x = (np.arange(nx) + 0.5) * 0.01
    y = (np.arange(ny) + 0.5) * 0.02
    rng = np.random.default_rng(1)
    return io.flow_dataset(x, y, rng.normal(size=(ny, nx)), rng.normal(size=(ny, nx)),
                           np.ones((ny, nx)), **kw)


def test_round_trip_steady_and_transient(tmp_path):
    ds = _dataset(periodic_x=True, what="test")
    flow = io.load_flow(io.write_netcdf(ds, tmp_path / "a.nc"))
    assert flow.steady and flow.periodic_x and flow.geometry == "planar"
    np.testing.assert_array_equal(flow.velocity_x[0], ds.velocity_x.values)
    assert flow.dx == pytest.approx(0.01) and flow.checksum and len(flow.checksum) == 64
    back = io.load_flow(io.write_netcdf(flow.to_dataset(), tmp_path / "b.nc"))
    np.testing.assert_array_equal(back.velocity_y, flow.velocity_y)
    v = np.stack([ds.velocity_x.values, 2 * ds.velocity_x.values])
    tr = io.flow_dataset(ds.x, ds.y, v, v, np.ones_like(v), time=[0.0, 1.0],
                         outlet=np.eye(4, 5))
    f2 = io.load_flow(io.write_netcdf(tr, tmp_path / "c.nc"))
    assert f2.time.tolist() == [0.0, 1.0] and f2.outlet.sum() == 4
    for name in ("x", "y", "velocity_x", "material_fraction"):
        assert "units" in tr[name].attrs and "long_name" in tr[name].attrs
    assert tr.attrs["Conventions"] == "CF-1.11" and tr.attrs["gravity"] == "-y"


def _write(ds, tmp_path):
    p = tmp_path / "bad.nc"
    ds.to_netcdf(p)
    return p


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d.drop_vars("velocity_y"), "missing variable 'velocity_y'"),
    (lambda d: d.assign_coords(x=("x", [0.0, 0.01, 0.025, 0.03, 0.04], d.x.attrs)),
     "not uniformly spaced"),
    (lambda d: d.assign_coords(x=("x", [0.0, 0.01, 0.01, 0.03, 0.04], d.x.attrs)),
     "not strictly increasing"),
    (lambda d: d.assign_attrs(geometry="spherical"), "geometry"),
    (lambda d: d.assign(material_fraction=d.material_fraction * 2), "outside \\[0, 1\\]"),
    (lambda d: d.assign(velocity_x=d.velocity_x.assign_attrs(units="cm/s")), "units"),
    (lambda d: d.assign_attrs(gravity="+y"), "gravity"),
])
def test_validation_errors_are_one_line(tmp_path, mutate, message):
    with pytest.raises(ContractError, match=message) as err:
        io.load_flow(_write(mutate(_dataset()), tmp_path))
    assert "\n" not in str(err.value)


def test_axisymmetric_first_centre_must_be_half_a_cell(tmp_path):
    ds = _dataset(geometry="axisymmetric")
    io.load_flow(_write(ds, tmp_path))
    shifted = ds.assign_coords(x=("x", ds.x.values + 0.001, ds.x.attrs))
    with pytest.raises(ContractError, match="axisymmetric"):
        io.load_flow(_write(shifted, tmp_path))


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(ContractError, match="file not found"):
        io.load_flow(tmp_path / "nope.nc")
    (tmp_path / "junk.nc").write_text("not netcdf")
    with pytest.raises(ContractError, match="cannot read"):
        io.load_flow(tmp_path / "junk.nc")


def test_load_concentration_checks_the_grid(tmp_path):
    ds = _dataset()
    c = xr.Dataset({"concentration_small": (("time", "y", "x"), np.full((2, 4, 5), 0.25))},
                   coords={"time": [0.0, 1.0], "x": ds.x, "y": ds.y})
    p = tmp_path / "c.nc"
    c.to_netcdf(p)
    got = io.load_concentration(p, ds.x.values, ds.y.values)
    assert got.shape == (4, 5) and np.all(got == 0.25)
    with pytest.raises(ContractError, match="differs"):
        io.load_concentration(p, ds.x.values * 2, ds.y.values)


def test_atomic_write_leaves_target_untouched_on_failure(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), io.atomic_path(target) as tmp:
        tmp.write_text("partial")
        raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]
