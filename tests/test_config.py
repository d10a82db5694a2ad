"""The configuration files against the schema, the merge rule and the run table."""

import copy

import pytest
import yaml
from snakemake.utils import update_config

from granseg import config as gconfig
from granseg.errors import ParameterError

BASE = yaml.safe_load(gconfig.CONFIG.read_text())
TEST = gconfig.ROOT / "config" / "test.yaml"


def with_value(path, value):
    cfg = copy.deepcopy(BASE)
    *head, last = path.split(".")
    node = cfg
    for key in head:
        node = node[key]
    node[last] = value
    return cfg


def test_config_and_test_config_are_valid():
    cfg = gconfig.load()
    assert cfg["scenes"]["drum"]["segregation"]["diffusivity"] == pytest.approx(16.1e-6)
    test = gconfig.load(TEST)
    assert test["scenes"]["drum"]["ads"]["nx"] < cfg["scenes"]["drum"]["ads"]["nx"]
    # keys the test file does not mention come from config.yaml
    assert test["scenes"]["drum"]["material"] == cfg["scenes"]["drum"]["material"]


def test_merge_is_snakemakes_merge():
    override = yaml.safe_load(TEST.read_text())
    ours = gconfig.merge(BASE, override)
    theirs = copy.deepcopy(BASE)
    update_config(theirs, override)
    assert ours == theirs


@pytest.mark.parametrize(
    ("path", "value", "words"),
    [
        ("scenes.drum.segregation.diffusivity", -1e-6, ["scenes.drum.segregation.diffusivity",
                                                       "-1e-06", "minimum"]),
        ("scenes.drum.segregation.initial_fines", 1.5, ["initial_fines", "1.5", "maximum"]),
        ("scenes.drum.material.friction_angle", 95.0, ["friction_angle", "95.0"]),
        ("scenes.hopper55.geometry.half_angle", -5.0, ["half_angle", "-5.0"]),
        ("scenes.drum.flow.source", "dem", ["source", "dem"]),
        ("scenes.drum.ads.nx", 10.5, ["nx", "10.5", "integer"]),
        ("scenes.drum.sweeps.percolation_length", [0.29e-3, -1.0], ["percolation_length", "-1.0"]),
        ("scenes.drum.segregation.difusivity", 1e-6, ["difusivity"]),  # a typo is not ignored
        ("scenes.drum.flow.fem.viscosity_min", -0.1, ["viscosity_min", "-0.1", "minimum"]),
        ("scenes.drum.flow.fem.size_surface", 0.05, ["size_surface", "0.05", "maximum"]),
        ("scenes.drum.flow.fem.rheology", "bingham", ["rheology", "bingham"]),
        ("scenes.drum.flow.fem.mesh_levels", [0.003], ["mesh_levels", "0.003"]),
        ("scenes.drum.flow.fem.eta_min", 0.1, ["eta_min"]),  # unknown FEM key
        ("scenes.drum.ads.steady_solver", "newton", ["steady_solver", "newton"]),
        ("scenes.drum.ads.steady_tol", None, ["steady_solver", "steady_tol", "null"]),
        # issue 13: the hopper order variants' ingredients
        ("hopper_segregation.order_variants.heap-axi.fill", "pile",
         ["order_variants.heap-axi.fill", "'pile'"]),
        ("hopper_segregation.order_variants.invariant-axi.shear", "gradient",
         ["invariant-axi.shear", "'gradient'"]),
        ("hopper_segregation.order_variants.dfield-axi.diffusivity", "shear",
         ["dfield-axi.diffusivity", "'shear'"]),
        ("hopper_segregation.order_variants.gt-axi.direction", "normal",
         ["gt-axi.direction", "'normal'"]),
        ("hopper_segregation.heap_fill.amplitude", 1.5, ["heap_fill.amplitude", "1.5"]),
    ],
)
def test_bad_values_rejected_with_one_line_naming_them(path, value, words):
    with pytest.raises(ParameterError) as info:
        gconfig.validate(with_value(path, value))
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message


def test_snapshot_after_t_end_rejected():
    with pytest.raises(ParameterError, match=r"snapshot_times: 99.0 s is after"):
        gconfig.validate(with_value("scenes.drum.figures.snapshot_times", [0.0, 99.0]))


def test_run_table_deduplicates_and_labels_in_mm():
    runs = gconfig.drum_runs(gconfig.load(TEST))
    assert list(runs) == ["D16.1_S0.29", "D8_S0.29", "D16.1_S0.58", "D16.1_S0.29_g0.5",
                          "D16.1_S0.29_g0.5_transient"]
    assert set(runs["D16.1_S0.29"]["roles"]) == {"baseline", "sweep_D", "sweep_S", "grid"}
    assert runs["D8_S0.29"]["diffusivity"] == 8.0e-6
    assert runs["D16.1_S0.29_g0.5"]["grid_factor"] == 0.5


def test_steady_runs_implicit_and_fig5_run_time_stepped():
    cfg = gconfig.load(TEST)
    drum = cfg["scenes"]["drum"]
    runs = gconfig.drum_runs(cfg)
    snap = runs["D16.1_S0.29_g0.5_transient"]
    assert snap["roles"] == ["snapshots"]
    fig5 = gconfig.run_settings(drum, snap)
    assert fig5["steady_solver"] == "explicit" and fig5["steady_tol"] is None
    assert fig5["t_end"] == max(drum["figures"]["snapshot_times"])
    base = gconfig.run_settings(drum, runs["D16.1_S0.29"])
    assert base["steady_solver"] == "implicit"
    assert base["steady_tol"] == drum["ads"]["steady_tol"]
    # with explicit steady runs on the main grid the baseline itself serves Fig. 5
    cfg["scenes"]["drum"]["ads"]["steady_solver"] = "explicit"
    cfg["scenes"]["drum"]["figures"]["snapshot_grid_factor"] = 1.0
    runs = gconfig.drum_runs(cfg)
    assert "snapshots" in runs["D16.1_S0.29"]["roles"]
    assert not any(label.endswith("_transient") for label in runs)
    assert gconfig.scaled_grid({"nx": 48, "ny": 48}, 0.5) == (24, 24)


def test_order_variants_accept_every_ingredient_and_a_null_variant_is_left_out():
    cfg = gconfig.load(TEST)
    v = cfg["hopper_segregation"]["order_variants"]
    assert v["default-planar"] is None  # switched off by the test config
    assert v["heap-axi"]["fill"] == "heap" and v["invariant-axi"]["shear"] == "magnitude"
    assert v["dfield-axi"]["diffusivity"] == "shear_field"
    assert v["gt-axi"]["direction"] == "shear_normal"
    on = [k for k, x in v.items() if x is not None]
    assert cfg["hopper_segregation"]["order_reference"] in on and len(on) == 5
    gconfig.validate(with_value("hopper_segregation.order_variants", None))
