# Verification of the ADS schemes against exact solutions, and the ADS grid study of the drum
# (the baseline run repeated on scaled grids, compared along the centre line).


rule run_ads_verification:
    message:
        "ADS verification against exact solutions"
    output:
        table=report(
            RESULTS + "/verification/ads.csv", caption="../report/ads_csv.rst", category="Verification"
        ),
        record=RESULTS + "/verification/ads.yaml",
    params:
        quick=config["verification"]["quick"],
        code=script_code("run_ads_verification.py"),
    log:
        RESULTS + "/verification/logs/run_ads_verification.log",
    benchmark:
        RESULTS + "/verification/benchmarks/run_ads_verification.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/run_ads_verification.py"


rule generate_flow_field_on_grid:
    message:
        "Analytic thin-layer flow field of {wildcards.scene} on grid {wildcards.grid}"
    output:
        flow=RESULTS + "/{scene}/convergence/{grid}/fields.nc",
        record=RESULTS + "/{scene}/convergence/{grid}/fields.yaml",
    params:
        radius=lambda w: config["scenes"][w.scene]["geometry"]["radius"],
        delta0=lambda w: config["scenes"][w.scene]["flow"]["lens"]["delta0"],
        omega=lambda w: config["scenes"][w.scene]["rotation_rate"],
        nx=lambda w: gconfig.scaled_grid(config["scenes"][w.scene]["ads"], float(w.grid[1:]))[0],
        ny=lambda w: gconfig.scaled_grid(config["scenes"][w.scene]["ads"], float(w.grid[1:]))[1],
        code=script_code("generate_flow_field.py"),
    wildcard_constraints:
        scene=_alternatives(scenes_with_flow_source("lens")),
    log:
        RESULTS + "/{scene}/logs/generate_flow_field_on_grid/{grid}.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/generate_flow_field_on_grid/{grid}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/generate_flow_field.py"


rule compare_ads_grids:
    message:
        "ADS grid study: grid dependence of the drum centre-line profile"
    input:
        concentration=concentration(GRID_RUNS),
    output:
        table=report(RESULTS + "/tables/ads_grid_study.csv", caption="../report/ads_grid_study.rst", category="Drum"),
        record=RESULTS + "/tables/ads_grid_study.yaml",
    params:
        runs=GRID_RUNS,
        grid_factors=GRID_FACTORS,
        radius=DRUM["geometry"]["radius"],
        code=script_code("compare_ads_grids.py"),
    log:
        f"{RESULTS}/{DRUM_SCENE}/logs/compare_ads_grids.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/compare_ads_grids.py"
