# Bulk flow fields on the ADS grid, as contract NetCDF files results/<scene>/flow/fields.nc.
# A scene's `flow.source` selects the rule that makes its file: `lens` (analytic thin-layer drum
# field, generate_flow_field here); `fem` (solve_flow here, starting from the mesh file of
# generate_mesh in mesh.smk, then export_fields in export.smk onto the ADS grid: [-R0, R0]^2 with
# ads.nx x ads.ny cells for the drum, axis at the origin, lab frame with the computed inclined
# surface), so the segregation and figure rules read either source unchanged.
# calibrate_viscosity_floor meshes its own coarse and fine levels (no mesh file: its solves differ
# from solve_flow's in size and eta_min).
# The flow rules take no segregation or ADS parameters, so editing D or S never reruns them.


rule generate_flow_field:
    message:
        "Analytic thin-layer flow field of {wildcards.scene}"
    output:
        flow=RESULTS + "/{scene}/flow/fields.nc",
        record=RESULTS + "/{scene}/flow/fields.yaml",
    params:
        radius=lambda w: config["scenes"][w.scene]["geometry"]["radius"],
        delta0=lambda w: config["scenes"][w.scene]["flow"]["lens"]["delta0"],
        omega=lambda w: config["scenes"][w.scene]["rotation_rate"],
        nx=lambda w: config["scenes"][w.scene]["ads"]["nx"],
        ny=lambda w: config["scenes"][w.scene]["ads"]["ny"],
        code=script_code("generate_flow_field.py"),
    wildcard_constraints:
        scene=_alternatives(scenes_with_flow_source("lens")),
    log:
        RESULTS + "/{scene}/logs/generate_flow_field.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/generate_flow_field.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/generate_flow_field.py"


rule calibrate_viscosity_floor:
    message:
        "Viscosity floor eta_min of {wildcards.scene} matching the DEM layer thickness delta0"
    output:
        calibration=report(
            RESULTS + "/{scene}/flow/viscosity_min_calibration.json",
            caption="../report/viscosity_min_calibration_json.rst",
            category="FEM flow",
        ),
        png=report(RESULTS + "/figures/viscosity_min_calibration_{scene}.png",
                   caption="../report/viscosity_min_calibration.rst", category="FEM flow"),
        pdf=RESULTS + "/figures/viscosity_min_calibration_{scene}.pdf",
        record=RESULTS + "/{scene}/flow/viscosity_min_calibration.yaml",
    params:
        scene=lambda w: fem_scene_inputs(w.scene),
        overrides=lambda w: fem_overrides(w.scene),
        settings=lambda w: config["scenes"][w.scene]["flow"]["fem"]["viscosity_min_calibration"],
        target=lambda w: config["scenes"][w.scene]["flow"]["lens"]["delta0"],
        dpi=config["figures"]["dpi"],
        code=script_code("calibrate_viscosity_floor.py"),
    wildcard_constraints:
        scene=_alternatives(drum_eta_calibrated()),
    log:
        RESULTS + "/{scene}/logs/calibrate_viscosity_floor.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/calibrate_viscosity_floor.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=40,
    script:
        "../scripts/calibrate_viscosity_floor.py"


rule solve_flow:
    message:
        "FEM flow of {wildcards.scene} (steady, computed free surface)"
    input:
        mesh=RESULTS + "/{scene}/mesh/initial.npz",
        viscosity_min=lambda w: drum_eta_input(w.scene),
    output:
        native=RESULTS + "/{scene}/flow/native.vtu",
        summary=report(
            RESULTS + "/{scene}/flow/summary.json",
            caption="../report/flow_summary_json.rst",
            category="FEM flow",
        ),
        profile=RESULTS + "/{scene}/flow/surface_velocity.csv",
        record=RESULTS + "/{scene}/flow/solve_flow.yaml",
    params:
        scene=lambda w: fem_scene_inputs(w.scene),
        overrides=lambda w: fem_overrides(w.scene),
        delta0_reference=lambda w: config["scenes"][w.scene]["flow"]["lens"]["delta0"],
        code=script_code("solve_flow.py"),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("drum")),
    log:
        RESULTS + "/{scene}/logs/solve_flow.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/solve_flow.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    script:
        "../scripts/solve_flow.py"


rule solve_hopper_flow:
    message:
        "FEM discharge of {wildcards.scene} (quasi-static stages, descending free surface)"
    input:
        mesh=RESULTS + "/{scene}/mesh/initial.npz",
    output:
        run=RESULTS + "/{scene}/flow/run.npz",
        record=RESULTS + "/{scene}/flow/solve_flow.yaml",
    params:
        hopper=lambda w: hopper_config(w.scene),
        code=script_code("solve_hopper_flow.py"),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("hopper")),
    log:
        RESULTS + "/{scene}/logs/solve_hopper_flow.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/solve_hopper_flow.tsv"
    priority: 10  # the hopper chain to the calibration is the critical path
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    script:
        "../scripts/solve_hopper_flow.py"
