"""The FEM plan (granseg.plan.fem): FEM scenes, the config a solve depends on (not the study
keys, not D or S), the ADS cell size of an export and the FEM targets."""

import copy

import pytest

from granseg import config as gconfig
from granseg import scenes as gscenes
from granseg.errors import ParameterError
from granseg.plan import fem as pf

R = "res"


@pytest.fixture(scope="module")
def cfg():
    return gscenes.load()


def test_fem_scenes_by_kind(cfg):
    assert pf.fem_scenes(cfg) == ["drum", "hopper55", "hopper15"]
    assert pf.fem_scenes(cfg, "hopper") == ["hopper55", "hopper15"]
    assert pf.fem_scenes(cfg, "drum") == ["drum"]
    lens = copy.deepcopy(cfg)
    lens["scenes"]["drum"]["flow"]["source"] = "lens"
    assert pf.fem_scenes(lens, "drum") == []
    assert pf.scenes_with_flow_source(lens, "lens") == ["drum"]
    # no drum solve: no Fig. 4, no elastic check
    assert pf.elastic_targets(lens, R) == []
    assert "res/figures/fig04.png" not in pf.targets(lens, R)
    assert "res/figures/fig04.png" in pf.targets(cfg, R)


def test_a_solve_ignores_study_keys_and_segregation(cfg):
    h = pf.hopper_config(cfg, "hopper15")
    assert not set(pf.FEM_STUDY_KEYS) & set(h)
    assert h["half_angle_deg"] == cfg["scenes"]["hopper15"]["geometry"]["half_angle"]
    d = pf.scene_inputs(cfg, "drum")
    assert set(d) == {"geometry", "rotation_rate", "gravity", "material", "flow"}
    assert not set(pf.FEM_STUDY_KEYS) & set(d["flow"]["fem"])
    other = copy.deepcopy(cfg)
    other["scenes"]["drum"]["segregation"]["diffusivity"] *= 2
    other["scenes"]["hopper15"]["segregation"]["percolation_length"] = 0.01
    assert pf.scene_inputs(other, "drum") == d
    assert pf.hopper_config(other, "hopper15") == h
    assert set(pf.overrides(cfg, "drum")) <= {"rheology", "size_surface", "warm_start_size",
                                              "viscosity_min"}


def test_viscosity_floor_calibration_and_studies(cfg):
    assert pf.eta_calibrated(cfg) == ["drum"]
    assert pf.eta_input(cfg, R, "drum") == ["res/drum/flow/viscosity_min_calibration.json"]
    off = copy.deepcopy(cfg)
    off["scenes"]["drum"]["flow"]["fem"]["viscosity_min_calibration"]["enabled"] = False
    assert pf.eta_calibrated(off) == [] and pf.eta_input(off, R, "drum") == []
    assert pf.beverloo_scenes(cfg) == ["hopper55", "hopper15"]
    assert pf.table1_scenes(cfg) == ["drum", "hopper15"]
    t = pf.targets(cfg, R)
    assert "res/tables/table1.csv" in t and "res/figures/beverloo.png" in t
    assert "res/hopper55/flow/fields.nc" in t and len(t) == len(set(t))


def test_ads_cell_size(cfg):
    nx = gconfig.scaled_grid(cfg["scenes"]["drum"]["ads"], 1.0)[0]
    assert pf.ads_cell_size(cfg, "drum") == pytest.approx(
        2 * cfg["scenes"]["drum"]["geometry"]["radius"] / nx)
    assert pf.ads_cell_size(cfg, "drum", 0.5) == pytest.approx(2 * pf.ads_cell_size(cfg, "drum"))
    bad = copy.deepcopy(cfg)
    bad["scenes"]["drum"]["ads"]["ny"] = bad["scenes"]["drum"]["ads"]["nx"] + 2
    with pytest.raises(ValueError, match="nx == ny"):
        pf.ads_cell_size(bad, "drum")


def test_a_missing_scene_is_named(cfg):
    with pytest.raises(ParameterError, match="scenes has no key 'nowhere'"):
        pf.hopper_config(cfg, "nowhere")
