# FEM meshes: results/<scene>/mesh/initial.vtu (the starting mesh; the solve remeshes as the free
# surface moves) and mesh.json (element count, area). Also the helpers of the FEM rules in
# flow.smk, export.smk and fem_figures.smk: which scenes have a FEM solver, and the config keys a
# FEM solve depends on (only those, so editing D, S or the ADS settings never reruns a solve).

# Scenes whose FEM solver the pipeline runs: granseg.fem.drum and granseg.fem.hopper.
FEM_SOLVERS = ["drum", "hopper55", "hopper15"]
HOPPER_CODE = ["fem/__init__.py", "fem/hopper.py", "fem/hopper_mesh.py", "fem/axisym.py",
               "fem/rheology.py", "fem/export.py", "fem/mesh.py"]
# Modules a drum solve runs (editing one of them reruns the solve; the hopper modules do not).
FEM_DRUM_CODE = ["fem/__init__.py", "fem/drum.py", "fem/forms.py", "fem/mesh.py",
                 "fem/rheology.py", "fem/export.py"]
# Keys of flow.fem that configure the mesh study only, not the run exported to the ADS.
FEM_STUDY_KEYS = ("mesh_levels", "table1_points")


def fem_scenes(kind=None):
    """Scenes with `flow.source: fem` whose solver the pipeline runs (``kind``: drum, hopper)."""
    scenes = [s for s in scenes_with_flow_source("fem") if s in FEM_SOLVERS]
    if kind == "drum":
        return [s for s in scenes if s == "drum"]
    if kind == "hopper":
        return [s for s in scenes if s.startswith("hopper")]
    return scenes


def hopper_config(scene):
    """granseg.fem.hopper.HopperConfig keywords from the configuration of ``scene`` (rule
    params, so a change reruns the hopper's mesh, solve and export)."""
    s = config["scenes"][scene]
    g, m = s["geometry"], s["material"]
    fem = {k: v for k, v in s["flow"]["fem"].items() if k not in FEM_STUDY_KEYS}
    return {
        "half_angle_deg": g["half_angle"], "fill_height": g["fill_height"],
        "outlet_diameter": g["outlet_diameter"],
        "cylinder_height": g["cylinder_height"] or None,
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


rule generate_mesh:
    message:
        "Starting FEM mesh of {wildcards.scene}"
    input:
        code=package_code(*FEM_DRUM_CODE),
    output:
        mesh="results/{scene}/mesh/initial.vtu",
        info="results/{scene}/mesh/mesh.json",
    params:
        scene=lambda w: fem_scene_inputs(w.scene),
        overrides=lambda w: fem_overrides(w.scene),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("drum")),
    log:
        "results/{scene}/logs/generate_mesh.log",
    benchmark:
        "results/{scene}/benchmarks/generate_mesh.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/generate_mesh.py"


rule generate_hopper_mesh:
    message:
        "Starting FEM mesh of {wildcards.scene} (axisymmetric section)"
    input:
        code=package_code(*HOPPER_CODE),
    output:
        mesh="results/{scene}/mesh/initial.vtu",
        info="results/{scene}/mesh/initial.json",
    params:
        hopper=lambda w: hopper_config(w.scene),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("hopper")),
    log:
        "results/{scene}/logs/generate_hopper_mesh.log",
    benchmark:
        "results/{scene}/benchmarks/generate_hopper_mesh.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/generate_hopper_mesh.py"
