# ADS solves of a drum in its flow field: results/<drum>/segregation/<run>/concentration.nc,
# one per run of the scene's run table (SCENE_RUNS: for the paper drum the baseline, Fig. 7
# sweeps, grid study and the time-stepped Fig. 5 run; for another drum its baseline only). A
# run's label encodes D (mm2/s) and S (mm), so a new sweep value is a new run and earlier runs
# stay cached. Steady runs use ads.steady_solver (implicit by default); the Fig. 5 run marches
# in time.


def _drum(w):
    return config["scenes"][w.scene]


def _drum_settings(w):
    """Time integration of run ``w.run`` of drum ``w.scene`` (granseg.config.run_settings)."""
    return gconfig.run_settings(_drum(w), SCENE_RUNS[w.scene][w.run])


rule solve_segregation:
    message:
        "ADS run {wildcards.run} of {wildcards.scene}"
    input:
        flow=lambda w: drum_flow(w.scene, w.run),
    output:
        concentration=RESULTS + "/{scene}/segregation/{run}/concentration.nc",
        record=RESULTS + "/{scene}/segregation/{run}/concentration.yaml",
    params:
        diffusivity=lambda w: SCENE_RUNS[w.scene][w.run]["diffusivity"],
        percolation_length=lambda w: SCENE_RUNS[w.scene][w.run]["percolation_length"],
        initial_fines=lambda w: _drum(w)["segregation"]["initial_fines"],
        t_end=lambda w: _drum_settings(w)["t_end"],
        output_times=lambda w: _drum_settings(w)["output_times"],
        scheme=lambda w: _drum(w)["ads"]["scheme"],
        dt=lambda w: _drum(w)["ads"]["dt"],
        steady_tol=lambda w: _drum_settings(w)["steady_tol"],
        steady_solver=lambda w: _drum_settings(w)["steady_solver"],
        code=script_code("solve_segregation.py"),
    wildcard_constraints:
        scene=_alternatives(SCENE_RUNS),
    log:
        RESULTS + "/{scene}/logs/solve_segregation/{run}.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/solve_segregation/{run}.tsv"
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
        concentration=concentration(TABLE_RUNS),
    output:
        table=report(RESULTS + "/tables/drum_runs.csv", caption="../report/drum_runs.rst", category="Drum"),
        record=RESULTS + "/tables/drum_runs.yaml",
    params:
        runs={r: {k: v for k, v in DRUM_RUNS[r].items() if k != "roles"} for r in TABLE_RUNS},
        radius=DRUM["geometry"]["radius"],
        code=script_code("tabulate_drum_runs.py"),
    log:
        f"{RESULTS}/{DRUM_SCENE}/logs/tabulate_drum_runs.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/tabulate_drum_runs.py"


rule tabulate_drum_ensemble:
    message:
        "Band of the drum's centre-line profile over its ensemble (Fig. 6)"
    input:
        members=concentration(ENSEMBLE_RUNS),
        central=concentration(ENSEMBLE_CENTRAL),
        baseline=concentration([BASELINE]),
    output:
        table=report(RESULTS + "/tables/drum_ensemble_band.csv",
                     caption="../report/drum_ensemble_band.rst", category="Drum"),
        band=RESULTS + "/tables/drum_ensemble_band.json",
        record=RESULTS + "/tables/drum_ensemble_band.yaml",
    params:
        members={r: {k: DRUM_RUNS[r][k] for k in ("diffusivity", "percolation_length")}
                 for r in ENSEMBLE_RUNS},
        ensemble=DRUM.get("ensemble", {}),
        radius=DRUM["geometry"]["radius"],
        code=script_code("tabulate_drum_ensemble.py"),
    log:
        f"{RESULTS}/{DRUM_SCENE}/logs/tabulate_drum_ensemble.log",
    benchmark:
        f"{RESULTS}/{DRUM_SCENE}/benchmarks/tabulate_drum_ensemble.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/tabulate_drum_ensemble.py"
