"""Scenes as data (granseg.scenes): defaults by kind, geometry checks, run tables, report rows."""

import copy

import numpy as np
import pytest
import yaml

from granseg import config as gconfig
from granseg import discharge
from granseg import scenes as gscenes
from granseg.errors import ParameterError

ROOT = gconfig.ROOT
EXAMPLE = ROOT / "config" / "examples" / "my_scenes.yaml"
BASE = yaml.safe_load(gconfig.CONFIG.read_text())


def with_scene(name, scene, **top):
    """config.yaml with one more scene (and top-level keys), resolved as the workflow does."""
    cfg = copy.deepcopy(BASE)
    cfg["scenes"][name] = scene
    cfg.update(top)
    return gscenes.resolve(cfg)


HOPPER = {"kind": "hopper", "geometry": {"half_angle": 30.0, "outlet_diameter": 0.02,
                                         "cylinder_height": 0.06, "fill_height": 0.15}}
DRUM = {"kind": "drum", "geometry": {"radius": 0.1, "fill_fraction": 0.35}}


def test_example_config_is_valid_and_takes_the_paper_values_it_leaves_out():
    cfg = gscenes.load(EXAMPLE)
    hopper, paper = cfg["scenes"]["my_hopper"], cfg["scenes"]["hopper55"]
    assert hopper["material"] == paper["material"]
    assert hopper["particles"] == paper["particles"]
    assert hopper["segregation"]["diffusivity"] == paper["segregation"]["diffusivity"]
    assert hopper["segregation"]["fines_fractions"] == [0.2]  # a list replaces the default's
    assert hopper["flow"]["fem"]["mesh_size"] == 0.008
    assert hopper["flow"]["fem"]["viscosity_min"] == paper["flow"]["fem"]["viscosity_min"]
    # the keys of the paper's studies are not inherited
    assert "calibration" not in hopper and "reference" not in hopper
    assert not set(gscenes.FEM_STUDY_KEYS) & set(hopper["flow"]["fem"])
    drum = cfg["scenes"]["my_drum"]
    assert drum["material"] == cfg["scenes"]["drum"]["material"]
    assert drum["rotation_rate"] == 1.0 and drum["geometry"]["fill_fraction"] == 0.35
    assert drum["ads"]["nx"] == 100
    assert drum["ads"]["t_end"] == cfg["scenes"]["drum"]["ads"]["t_end"]
    assert not {"sweeps", "convergence", "elastic_check", "reference"} & set(drum)


def test_resolve_leaves_the_paper_scenes_as_they_are_in_order():
    cfg = gscenes.resolve(BASE)
    for name in ("drum", "hopper55", "hopper15"):
        assert cfg["scenes"][name] == BASE["scenes"][name]
        assert yaml.safe_dump(cfg["scenes"][name], sort_keys=False) == yaml.safe_dump(
            BASE["scenes"][name], sort_keys=False)


def test_a_scene_without_a_kind_is_rejected():
    with pytest.raises(ParameterError, match=r"scenes\.x\.kind=None"):
        with_scene("x", {"geometry": {"radius": 0.1, "fill_fraction": 0.5}})


def _one_line(cfg, *words):
    with pytest.raises(ParameterError) as info:
        gscenes.check(cfg)
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message
    return message


def test_outlet_wider_than_the_cone_is_rejected_naming_the_key():
    scene = copy.deepcopy(HOPPER)
    scene["geometry"].pop("cylinder_height")
    scene["geometry"].update(outlet_diameter=0.2, cylinder_diameter=0.1)
    _one_line(with_scene("h", scene), "scenes.h.geometry.outlet_diameter=0.2 m",
              "wider than the cone", "cylinder_diameter=0.1")


def test_fill_above_the_vessel_is_rejected_naming_the_key():
    scene = copy.deepcopy(HOPPER)
    scene["geometry"].update(height=0.12)
    _one_line(with_scene("h", scene), "scenes.h.geometry.fill_height=0.15 m", "above the vessel",
              "height=0.12")


@pytest.mark.parametrize("fill", [0.0, 1.0, 1.2, -0.1])
def test_drum_fill_fraction_outside_0_1_is_rejected_naming_the_key(fill):
    scene = copy.deepcopy(DRUM)
    scene["geometry"]["fill_fraction"] = fill
    _one_line(with_scene("d", scene), f"scenes.d.geometry.fill_fraction={fill!r}", "(0, 1)")


@pytest.mark.parametrize("angle", [90.0, 95.0, 89.5])
def test_half_angle_at_or_past_90_is_rejected_naming_the_key(angle):
    scene = copy.deepcopy(HOPPER)
    scene["geometry"]["half_angle"] = angle
    _one_line(with_scene("h", scene), f"scenes.h.geometry.half_angle={angle!r} deg")


def test_the_schema_also_bounds_the_geometry_naming_the_key():
    scene = copy.deepcopy(DRUM)
    scene["geometry"]["fill_fraction"] = 1.2
    with pytest.raises(ParameterError, match=r"scenes\.d\.geometry\.fill_fraction"):
        gconfig.validate(with_scene("d", scene))


def test_cylinder_junction_from_height_or_diameter():
    g = HOPPER["geometry"]
    assert gscenes.cylinder_height(g) == 0.06
    assert gscenes.cylinder_height({**g, "cylinder_height": 0.0}) is None
    dc = 0.02 + 2 * 0.06 * 0.5773502691896257
    g2 = {k: v for k, v in g.items() if k != "cylinder_height"} | {"cylinder_diameter": dc}
    assert gscenes.cylinder_height(g2) == pytest.approx(0.06)


def test_roles_must_name_scenes_of_their_kind():
    cfg = gscenes.resolve(BASE)
    cfg["paper"]["prediction_scene"] = "drum"
    _one_line(cfg, "paper.prediction_scene='drum'")
    cfg = gscenes.resolve(BASE)
    cfg["report_scenes"] = ["nowhere"]
    _one_line(cfg, "report_scenes[0]='nowhere'")


def test_a_new_drum_runs_only_its_baseline_the_paper_drum_its_whole_table():
    cfg = gscenes.load(EXAMPLE)
    runs = gscenes.runs_of_drum(cfg, "my_drum")
    assert list(runs) == ["D16.1_S0.29"]
    assert runs["D16.1_S0.29"]["roles"] == ["baseline"]
    assert gscenes.runs_of_drum(cfg, "drum", studies=True) == gconfig.drum_runs(cfg)


def test_hopper_report_run_and_calibrated_S():
    cfg = gscenes.load(EXAMPLE)
    assert gscenes.hopper_run(cfg, "my_hopper") == {"S": 2.0e-3, "c0": 0.2,
                                                    "geometry": "axisymmetric"}
    scene = copy.deepcopy(HOPPER)
    scene["segregation"] = {"percolation_length": "calibrated"}
    cfg = gconfig.validate(with_scene("h", scene))
    gscenes.check(cfg)
    assert gscenes.hopper_run(cfg, "h")["S"] == "calibrated"


def test_report_parameters_name_their_sources():
    cfg = gscenes.load(EXAMPLE)
    rows = {r["quantity"]: r for r in gscenes.report_parameters(cfg, "my_hopper")}
    assert rows["cone half-angle"] == {"quantity": "cone half-angle", "value": "30 deg",
                                       "source": "configured"}
    assert rows["friction angle"]["source"] == "default = scenes.hopper55"
    assert rows["cone-cylinder junction"]["value"] == "60 mm"
    paper = {r["quantity"]: r for r in gscenes.report_parameters(cfg, "hopper55")}
    assert paper["outlet diameter D0"]["source"].startswith("assumed")
    assert paper["cone-cylinder junction"]["value"] == "none"
    assert paper["cone half-angle"]["source"] == "paper"


def test_beverloo_matches_the_reference_numbers():
    """facts.md: d = 2.24 mm, rho_b = 1500 kg/m3: D0 = 20 mm -> about 0.10 kg/s, 25 mm -> 0.19."""
    def beverloo(D0):
        fr = discharge.beverloo_froude(D0, 2.24e-3)
        return fr * 1500.0 * np.pi / 4 * D0**2 * np.sqrt(9.8 * D0)

    assert beverloo(0.020) == pytest.approx(0.10, abs=0.01)
    assert beverloo(0.025) == pytest.approx(0.19, abs=0.01)
    W = beverloo(0.025)
    out = discharge.compare(W, D0=0.025, d=2.24e-3, density=1500.0, gravity=9.8,
                            half_angle_deg=55.0, mass_flow=False)
    assert out["closest"]["name"].startswith("Beverloo (C = 0.58")
    assert out["closest"]["ratio"] == pytest.approx(1.0)
    # Brown & Richards at 55 deg: Fr = 0.72 (facts.md)
    br = next(r for r in out["rows"] if r["name"].startswith("Brown"))
    assert br["froude"] == pytest.approx(0.72, abs=0.01)


def test_low_friction_example_is_hopper15_but_its_friction():
    """config/examples/hopper15_low_friction.yaml writes hopper15 out in full (a scene of one's
    own inherits the 55 deg hopper): it must differ from it in the two friction values only."""
    cfg = gscenes.load(ROOT / "config" / "examples" / "hopper15_low_friction.yaml")
    mine, paper = cfg["scenes"]["hopper15_phi12"], cfg["scenes"]["hopper15"]
    assert mine["material"]["friction_angle"] == 12.0
    assert mine["material"]["wall_friction"] == pytest.approx(np.tan(np.radians(12.0)), abs=0.005)
    for part in (mine, paper):  # the studies' keys (paper scenes' only), inherited here
        for study in ("beverloo", "mesh_levels"):
            part["flow"]["fem"].pop(study, None)
    for key in ("geometry", "particles", "segregation", "flow", "ads", "gravity"):
        a = {k: v for k, v in mine[key].items() if k not in ("assumed", "note")} \
            if isinstance(mine[key], dict) else mine[key]
        b = {k: v for k, v in paper[key].items() if k not in ("assumed", "note")} \
            if isinstance(paper[key], dict) else paper[key]
        assert a == b, key
    rest = {k: v for k, v in mine["material"].items()
            if k not in ("friction_angle", "wall_friction")}
    assert rest == {k: paper["material"][k] for k in rest}
