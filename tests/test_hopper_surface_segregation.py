"""Fig. 10 measures (granseg.hopper_ads.surface_segregation, excess_order) on fields whose
answer is known by construction."""

import numpy as np
import pytest
import xarray as xr

from granseg import hopper_ads
from granseg.errors import ParameterError

NX, NY, H = 6, 12, 1e-3  # cells, cell size (m)
X = H * (np.arange(NX) + 0.5)
Y = H * (np.arange(NY) + 0.5)
TOP = 10  # rows 0..9 hold material, rows 10, 11 are empty


def _datasets(sheared_rows, c_field):
    """A two-sample flow with v_x = rate * (row - first sheared row) on ``sheared_rows`` (0
    elsewhere, so only the faces inside that block are sheared) and a one-instant result."""
    vx = np.zeros((NY, NX))
    r0 = sheared_rows[0]
    for r in sheared_rows:
        vx[r] = 0.5 * (r - r0)
    vx[TOP:] = 0.0
    flow = xr.Dataset({"velocity_x": (("time", "y", "x"), np.stack([vx, vx]))},
                      coords={"time": [0.0, 1.0], "y": Y, "x": X})
    c = np.array(c_field, float)
    c[TOP:] = np.nan
    res = xr.Dataset({"concentration_small": (("time", "y", "x"), c[None]),
                      "discharged_mass_fraction": (("time",), [0.0])},
                     coords={"time": [0.5], "y": Y, "x": X},
                     attrs={"percolation_length_m": 2e-3, "initial_fines": 0.1,
                            "hopper_geometry_treatment": "axisymmetric"})
    return flow, res


def _stratified():
    """Fines decreasing upwards in every column (a gradient the percolation sharpens)."""
    return np.repeat(np.linspace(0.3, 0.05, NY)[:, None], NX, axis=1)


def test_shear_under_the_surface_puts_all_segregation_in_the_surface_band():
    flow, res = _datasets([TOP - 3, TOP - 2, TOP - 1], _stratified())
    r = hopper_ads.surface_segregation(flow, res, depth=3 * H)
    assert r["variance_production_share"] == pytest.approx(1.0, abs=1e-12)
    assert r["composition_rate_share"] == pytest.approx(1.0, abs=1e-12)
    assert r["band_volume_share"] == pytest.approx(0.3, abs=1e-12)


def test_shear_at_the_bottom_puts_none_in_the_surface_band():
    flow, res = _datasets([0, 1, 2], _stratified())
    r = hopper_ads.surface_segregation(flow, res, depth=3 * H)
    assert r["variance_production_share"] == pytest.approx(0.0, abs=1e-12)
    assert r["composition_rate_share"] == pytest.approx(0.0, abs=1e-12)


def test_surface_composition_compares_centre_and_wall_thirds():
    c = np.full((NY, NX), 0.1)
    c[TOP - 2:TOP, :2] = 0.02   # coarse at the surface on the axis (inner third: r < 2 mm)
    c[TOP - 2:TOP, 4:] = 0.18   # fines at the surface by the wall (outer third: r > 4 mm)
    flow, res = _datasets([0, 1], c)
    r = hopper_ads.surface_segregation(flow, res, depth=2 * H)
    assert r["surface_fines_centre"][0] == pytest.approx(0.02)
    assert r["surface_fines_wall"][0] == pytest.approx(0.18)


def test_bad_band_depth_is_refused():
    flow, res = _datasets([0, 1], _stratified())
    with pytest.raises(ParameterError, match="depth"):
        hopper_ads.surface_segregation(flow, res, depth=-1.0)


def _outflow(fines_per_interval):
    """An ADS result discharging 1/n of the load per output interval with the given fines
    fraction in each interval's outflow."""
    f = np.asarray(fines_per_interval, float)
    m = np.arange(1, f.size + 1) / f.size
    return xr.Dataset({"discharged_mass_fraction": (("time",), m),
                       "discharged_fines_fraction": (("time",), f)},
                      coords={"time": np.arange(f.size, dtype=float)},
                      attrs={"initial_fines": 0.1})


def test_excess_order_finds_which_excess_leaves_first():
    coarse_first = hopper_ads.excess_order(_outflow([0.05] * 5 + [0.15] * 5))
    assert coarse_first["coarse_excess_mean_m"] == pytest.approx(0.25)
    assert coarse_first["fines_excess_mean_m"] == pytest.approx(0.75)
    assert coarse_first["fines_excess"] == pytest.approx(coarse_first["coarse_excess"])
    fines_first = hopper_ads.excess_order(_outflow([0.15] * 5 + [0.05] * 5))
    assert fines_first["fines_excess_mean_m"] < fines_first["coarse_excess_mean_m"]


def test_fig10_draws_the_measure_row():
    from granseg.plotting import hopper as hopper_plots

    c = np.full((3, NY, NX), 0.1)
    c[:, TOP:] = np.nan
    ds = xr.Dataset({"concentration_small": (("time", "y", "x"), c),
                     "discharged_mass_fraction": (("time",), [0.0, 0.4, 0.8])},
                    coords={"time": [0.0, 1.0, 2.0], "y": Y, "x": X},
                    attrs={"initial_fines": 0.1})
    mv = {"surface_m": np.array([0.0, 0.4, 0.8]),
          "surface_fines_centre": np.array([0.1, 0.05, 0.03]),
          "surface_fines_wall": np.array([0.1, 0.11, 0.12]),
          "m_mid": np.array([0.25, 0.75]), "fines_ratio": np.array([0.97, 1.03]),
          "coarse_excess_mean_m": 0.25, "fines_excess_mean_m": 0.75}
    fig = hopper_plots.snapshots(ds, [0.0, 0.4], title="t", measures=mv)
    centre_wall, outflow = fig.axes[-2:]
    assert np.allclose(centre_wall.lines[0].get_ydata(), mv["surface_fines_centre"])
    assert np.allclose(centre_wall.lines[1].get_ydata(), mv["surface_fines_wall"])
    marks = [ln.get_xdata()[0] for ln in outflow.lines[1:] if len(set(ln.get_xdata())) == 1]
    assert sorted(marks) == [0.25, 0.75]
    assert len(hopper_plots.snapshots(ds, [0.0, 0.4], title="t").axes) == 3  # 2 panels + bar


def test_description_measures_collects_the_scalars_of_one_run():
    flow, res = _datasets([TOP - 3, TOP - 2, TOP - 1], _stratified())
    res = res.assign(discharged_fines_fraction=(("time",), [0.0]))
    scalars, surf = hopper_ads.description_measures(flow, res, 3 * H)
    assert scalars["variance_production_share"] == surf["variance_production_share"] == 1.0
    assert scalars["surface_fines_centre_mean"] == pytest.approx(surf["surface_fines_centre"][0])
    assert {"coarse_excess_mean_m", "fines_excess_mean_m"} <= scalars.keys()
