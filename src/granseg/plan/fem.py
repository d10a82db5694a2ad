"""The plan of the FEM part (workflow/rules/mesh.smk, flow.smk, export.smk, fem_figures.smk,
elastic.smk): which scenes have a FEM solver, the config keys a FEM solve depends on (only
those, so editing D, S or the ADS settings never reruns a solve), the ADS cell size of an
export and the FEM final targets."""

from granseg import config as gconfig
from granseg import scenes as gscenes
from granseg.plan.files import figure, lookup

#: keys of flow.fem that configure the mesh study only, not the run exported to the ADS
FEM_STUDY_KEYS = gscenes.FEM_STUDY_KEYS


def scenes_with_flow_source(config: dict, source: str) -> list[str]:
    """Names of the scenes whose flow field comes from ``source`` (lens, fem), config order."""
    return [name for name, s in lookup(config, "scenes").items()
            if s["flow"]["source"] == source]


def fem_scenes(config: dict, kind: str | None = None) -> list[str]:
    """Scenes with ``flow.source: fem`` (solved by granseg.fem.drum or granseg.fem.hopper, by
    their kind), all or those of ``kind`` (drum, hopper)."""
    return [s for s in scenes_with_flow_source(config, "fem")
            if kind is None or config["scenes"][s]["kind"] == kind]


def _fem(config: dict, scene: str) -> dict:
    return lookup(config, f"scenes.{scene}.flow.fem")


def hopper_config(config: dict, scene: str) -> dict:
    """granseg.fem.hopper.HopperConfig keywords from the configuration of ``scene`` (rule
    params, so a change reruns the hopper's mesh, solve and export)."""
    s = lookup(config, f"scenes.{scene}")
    g, m = s["geometry"], s["material"]
    fem = {k: v for k, v in _fem(config, scene).items() if k not in FEM_STUDY_KEYS}
    return {
        "half_angle_deg": g["half_angle"], "fill_height": g["fill_height"],
        "outlet_diameter": g["outlet_diameter"],
        "cylinder_height": gscenes.cylinder_height(g),
        "density": m["density"], "friction_angle": m["friction_angle"],
        "cohesion": m["cohesion"], "wall_friction": m["wall_friction"],
        "gravity": s["gravity"], **fem,
    }


def scene_inputs(config: dict, scene: str) -> dict:
    """The configuration a FEM solve of ``scene`` reads (geometry, rotation, gravity, material,
    flow.fem without the study keys); rule params, so a change reruns the solve."""
    s = lookup(config, f"scenes.{scene}")
    fem = {k: v for k, v in _fem(config, scene).items() if k not in FEM_STUDY_KEYS}
    keys = ("geometry", "rotation_rate", "gravity", "material")
    return {**{k: s[k] for k in keys if k in s}, "flow": {"fem": fem}}


def overrides(config: dict, scene: str) -> dict:
    """Solver settings of flow.fem beyond granseg.fem.drum.params_from_config's own keys."""
    fem = _fem(config, scene)
    keys = ("rheology", "size_surface", "warm_start_size", "viscosity_min")
    return {k: fem[k] for k in keys if k in fem}


def eta_calibrated(config: dict) -> list[str]:
    """Drum FEM scenes whose viscosity floor eta_min comes from calibrate_viscosity_floor
    (flow.fem.viscosity_min_calibration.enabled), not from flow.fem.viscosity_min."""
    return [s for s in fem_scenes(config, "drum") if (_fem(config, s).get(
        "viscosity_min_calibration") or {}).get("enabled", False)]


def eta_input(config: dict, results: str, scene: str) -> list[str]:
    """``[calibration JSON]`` when ``scene``'s eta_min is calibrated, else ``[]`` (the
    solves then use flow.fem.viscosity_min)."""
    if scene not in eta_calibrated(config):
        return []
    return [f"{results}/{scene}/flow/viscosity_min_calibration.json"]


def ads_cell_size(config: dict, scene: str, grid_factor: float = 1.0) -> float:
    """Square ADS cell size (m) of ``scene``'s grid scaled by ``grid_factor``."""
    s = lookup(config, f"scenes.{scene}")
    nx, ny = gconfig.scaled_grid(s["ads"], grid_factor)
    if nx != ny:
        raise ValueError(f"config scenes.{scene}.ads: a FEM export needs nx == ny, got "
                         f"{nx} x {ny}")
    return 2.0 * s["geometry"]["radius"] / nx


def beverloo_scenes(config: dict) -> list[str]:
    """Hoppers whose flow.fem configures a Beverloo study (outlet-diameter sweep)."""
    return [s for s in fem_scenes(config, "hopper") if "beverloo" in _fem(config, s)]


def table1_scenes(config: dict) -> list[str]:
    """FEM scenes with Table 1 rows: those that configure flow.fem.mesh_levels (the paper's
    drum and 15 deg hopper; a scene never inherits them)."""
    return [s for s in fem_scenes(config) if "mesh_levels" in _fem(config, s)]


def targets(config: dict, results: str) -> list[str]:
    """Final targets of the FEM part: the paper drum's (when its flow source is fem), Table 1
    and each hopper's exported flow and summary."""
    drum = lookup(config, "paper.drum_scene")
    out = [f"{results}/{h}/flow/{f}" for h in fem_scenes(config, "hopper")
           for f in ("fields.nc", "summary.json")]
    out += [f for s in eta_calibrated(config)
            for f in figure(results, f"viscosity_min_calibration_{s}")]
    if drum in fem_scenes(config, "drum"):
        out += (figure(results, "fig04") + figure(results, "fem_drum_summary")
                + [f"{results}/{drum}/flow/fields.nc"])
    if table1_scenes(config):
        out += figure(results, "table1") + [results + "/tables/table1.csv"]
    if beverloo_scenes(config):
        out += figure(results, "beverloo")
    return out


def elastic_targets(config: dict, results: str) -> list[str]:
    """The elastic-constants check (elastic.smk): its JSON and figure, when the paper drum's
    flow is the FEM solution and it configures elastic_check."""
    drum = lookup(config, "paper.drum_scene")
    if drum not in fem_scenes(config, "drum") or "elastic_check" not in config["scenes"][drum]:
        return []
    return [f"{results}/{drum}/flow/elastic_check.json"] + figure(results, "elastic_check")
