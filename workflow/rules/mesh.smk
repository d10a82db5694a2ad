# FEM meshes: results/<scene>/mesh/initial.npz, the mesh the FEM solve starts from (stored without
# loss; solve_flow and solve_hopper_flow read it, then move and remesh it as the free surface
# evolves), initial.vtu (the same mesh, to view) and mesh.json (drum) or initial.json (hoppers):
# element count, area or volume. Helpers in fem_common.smk.


rule generate_mesh:
    message:
        "Starting FEM mesh of {wildcards.scene}"
    output:
        mesh=RESULTS + "/{scene}/mesh/initial.npz",
        vtu=RESULTS + "/{scene}/mesh/initial.vtu",
        info=RESULTS + "/{scene}/mesh/mesh.json",
    params:
        scene=lambda w: fem_scene_inputs(w.scene),
        overrides=lambda w: fem_overrides(w.scene),
        code=script_code("generate_mesh.py"),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("drum")),
    log:
        RESULTS + "/{scene}/logs/generate_mesh.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/generate_mesh.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/generate_mesh.py"


rule generate_hopper_mesh:
    message:
        "Starting FEM mesh of {wildcards.scene} (axisymmetric section)"
    output:
        mesh=RESULTS + "/{scene}/mesh/initial.npz",
        vtu=RESULTS + "/{scene}/mesh/initial.vtu",
        info=RESULTS + "/{scene}/mesh/initial.json",
    params:
        hopper=lambda w: hopper_config(w.scene),
        code=script_code("generate_hopper_mesh.py"),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("hopper")),
    log:
        RESULTS + "/{scene}/logs/generate_hopper_mesh.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/generate_hopper_mesh.tsv"
    priority: 10  # the hopper chain to the calibration is the critical path
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/generate_hopper_mesh.py"
