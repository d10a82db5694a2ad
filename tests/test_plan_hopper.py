"""The hopper plan (granseg.plan.hopper): run tables, predictions, curve inputs, order variants,
ensembles and targets of config.yaml, config/test.yaml and the examples, and the errors of a
configuration that lacks a key. The plan is workflow-only: no workflow script imports it."""

import copy

import pytest

from granseg import config as gconfig
from granseg import provenance
from granseg import scenes as gscenes
from granseg.errors import ParameterError
from granseg.plan import files
from granseg.plan import hopper as ph

ROOT = gconfig.ROOT
R = "res"


@pytest.fixture(scope="module")
def full():
    return gscenes.load()


@pytest.fixture(scope="module")
def test_cfg():
    return gscenes.load(ROOT / "config" / "test.yaml")


@pytest.fixture(scope="module")
def example():
    return gscenes.load(ROOT / "config" / "examples" / "my_scenes.yaml")


SWEEP = ["S0.5_c0.1_axi", "S1_c0.1_axi", "S2_c0.1_axi", "S3_c0.1_axi", "S4_c0.1_axi"]


@pytest.mark.parametrize("which", ["full", "test_cfg"])
def test_run_table_of_the_shipped_configs(which, request):
    cfg = request.getfixturevalue(which)
    runs = ph.runs(cfg)
    assert list(runs) == ["hopper55", "hopper15"]
    # the calibration hopper: its S sweep at the calibration fines, then the planar balance
    assert list(runs["hopper55"]) == SWEEP + ["S2_c0.1_planar"]
    assert [runs["hopper55"][r]["S"] for r in SWEEP] == [0.0005, 0.001, 0.002, 0.003, 0.004]
    assert runs["hopper55"]["S2_c0.1_planar"] == {"S": 0.002, "c0": 0.1, "geometry": "planar"}
    # the prediction hopper: both balances at its configured S
    assert runs["hopper15"] == {
        "S2_c0.1_axi": {"S": 0.002, "c0": 0.1, "geometry": "axisymmetric"},
        "S2_c0.1_planar": {"S": 0.002, "c0": 0.1, "geometry": "planar"}}
    assert ph.run_labels(cfg) == sorted(set(SWEEP) | {"S2_c0.1_planar"})
    assert ph.sweep_labels(cfg) == SWEEP
    assert ph.geometry_runs(cfg) == {"hopper55": ["S2_c0.1_axi", "S2_c0.1_planar"],
                                     "hopper15": ["S2_c0.1_axi", "S2_c0.1_planar"]}
    # the calibration case (x_f = 0.1) is not a prediction of the calibration hopper
    assert ph.predictions(cfg) == {"hopper55": [0.2, 0.5], "hopper15": [0.1]}
    assert ph.calibrated(cfg) == []
    assert ph.ensemble_cases(cfg) == [("hopper55", 0.2), ("hopper55", 0.5), ("hopper15", 0.1)]


def test_run_label():
    assert ph.run_label(0.0005, 0.1, "axisymmetric") == "S0.5_c0.1_axi"
    assert ph.run_label(0.002, 0.25, "planar") == "S2_c0.25_planar"
    with pytest.raises(KeyError):
        ph.run_label(0.002, 0.1, "spherical")


def test_a_hopper_without_a_role_runs_its_report_run_only(example):
    runs = ph.runs(example)
    assert list(runs) == ["hopper55", "hopper15", "my_hopper"]
    assert runs["my_hopper"] == {"S2_c0.2_axi": {"S": 0.002, "c0": 0.2,
                                                 "geometry": "axisymmetric"}}
    assert ph.report_samples(example, R, "my_hopper") == \
        "res/my_hopper/segregation/S2_c0.2_axi/samples.csv"
    assert "my_hopper" not in ph.predictions(example)


def test_a_hopper_at_the_calibrated_S_reads_a_prediction(example):
    cfg = copy.deepcopy(example)
    cfg["scenes"]["my_hopper"]["segregation"]["percolation_length"] = "calibrated"
    assert ph.runs(cfg)["my_hopper"] == {}
    assert ph.calibrated(cfg) == ["my_hopper"]
    assert ph.report_samples(cfg, R, "my_hopper") == "res/my_hopper/prediction/c0.2/samples.csv"


def test_paths_and_references(full):
    assert ph.samples(R, "hopper15", ["a", "b"]) == ["res/hopper15/segregation/a/samples.csv",
                                                     "res/hopper15/segregation/b/samples.csv"]
    assert ph.prediction(R, "hopper15", 0.10) == "res/hopper15/prediction/c0.1/samples.csv"
    # hopper55 has no measured discharge: the synthetic twin is its reference
    assert ph.reference(full, R, "hopper55") == ["res/hopper55/reference/synthetic_twin.csv"]
    assert ph.twin_clean(full, R, "hopper55") == ["res/hopper55/reference/twin_samples.csv"]
    cfg = copy.deepcopy(full)
    cfg["scenes"]["hopper55"]["reference"] = {"discharge": "no/such/file.csv"}
    assert ph.twin_clean(cfg, R, "hopper55") == []
    with pytest.raises(ValueError, match="no/such/file.csv"):
        ph.reference(cfg, R, "hopper55")


def test_diffusivity_params(full):
    assert ph.diffusivity(full, "hopper15") == {"model": "config", "value": 6e-07}
    d = ph.diffusivity(full, "hopper15", "shear_rate")
    p = full["scenes"]["hopper15"]["particles"]
    assert d["model"] == "shear_rate"
    assert d["diameter"] == pytest.approx(0.5 * (p["d_small"] + p["d_large"]))
    assert {"coefficient", "gamma_min"} <= set(d)


def test_order_sensitivity_grid(full, test_cfg):
    assert ph.order_pairs(test_cfg, "hopper15") == [(0.001, 6e-07), (0.002, 6e-07)]
    pairs = ph.order_pairs(full, "hopper15")
    g = ph.order_sensitivity(full, "hopper15")
    assert len(pairs) == len(g["percolation_length"]) * len(g["diffusivity"]) == 15
    assert pairs[:3] == [(0.0005, 3e-07), (0.0005, 6e-07), (0.0005, 2.4e-06)]  # S outer
    assert g["initial_fines"] == 0.1


def test_order_variants_filter_their_scenes(full, test_cfg):
    v = ph.order_variants(test_cfg)
    assert {k: s["scenes"] for k, s in v.items()} == {
        "default-axi": ["hopper55", "hopper15"], "heap-axi": ["hopper55", "hopper15"],
        "invariant-axi": ["hopper15"], "dfield-axi": ["hopper15"],
        "gt-axi": ["hopper15", "hopper55"]}
    assert v["gt-axi"]["direction"] == "shear_normal"
    assert v["default-axi"]["direction"] == "gravity"
    assert v["heap-axi"]["heap_amplitude"] == test_cfg["hopper_segregation"]["heap_fill"][
        "amplitude"]
    assert v["default-axi"]["heap_amplitude"] is None
    assert ph.order_runs(test_cfg) == [
        ("hopper55", "default-axi"), ("hopper55", "heap-axi"), ("hopper55", "gt-axi"),
        ("hopper15", "default-axi"), ("hopper15", "heap-axi"), ("hopper15", "invariant-axi"),
        ("hopper15", "dfield-axi"), ("hopper15", "gt-axi")]
    assert ph.order_variant_files(test_cfg, R)[0] == "res/hopper55/variants/default-axi/order.json"
    assert len(ph.order_runs(full)) == 13
    # a variant set to null is left out; one naming a single hopper runs only there
    cfg = copy.deepcopy(test_cfg)
    cfg["hopper_segregation"]["order_variants"]["heap-axi"] = None
    cfg["hopper_segregation"]["order_variants"]["dfield-axi"]["scenes"] = ["hopper55"]
    cfg["hopper_segregation"]["order_variants"]["gt-axi"] = None
    assert ph.order_runs(cfg) == [("hopper55", "default-axi"), ("hopper55", "dfield-axi"),
                                  ("hopper15", "default-axi"), ("hopper15", "invariant-axi")]
    # the variants are checked (granseg.hopper_variants.check_config)
    cfg["hopper_segregation"]["order_variants"]["dfield-axi"]["scenes"] = ["hopper99"]
    with pytest.raises(ParameterError, match="'hopper99' is not a paper hopper"):
        ph.order_variants(cfg)


def test_curve_inputs(full):
    f8 = ph.curve_inputs(full, R, "08")
    assert f8["samples"] == ph.samples(R, "hopper55", SWEEP)
    assert f8["spec"]["labels"][0] == "S = 0.5 mm"
    assert f8["spec"]["panels"] == [5]
    f11 = ph.curve_inputs(full, R, "11")
    assert f11["samples"] == ["res/hopper15/prediction/c0.1/samples.csv",
                              "res/hopper55/segregation/S2_c0.1_axi/samples.csv"]
    assert f11["spec"]["bands"] == ["hopper15/c0.1", None]
    f12 = ph.curve_inputs(full, R, "12")
    assert f12["samples"] == ["res/hopper55/prediction/c0.2/samples.csv",
                              "res/hopper55/prediction/c0.5/samples.csv"]
    assert f12["spec"]["labels"] == ["x_f = 0.2", "x_f = 0.5"]
    with pytest.raises(ValueError, match="09"):
        ph.curve_inputs(full, R, "09")


def test_ensembles_and_refined_prediction(full, test_cfg):
    assert ph.ensemble_members(test_cfg) == ["0", "1"]
    assert ph.ensemble_member_samples(test_cfg, R, "hopper15", 0.1) == [
        "res/hopper15/ensemble/c0.1/m0/samples.csv", "res/hopper15/ensemble/c0.1/m1/samples.csv"]
    k = full["hopper_segregation"]["surface_tracer"]["grid_refine"]
    assert ph.refined_prediction(full, R) == (
        [] if k == 1 else [f"res/hopper15/prediction/c0.1_refine{k}/concentration.nc"])
    cfg = copy.deepcopy(full)
    cfg["hopper_segregation"]["surface_tracer"]["grid_refine"] = 1
    assert ph.refined_prediction(cfg, R) == []


def test_targets(full):
    t = ph.targets(full, R)
    for f in ("fig08", "fig09", "fig10", "fig11", "fig12", "hopper_geometry",
              "hopper_order_variants", "hopper_flow_diagnosis"):
        assert files.figure(R, f)[0] in t
    assert "res/tables/ensemble_bands.csv" in t
    assert len(t) == len(set(t))
    cfg = copy.deepcopy(full)
    cfg["paper"]["hopper_scenes"] = ["hopper15"]  # no calibration hopper: no hopper study
    assert ph.targets(cfg, R) == []


@pytest.mark.parametrize("path", ["hopper_segregation", "paper.calibration_scene",
                                  "scenes.hopper15.segregation"])
def test_a_missing_key_is_named(full, path):
    cfg = copy.deepcopy(full)
    *parents, key = path.split(".")
    d = cfg
    for p in parents:
        d = d[p]
    del d[key]
    with pytest.raises(ParameterError, match=f"no key '{key}'"):
        ph.runs(cfg)


def test_lookup_names_where_the_key_is_missing():
    with pytest.raises(ParameterError, match=r"config: a\.b has no key 'c' \(needed: a\.b\.c\)"):
        files.lookup({"a": {"b": {}}}, "a.b.c")
    with pytest.raises(ParameterError, match="the top level has no key 'x'"):
        files.lookup({}, "x")
    assert files.lookup({"a": {"b": 1}}, "a.b") == 1


def test_no_workflow_script_imports_the_plan():
    """A job's code hash covers the modules its script imports: the plan must not be one."""
    scripts = sorted((ROOT / "workflow" / "scripts").glob("*.py"))
    assert scripts
    for script in scripts:
        modules = provenance.code_modules(script)
        assert not [m for m in modules if m.startswith("granseg.plan")], script.name
