# FEM meshes: results/<scene>/mesh/initial.vtu (the starting mesh; the solve remeshes as the free
# surface moves) and mesh.json (element count, area). Also the helpers of the FEM rules in
# flow.smk, export.smk and fem_figures.smk: which scenes have a FEM solver, and the config keys a
# FEM solve depends on (only those, so editing D, S or the ADS settings never reruns a solve).

# Scenes whose FEM solver the pipeline runs (granseg.fem.drum); hoppers join with their API.
FEM_SOLVERS = ["drum"]
# Modules a drum solve runs (editing one of them reruns the solve; the hopper modules do not).
FEM_DRUM_CODE = ["fem/__init__.py", "fem/drum.py", "fem/forms.py", "fem/mesh.py",
                 "fem/rheology.py", "fem/export.py"]
# Keys of flow.fem that configure the mesh study only, not the run exported to the ADS.
FEM_STUDY_KEYS = ("mesh_levels", "table1_points")


def fem_scenes():
    """Scenes with `flow.source: fem` whose solver the pipeline runs."""
    return [s for s in scenes_with_flow_source("fem") if s in FEM_SOLVERS]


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
        scene=_alternatives(fem_scenes()),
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
