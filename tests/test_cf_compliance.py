"""Every kind of NetCDF file the pipeline writes passes the IOOS compliance checker's CF-1.11
suite with no high-priority (error) failure, and every reader still gets ``time`` in seconds.

Kinds (all written by ``granseg.io.write_netcdf``): the FEM flow export of the drum (planar,
steady, ``fem.export``) and of a hopper (axisymmetric, transient, outlet mask); the analytic flow
fields (lens drum, ``flows.analytic``); the ADS concentration output of a closed vessel
(``ads.run``) and of a discharging one (``hopper_ads.run_discharge``, with the discharge series).
The files are small versions of the pipeline's, made in a few seconds.
"""

import warnings

import numpy as np
import pytest
import xarray as xr
from test_hopper_ads_solver import funnel_vessel

from granseg import ads, hopper_ads, io, metadata
from granseg.fem import export
from granseg.flows import analytic
from granseg.plotting import profiles

checker = pytest.importorskip("compliance_checker.suite")

CF = "cf:1.11"


def cf_failures(path, weight: int = 3) -> list[str]:
    """Messages of the CF-1.11 checks of ``path`` that fail at ``weight`` (3: high priority)."""
    with warnings.catch_warnings():  # the checker's deprecated SOS suites warn on loading
        warnings.simplefilter("ignore", DeprecationWarning)
        checker.CheckSuite.load_all_available_checkers()
    cs = checker.CheckSuite()
    nc = cs.load_dataset(str(path))
    try:
        groups, errors = cs.run_all(nc, [CF], skip_checks=[])[CF]
    finally:
        nc.close()
    assert not errors, f"checks raised: {errors}"
    out = cs.build_structure(CF, groups, str(path), limit=1)
    key = {3: "high_priorities", 2: "medium_priorities", 1: "low_priorities"}[weight]
    return [f"{r.name}: {m}" for r in out[key] if r.value[0] < r.value[1] for m in r.msgs]


def _snapshot(x0, x1, y0, y1, scale=1.0):
    """Two triangles covering a rectangle, velocity linear in x and y (m s-1)."""
    pts = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)
    vel = scale * np.column_stack([0.1 * pts[:, 1], -0.2 * pts[:, 0] - 0.01])
    return export.Snapshot(pts, [[0, 1, 2], [0, 2, 3]], vel)


def drum_flow(path):
    """The drum's FEM export: planar, steady, lab frame, run parameters as attributes."""
    x, y = export.contract_grid(-0.02, 0.02, -0.02, 0.02, 0.005)
    return export.export_flow(path, _snapshot(-0.02, 0.02, -0.02, 0.0), x, y, geometry="planar",
                              title="granseg FEM flow: rotating drum (steady)",
                              what="steady drum flow", scene="drum", radius=0.02, elements=2)


def hopper_flow(path):
    """A hopper's FEM export: axisymmetric, transient (three stages), outlet mask."""
    x, y = export.contract_grid(0.0, 0.02, 0.0, 0.03, 0.005, geometry="axisymmetric")
    outlet = np.zeros((y.size, x.size))
    outlet[0, :2] = 1
    snaps = [_snapshot(0.0, 0.02, 0.0, 0.03 - 0.005 * k, 1.0 + k) for k in range(3)]
    return export.export_flow(path, snaps, x, y, times=[0.0, 0.5, 1.0], geometry="axisymmetric",
                              outlet=outlet, title="granseg FEM hopper flow (hopper15)",
                              stages_exported=3)


def lens_flow(path):
    """The analytic thin-layer (lens) drum field of rule generate_flow_field."""
    return io.write_netcdf(analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=12,
                                              ny=12), path)


def drum_concentration(path):
    """ADS output on a closed vessel (rule solve_segregation)."""
    flow = lens_flow(path.with_name("lens.nc"))
    return ads.run(flow, path, diffusivity=1e-6, percolation_length=1e-3, initial_fines=0.5,
                   t_end=0.02, output_every=0.01)


def hopper_concentration(path):
    """ADS discharge output with the discharged mass and fines series (rule run_hopper_ads)."""
    ds = hopper_ads.run_discharge(funnel_vessel(t_last=0.66), diffusivity=1e-8,
                                  percolation_length=1e-3, initial_fines=0.2,
                                  geometry="axisymmetric", output_every=0.33)
    ds.attrs["diffusivity_source"] = "configured"
    return io.write_netcdf(ds, path)


KINDS = {"drum_flow": drum_flow, "hopper_flow": hopper_flow, "lens_flow": lens_flow,
         "drum_concentration": drum_concentration,
         "hopper_concentration": hopper_concentration}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cf")
    return {kind: make(d / f"{kind}.nc") for kind, make in KINDS.items()}


@pytest.mark.parametrize("kind", list(KINDS))
def test_cf_1_11_no_errors(files, kind):
    failures = cf_failures(files[kind])
    assert not failures, f"{kind}: compliance-checker {CF} errors:\n" + "\n".join(failures)


def test_registry_gives_model_time_and_plane_coordinates():
    t = metadata.attrs("time")
    assert t["units"] == metadata.TIME_UNITS and t["units"].startswith("seconds since ")
    assert t["standard_name"] == "time" and t["axis"] == "T" and "calendar" in t
    for name, axis in (("x", "X"), ("y", "Y")):
        a = metadata.attrs(name)
        assert a["axis"] == axis and a["units"] == "m"
        assert a["standard_name"] == f"projection_{name}_coordinate"


def test_readers_get_float_seconds(files):
    """The project's readers see the stored numbers (seconds of model time), not dates; plain
    xarray decodes them to dates that many seconds after the placeholder reference."""
    flow = io.load_flow(files["hopper_flow"])
    assert flow.time.dtype == np.float64 and flow.time.tolist() == [0.0, 0.5, 1.0]
    opened = [io.open_dataset(files["hopper_concentration"]),
              hopper_ads.open_flow(files["hopper_flow"]),
              profiles.open_concentration(files["drum_concentration"])]
    for ds in opened:
        assert ds["time"].dtype == np.float64
        assert ds["time"].attrs["units"] == metadata.TIME_UNITS
        ds.close()
    conc = profiles.open_concentration(files["drum_concentration"])
    np.testing.assert_allclose(conc["time"].values, [0.0, 0.01, 0.02])
    with pytest.warns(xr.SerializationWarning), xr.open_dataset(files["hopper_flow"]) as ds:
        import cftime

        ref = cftime.datetime(1, 1, 1, calendar="proleptic_gregorian")
        secs = [(t - ref).total_seconds() for t in ds["time"].values]
    assert secs == [0.0, 0.5, 1.0]


@pytest.mark.parametrize("units", ["s", "seconds since 0", "seconds since 0001-01-01",
                                   metadata.TIME_UNITS])
def test_earlier_time_units_still_load(tmp_path, units):
    ds = xr.open_dataset(hopper_flow(tmp_path / "new.nc"), decode_times=False).load()
    ds["time"].attrs = {"units": units, "long_name": "time"}
    ds.to_netcdf(tmp_path / "old.nc")
    assert io.load_flow(tmp_path / "old.nc").time.tolist() == [0.0, 0.5, 1.0]


def test_flow_files_are_byte_reproducible(tmp_path):
    for make in (drum_flow, hopper_flow, lens_flow):
        a, b = make(tmp_path / "a.nc"), make(tmp_path / "b.nc")
        assert a.read_bytes() == b.read_bytes(), make.__name__
