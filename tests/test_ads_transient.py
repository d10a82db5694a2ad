"""Transient flow fields and discharge through outlet cells (a synthetic emptying vessel)."""

import numpy as np
import pytest

import granseg.ads as ads
from granseg import io
from granseg.flows import analytic

NX, NY, H = 4, 10, 1e-3


def emptying_column(v0=1e-3, t_last=6.0, dt_sample=0.5):
    """A column of NX x NY cells (1 mm) in plug flow down at ``v0`` m/s, free surface falling
    from the top, outlet = the bottom row. Exact: the discharged mass fraction is
    ``v0 t / (NY H)``; every discharged sample of a uniform load has the load's fines fraction."""
    x = (np.arange(NX) + 0.5) * H
    y = (np.arange(NY) + 0.5) * H
    ts = np.arange(0.0, t_last + 1e-9, dt_sample)
    surface = NY * H - v0 * ts
    phi = np.clip((surface[:, None, None] - (y[None, :, None] - H / 2)) / H, 0, 1)
    phi = phi * np.ones((1, 1, NX))
    vy = np.where(phi > 0, -v0, 0.0)
    outlet = np.zeros((NY, NX))
    outlet[0] = 1
    return io.flow_dataset(x, y, np.zeros_like(vy), vy, phi, time=ts, outlet=outlet)


@pytest.mark.parametrize("scheme", ["muscl-vanleer", "upwind"])
def test_emptying_vessel_discharges_exactly_and_conserves(scheme):
    flow = emptying_column()
    ds = ads.solve(flow, diffusivity=1e-8, percolation_length=1e-4, initial_fines=0.3,
                   t_end=6.0, output_every=0.5, scheme=scheme)
    t = ds.time.values
    np.testing.assert_allclose(ds["discharged_mass_fraction"].values, 1e-3 * t / (NY * H),
                               rtol=1e-12, atol=1e-15)
    # species in the vessel + discharged = initial, to round-off
    assert abs(ds.attrs["fines_relative_change"]) < 1e-13
    assert abs(ds.attrs["large_relative_change"]) < 1e-13
    assert ds.attrs["material_volume_imbalance_rel"] == 0.0
    # no shear in plug flow, uniform load: every sample carries the load's fines fraction
    np.testing.assert_allclose(ds["discharged_fines_fraction"].values[1:], 0.3, rtol=1e-10)
    c = ds["concentration_small"].values
    assert np.nanmin(c) >= 0.3 - 1e-12 and np.nanmax(c) <= 0.3 + 1e-12
    # the emptied cells are no longer material
    assert np.isnan(c[-1][NY - 2:, :]).all() and np.isfinite(c[-1][:4, :]).all()


def test_layered_load_discharges_fines_first():
    """Fines fill the bottom 40 %: the first samples are pure fines, and all fines have left once
    the bottom 40 % (plus numerical smearing) is out; totals still balance to round-off."""
    flow = emptying_column()
    y = flow.y.values
    c0 = np.where(y[:, None] < 4 * H, 1.0, 0.0) * np.ones((1, NX))
    ds = ads.solve(flow, diffusivity=0.0, percolation_length=0.0, initial_fines=c0, t_end=6.0,
                   output_every=0.5)
    f = ds["discharged_fines_fraction"].values
    assert f[1] == pytest.approx(1.0, abs=1e-9) and f[-1] < 0.2
    assert abs(ds.attrs["fines_relative_change"]) < 1e-13
    m = ds["discharged_mass_fraction"].values
    out_fines = np.nansum(f[1:] * np.diff(m))
    assert out_fines <= 0.4 + 1e-12


def test_time_dependent_rotation_interpolates_linearly_and_conserves():
    """A drum whose speed ramps from 0 to omega: the fluxes are linear in time between samples;
    material does not move in or out of cells, so no volume change and exact conservation."""
    a = analytic.solid_body_rotation(radius=0.05, omega=1.0, nx=24, ny=24)
    ts = np.array([0.0, 1.0])
    vx = np.stack([0 * a.velocity_x.values, a.velocity_x.values])
    vy = np.stack([0 * a.velocity_y.values, a.velocity_y.values])
    phi = np.stack([a.material_fraction.values] * 2)
    flow = io.flow_dataset(a.x, a.y, vx, vy, phi, time=ts)
    X, Y = np.meshgrid(a.x.values, a.y.values)
    c0 = (X > 0).astype(float)
    ds = ads.solve(flow, diffusivity=1e-7, percolation_length=1e-3, initial_fines=c0,
                   t_end=1.5)
    assert abs(ds.attrs["fines_relative_change"]) < 1e-12
    c = ds["concentration_small"].values
    assert np.nanmin(c) >= -1e-15 and np.nanmax(c) <= 1 + 1e-15


def test_seed_needs_values_where_the_field_holds_material_at_the_start(tmp_path):
    """Runs start at t = 0 on the flow file's clock: a state taken after part of the column
    emptied lacks values (NaN) in cells that are full at t = 0, and is refused by name."""
    flow = emptying_column()
    out = ads.run(flow, tmp_path / "c.nc", diffusivity=0.0, percolation_length=0.0,
                  initial_fines=0.3, t_end=3.0)
    with pytest.raises(ads.solver.ParameterError, match="value nan at y=0.0075 m"):
        ads.solve(flow, diffusivity=0.0, percolation_length=0.0, initial_fines=out, t_end=1.0)
    early = ads.run(flow, tmp_path / "e.nc", diffusivity=0.0, percolation_length=0.0,
                    initial_fines=0.3, t_end=0.25)
    ds = ads.solve(flow, diffusivity=0.0, percolation_length=0.0, initial_fines=early,
                   t_end=1.0)
    assert np.nanmax(np.abs(ds["concentration_small"].values - 0.3)) < 1e-12
