"""Hopper ADS on tiny FEM discharges of both hoppers (coarse mesh, four stages, 4 mm ADS grid):
species accounted for over the computed discharge, and different x_i/x_f histories for the
funnel-flow 55 deg and the mass-flow 15 deg hopper from the same S."""

import numpy as np
import pytest

from granseg import hopper_ads

hopper = pytest.importorskip("granseg.fem.hopper")


@pytest.fixture(scope="module")
def curves(tmp_path_factory):
    out = {}
    for scene, D in (("hopper55", 2.5e-6), ("hopper15", 0.6e-6)):
        cfg = hopper.scene_config(scene, mesh_size=0.012, max_stages=4, grid_dx=0.004,
                                  step_height=0.01)
        path = tmp_path_factory.mktemp(scene) / "fields.nc"
        hopper.write_outputs(hopper.run_discharge(cfg), path, scene)
        ds = hopper_ads.run_discharge(path, diffusivity=D, percolation_length=3e-3,
                                      initial_fines=0.1, output_every=0.01)
        out[scene] = (ds, hopper_ads.discharge_samples(ds, 0.01))
    return out


def test_species_accounted_for_over_the_discharge(curves):
    for ds, s in curves.values():
        assert abs(ds.attrs["fines_relative_change"]) < 1e-12
        assert abs(ds.attrs["large_relative_change"]) < 1e-12
        assert ds["discharged_mass_fraction"].values[-1] > 0.02 and s["m_mid"].size >= 2
        c = ds["concentration_small"].values
        assert np.nanmin(c) >= 0 and np.nanmax(c) <= 1


def test_funnel_and_mass_flow_histories_differ(curves):
    a, b = curves["hopper55"][1], curves["hopper15"][1]
    n = min(a["m_mid"].size, b["m_mid"].size)
    assert np.max(np.abs(a["fines_ratio"][:n] - b["fines_ratio"][:n])) > 5e-3
