"""The flow-field / concentration file contract: round trip and one-line validation errors."""

import numpy as np
import pytest
import xarray as xr

from granseg import io
from granseg.errors import ContractError
from granseg.flows import analytic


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


def test_reader_decodes_as_xarray_does(tmp_path):
    """load_flow reads with netCDF4 itself: fill values (also in integer and packed variables),
    scale_factor and add_offset and a (x, y) dimension order decode to what xarray gives."""
    ds = analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=20, ny=16)
    vx = ds["velocity_x"].values.copy()
    vx[0, 0] = np.nan
    ds["velocity_x"] = ds["velocity_x"].copy(data=vx).transpose("x", "y")
    path = tmp_path / "packed.nc"
    enc = {"velocity_x": {"dtype": "int32", "scale_factor": 1e-6, "add_offset": 0.5,
                          "_FillValue": -99}, "material_fraction": {"_FillValue": -1.0}}
    ds.to_netcdf(path, encoding=enc)
    f = io.load_flow(path)
    with xr.open_dataset(path, decode_times=False) as ref:
        want = {k: np.asarray(ref[k].transpose("y", "x").values, float)
                for k in ("velocity_x", "velocity_y", "material_fraction")}
    got = {"velocity_x": f.velocity_x[0], "velocity_y": f.velocity_y[0],
           "material_fraction": f.material_fraction[0]}
    phi = np.nan_to_num(want["material_fraction"], nan=0.0)
    np.testing.assert_array_equal(got["material_fraction"], phi)
    for k in ("velocity_x", "velocity_y"):
        w = np.where(np.isfinite(want[k]), want[k], 0.0)
        np.testing.assert_array_equal(got[k], w)
    assert np.isnan(want["velocity_x"][0, 0]) and f.velocity_x[0, 0, 0] == 0.0


def test_run_writes_the_solved_dataset(tmp_path):
    """ads.run writes with netCDF4 itself the file write_netcdf writes of ads.solve's dataset:
    the same variables, values, attributes and encoding (wall time and revision aside)."""
    import netCDF4

    from granseg import ads

    flow = io.write_netcdf(analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=24,
                                              ny=24), tmp_path / "flow.nc")
    kw = {"diffusivity": 16.1e-6, "percolation_length": 0.29e-3, "initial_fines": 0.5,
          "t_end": 0.05, "output_every": 0.025}
    a = ads.run(flow, tmp_path / "run.nc", **kw)
    b = io.write_netcdf(ads.solve(flow, **kw), tmp_path / "solve.nc")
    with netCDF4.Dataset(a) as x, netCDF4.Dataset(b) as y:
        assert list(x.dimensions) == list(y.dimensions) and list(x.variables) == list(y.variables)
        for n in x.variables:
            vx, vy = x[n], y[n]
            assert vx.dtype == vy.dtype and vx.dimensions == vy.dimensions
            assert vx.chunking() == vy.chunking() and vx.filters() == vy.filters()
            assert vx.ncattrs() == vy.ncattrs()
            np.testing.assert_array_equal(vx[:], vy[:])
        ax, ay = ({k: d.getncattr(k) for k in d.ncattrs()} for d in (x, y))
        assert list(ax) == list(ay)
        for k in set(ax) - {"wall_time_s"}:
            assert type(ax[k]) is type(ay[k]) and np.array_equal(ax[k], ay[k]), k
