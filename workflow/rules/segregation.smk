# ADS solves in a flow field: results/drum/segregation/<run>/concentration.nc, one per run of the
# run table (baseline, Fig. 7 sweeps, grid study). A run's label encodes D (mm2/s) and S (mm), so
# a new sweep value is a new run and earlier runs stay cached.


rule solve_segregation:
    message:
        "ADS run {wildcards.run} of the drum"
    input:
        flow=lambda w: drum_flow(w.run),
        code=package_code("ads"),
    output:
        concentration="results/drum/segregation/{run}/concentration.nc",
        record="results/drum/segregation/{run}/concentration.yaml",
    params:
        diffusivity=lambda w: DRUM_RUNS[w.run]["diffusivity"],
        percolation_length=lambda w: DRUM_RUNS[w.run]["percolation_length"],
        initial_fines=DRUM["segregation"]["initial_fines"],
        t_end=DRUM["ads"]["t_end"],
        output_times=gconfig.output_times(DRUM),
        scheme=DRUM["ads"]["scheme"],
        dt=DRUM["ads"]["dt"],
        steady_tol=DRUM["ads"]["steady_tol"],
    log:
        "results/drum/logs/solve_segregation/{run}.log",
    benchmark:
        "results/drum/benchmarks/solve_segregation/{run}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=60,
    script:
        "../scripts/solve_segregation.py"


rule tabulate_drum_runs:
    message:
        "Table 6: summary of the drum runs"
    input:
        concentration=concentration(DRUM_RUNS),
        code=package_code("plotting/profiles.py"),
    output:
        table=report("results/tables/table6.csv", caption="../report/table6.rst", category="Drum"),
        record="results/tables/table6.yaml",
    params:
        runs={r: {k: v for k, v in DRUM_RUNS[r].items() if k != "roles"} for r in DRUM_RUNS},
        radius=DRUM["geometry"]["radius"],
    log:
        "results/drum/logs/tabulate_drum_runs.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/tabulate_drum_runs.py"
