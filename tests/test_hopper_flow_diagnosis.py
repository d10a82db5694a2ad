"""The hopper flow diagnosis (granseg.hopper_flow_diagnosis) on synthetic fields whose answers
are known: a conical crater of a stated slope descending at a stated rate, with linear
velocity components."""

import numpy as np
import pytest
import xarray as xr

from granseg import hopper_flow_diagnosis as diag
from granseg.errors import ContractError, ParameterError


def crater(slope_deg=12.0, descent=0.02, a=1.5, b=0.3, nt=4, along=0.0):
    """A column of material under h(r, t) = h0 + r tan(slope) - descent t on a 1 mm grid, with
    v_r = a z (so dv_r/dz = a) and v_z = -descent + b r (dv_z/dr = b), plus ``along`` (m/s)
    along the surface toward the axis in the top 3 cells."""
    x = (np.arange(60) + 0.5) * 1e-3
    y = (np.arange(120) + 0.5) * 1e-3
    t = np.arange(nt) * 0.2
    s = np.tan(np.radians(slope_deg))
    h = 0.08 + x[None, :] * s - descent * t[:, None]  # (nt, nx)
    Y = y[None, :, None]
    top = h[:, None, :]
    phi = np.clip((top - (Y - 0.5e-3)) / 1e-3, 0.0, 1.0)
    vr = a * Y * np.ones_like(phi)
    vz = (-descent + b * x[None, None, :]) * np.ones_like(phi)
    band = (Y > top - 3e-3) & (phi > 0.5)
    tr, tz = -1 / np.hypot(1, s), -s / np.hypot(1, s)
    vr = vr + np.where(band, along * tr, 0.0)
    vz = vz + np.where(band, along * tz, 0.0)
    outlet = np.zeros((y.size, x.size), np.int8)
    outlet[0, :12] = 1
    return xr.Dataset({"velocity_x": (("time", "y", "x"), vr),
                       "velocity_y": (("time", "y", "x"), vz),
                       "material_fraction": (("time", "y", "x"), phi),
                       "outlet": (("y", "x"), outlet)},
                      coords={"time": t, "y": y, "x": x})


def test_slope_crater_descent_and_shear_components_are_recovered():
    rows = diag.diagnose(crater(), friction_angle=18.4, outlet_diameter=0.025)
    assert len(rows) == 4 and np.isnan(rows[0]["surface_descent_m_s"])
    for r in rows:
        assert r["surface_slope_deg"] == pytest.approx(12.0, abs=0.3)
        assert r["crater_depth_m"] == pytest.approx(59e-3 * np.tan(np.radians(12.0)), abs=1.5e-3)
        assert r["repose_angle_deg"] == pytest.approx(np.degrees(np.arctan(np.sin(
            np.radians(18.4)))))
    for r in rows[1:]:
        assert r["surface_descent_m_s"] == pytest.approx(0.02, rel=0.02)
        assert r["dvz_dr_wall"] == pytest.approx(0.3, rel=1e-6)
        assert r["dvr_dz_orifice"] == pytest.approx(1.5, rel=1e-6)
    s = diag.summary(rows)
    assert np.isnan(s["m_slope_reaches_repose"]) and s["max_surface_slope_deg"] < 17.5


def test_an_avalanche_layer_shows_as_a_large_along_to_descent_ratio():
    """A plug descending with the surface moves along it at descent * sin(slope); an added
    0.2 m/s along the top cells gives a ratio of about 0.2 / 0.02 = 10."""
    calm = diag.diagnose(crater(a=0.0, b=0.0), friction_angle=18.4, outlet_diameter=0.025)
    fast = diag.diagnose(crater(a=0.0, b=0.0, along=0.2), friction_angle=18.4,
                         outlet_diameter=0.025)
    assert calm[2]["along_to_descent"] == pytest.approx(np.sin(np.radians(12.0)), rel=0.05)
    assert fast[2]["along_to_descent"] == pytest.approx(10.0 + np.sin(np.radians(12.0)),
                                                        rel=0.05)


def test_bad_input_one_line_error():
    with pytest.raises(ContractError, match="transient"):
        diag.diagnose(crater().isel(time=[0]), friction_angle=18.4, outlet_diameter=0.025)
    with pytest.raises(ParameterError):
        diag.diagnose(crater(), friction_angle=18.4, outlet_diameter=0.025, band_cells=0)


def test_figure_has_three_panels_per_hopper():
    import matplotlib

    matplotlib.use("Agg")
    from granseg.plotting import hopper_flow_diagnosis as plot

    rows = diag.diagnose(crater(), friction_angle=18.4, outlet_diameter=0.025, scene="h")
    fig = plot.figure_flow_diagnosis({"a": rows, "b": rows})
    assert len([a for a in fig.axes if a.get_title()]) == 6
