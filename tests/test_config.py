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
    assert list(runs) == ["D16.1_S0.29", "D8_S0.29", "D16.1_S0.58", "D16.1_S0.29_g0.5"]
    assert set(runs["D16.1_S0.29"]["roles"]) == {"baseline", "sweep_D", "sweep_S", "grid"}
    assert runs["D8_S0.29"]["diffusivity"] == 8.0e-6
    assert runs["D16.1_S0.29_g0.5"]["grid_factor"] == 0.5
    assert gconfig.scaled_grid({"nx": 48, "ny": 48}, 0.5) == (24, 24)
