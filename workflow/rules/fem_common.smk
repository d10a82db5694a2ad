# Helpers of the FEM rules (mesh.smk, flow.smk, export.smk, fem_figures.smk): which scenes have a
# FEM solver, the config keys a FEM solve depends on (only those, so editing D, S or the ADS
# settings never reruns a solve), the ADS cell size of an export and the FEM final targets.
# Functions only (the rules are in the files named above).

# Keys of flow.fem that configure the mesh study only, not the run exported to the ADS.
FEM_STUDY_KEYS = gscenes.FEM_STUDY_KEYS


def fem_scenes(kind=None):
    """Scenes with `flow.source: fem` (solved by granseg.fem.drum or granseg.fem.hopper, by
    their kind), all or those of ``kind`` (drum, hopper)."""
    return [s for s in scenes_with_flow_source("fem")
            if kind is None or config["scenes"][s]["kind"] == kind]


def hopper_config(scene):
    """granseg.fem.hopper.HopperConfig keywords from the configuration of ``scene`` (rule
    params, so a change reruns the hopper's mesh, solve and export)."""
    s = config["scenes"][scene]
    g, m = s["geometry"], s["material"]
    fem = {k: v for k, v in s["flow"]["fem"].items() if k not in FEM_STUDY_KEYS}
    return {
        "half_angle_deg": g["half_angle"], "fill_height": g["fill_height"],
        "outlet_diameter": g["outlet_diameter"],
        "cylinder_height": gscenes.cylinder_height(g),
        "density": m["density"], "friction_angle": m["friction_angle"],
        "cohesion": m["cohesion"], "wall_friction": m["wall_friction"],
        "gravity": s["gravity"], **fem,
    }


def fem_scene_inputs(scene):
    """The configuration a FEM solve of ``scene`` reads (geometry, rotation, gravity, material,
    flow.fem without the study keys); rule params, so a change reruns the solve."""
    s = config["scenes"][scene]
    fem = {k: v for k, v in s["flow"]["fem"].items() if k not in FEM_STUDY_KEYS}
    keys = ("geometry", "rotation_rate", "gravity", "material")
    return {**{k: s[k] for k in keys if k in s}, "flow": {"fem": fem}}


def fem_overrides(scene):
    """Solver settings of flow.fem beyond granseg.fem.drum.params_from_config's own keys."""
    fem = config["scenes"][scene]["flow"]["fem"]
    keys = ("rheology", "size_surface", "warm_start_size", "viscosity_min")
    return {k: fem[k] for k in keys if k in fem}


def drum_eta_calibrated():
    """Drum FEM scenes whose viscosity floor eta_min comes from calibrate_viscosity_floor
    (flow.fem.viscosity_min_calibration.enabled), not from flow.fem.viscosity_min."""
    return [s for s in fem_scenes("drum") if (config["scenes"][s]["flow"]["fem"].get(
        "viscosity_min_calibration") or {}).get("enabled", False)]


def drum_eta_input(scene):
    """``[calibration JSON]`` when ``scene``'s eta_min is calibrated, else ``[]`` (the
    solves then use flow.fem.viscosity_min)."""
    if scene not in drum_eta_calibrated():
        return []
    return [f"{RESULTS}/{scene}/flow/viscosity_min_calibration.json"]


def ads_cell_size(scene, grid_factor=1.0):
    """Square ADS cell size (m) of ``scene``'s grid scaled by ``grid_factor``."""
    s = config["scenes"][scene]
    nx, ny = gconfig.scaled_grid(s["ads"], grid_factor)
    if nx != ny:
        raise ValueError(f"config scenes.{scene}.ads: a FEM export needs nx == ny, got "
                         f"{nx} x {ny}")
    return 2.0 * s["geometry"]["radius"] / nx


def fem_targets():
    """Final targets of the FEM part: the paper drum's (when its flow source is fem), Table 1
    and each hopper's exported flow and summary."""
    out = [f"{RESULTS}/{h}/flow/{f}" for h in fem_scenes("hopper")
           for f in ("fields.nc", "summary.json")]
    out += [f for s in drum_eta_calibrated()
            for f in figure(f"viscosity_min_calibration_{s}")]
    if DRUM_SCENE in fem_scenes("drum"):
        out += (figure("fig04") + figure("fem_drum_summary")
                + [f"{RESULTS}/{DRUM_SCENE}/flow/fields.nc"])
    if table1_scenes():
        out += figure("table1") + [RESULTS + "/tables/table1.csv"]
    if beverloo_scenes():
        out += figure("beverloo")
    return out


def beverloo_scenes():
    """Hoppers whose flow.fem configures a Beverloo study (outlet-diameter sweep)."""
    return [s for s in fem_scenes("hopper") if "beverloo" in config["scenes"][s]["flow"]["fem"]]


def table1_scenes():
    """FEM scenes with Table 1 rows: those that configure flow.fem.mesh_levels (the paper's
    drum and 15 deg hopper; a scene never inherits them)."""
    return [s for s in fem_scenes() if "mesh_levels" in config["scenes"][s]["flow"]["fem"]]


def elastic_targets():
    """The elastic-constants check (elastic.smk): its JSON and figure, when the paper drum's
    flow is the FEM solution and it configures elastic_check."""
    if DRUM_SCENE not in fem_scenes("drum") or "elastic_check" not in DRUM:
        return []
    return [f"{RESULTS}/{DRUM_SCENE}/flow/elastic_check.json"] + figure("elastic_check")
