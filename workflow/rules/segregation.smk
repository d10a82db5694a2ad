# ADS solves in a flow field: results/drum/segregation/<run>/concentration.nc, one per run of the
# run table (baseline, Fig. 7 sweeps, grid study, the time-stepped Fig. 5 run). A run's label
# encodes D (mm2/s) and S (mm), so a new sweep value is a new run and earlier runs stay cached.
# Steady runs use ads.steady_solver (implicit by default); the Fig. 5 run marches in time.


rule solve_segregation:
    message:
        "ADS run {wildcards.run} of the drum"
    input:
        flow=lambda w: drum_flow(w.run),
    output:
        concentration=RESULTS + "/drum/segregation/{run}/concentration.nc",
        record=RESULTS + "/drum/segregation/{run}/concentration.yaml",
    params:
        diffusivity=lambda w: DRUM_RUNS[w.run]["diffusivity"],
        percolation_length=lambda w: DRUM_RUNS[w.run]["percolation_length"],
        initial_fines=DRUM["segregation"]["initial_fines"],
        t_end=lambda w: gconfig.run_settings(DRUM, DRUM_RUNS[w.run])["t_end"],
        output_times=lambda w: gconfig.run_settings(DRUM, DRUM_RUNS[w.run])["output_times"],
        scheme=DRUM["ads"]["scheme"],
        dt=DRUM["ads"]["dt"],
        steady_tol=lambda w: gconfig.run_settings(DRUM, DRUM_RUNS[w.run])["steady_tol"],
        steady_solver=lambda w: gconfig.run_settings(DRUM, DRUM_RUNS[w.run])["steady_solver"],
        code=script_code("solve_segregation.py"),
    log:
        RESULTS + "/drum/logs/solve_segregation/{run}.log",
    benchmark:
        RESULTS + "/drum/benchmarks/solve_segregation/{run}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=60,
    script:
        "../scripts/solve_segregation.py"


rule tabulate_drum_runs:
    message:
        "Summary table of the drum runs"
    input:
        concentration=concentration(DRUM_RUNS),
    output:
        table=report(RESULTS + "/tables/drum_runs.csv", caption="../report/drum_runs.rst", category="Drum"),
        record=RESULTS + "/tables/drum_runs.yaml",
    params:
        runs={r: {k: v for k, v in DRUM_RUNS[r].items() if k != "roles"} for r in DRUM_RUNS},
        radius=DRUM["geometry"]["radius"],
        code=script_code("tabulate_drum_runs.py"),
    log:
        RESULTS + "/drum/logs/tabulate_drum_runs.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/tabulate_drum_runs.py"
