# Export of a solved FEM flow onto ADS grids as contract files (linear interpolation on the P2
# velocity's sub-triangles, as the paper). Drum: results/drum/flow/fields.nc on the main ADS
# grid (ads.nx x ads.ny cells over [-R0, R0]^2) and results/drum/convergence/<grid>/fields.nc on
# the scaled grids of the ADS grid study and the Fig. 5 run; only the export reruns per grid,
# every grid reads the same solve (native.vtu, summary.json). Hoppers: export_hopper_fields
# writes the transient axisymmetric contract file (at most export_samples times, outlet mask)
# with summary.json, discharge.csv (W(t), masses), speed.png and native/flow.pvd.


rule export_fields:
    message:
        "FEM flow of {wildcards.scene} on the ADS grid"
    input:
        native=RESULTS + "/{scene}/flow/native.vtu",
        summary=RESULTS + "/{scene}/flow/summary.json",
    output:
        flow=RESULTS + "/{scene}/flow/fields.nc",
        record=RESULTS + "/{scene}/flow/fields.yaml",
    params:
        grid_spacing=lambda w: ads_cell_size(w.scene),
        code=script_code("export_fields.py"),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("drum")),
    log:
        RESULTS + "/{scene}/logs/export_fields.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/export_fields.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/export_fields.py"


rule export_fields_on_grid:
    message:
        "FEM flow of {wildcards.scene} on ADS grid {wildcards.grid}"
    input:
        native=RESULTS + "/{scene}/flow/native.vtu",
        summary=RESULTS + "/{scene}/flow/summary.json",
    output:
        flow=RESULTS + "/{scene}/convergence/{grid}/fields.nc",
        record=RESULTS + "/{scene}/convergence/{grid}/fields.yaml",
    params:
        grid_spacing=lambda w: ads_cell_size(w.scene, float(w.grid[1:])),
        code=script_code("export_fields.py"),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("drum")),
    log:
        RESULTS + "/{scene}/logs/export_fields_on_grid/{grid}.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/export_fields_on_grid/{grid}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/export_fields.py"


rule export_hopper_fields:
    message:
        "FEM discharge of {wildcards.scene} on the ADS grid"
    input:
        run=RESULTS + "/{scene}/flow/run.npz",
    output:
        flow=RESULTS + "/{scene}/flow/fields.nc",
        summary=report(RESULTS + "/{scene}/flow/summary.json",
                       caption="../report/flow_summary_json.rst", category="FEM flow"),
        discharge=RESULTS + "/{scene}/flow/discharge.csv",
        speed=RESULTS + "/{scene}/flow/speed.png",
        native=RESULTS + "/{scene}/flow/native/flow.pvd",
        record=RESULTS + "/{scene}/flow/fields.yaml",
    params:
        code=script_code("export_hopper_fields.py"),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("hopper")),
    log:
        RESULTS + "/{scene}/logs/export_hopper_fields.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/export_hopper_fields.tsv"
    priority: 10  # the hopper chain to the calibration is the critical path
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    script:
        "../scripts/export_hopper_fields.py"
