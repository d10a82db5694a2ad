# Calibration of the percolation length S (paper Figs. 8-9): the sweep runs of the calibration
# hopper (hopper.smk) against the configured reference curve (a measured CSV under
# config/reference/, or the pipeline's synthetic twin), error = mean |x_i/x_f - reference|.
# With the synthetic twin the job fails unless the optimum lies within one sweep step of the
# twin's S. The posterior over S (granseg.uncertainty): Gaussian likelihood of the reference's
# noise and the model's discrepancy, the prior of hopper_segregation.posterior. Needs hopper.smk (included before this file).


rule calibrate_percolation_length:
    message:
        "Calibration of S on {CAL_SCENE} against the configured reference"
    input:
        samples=lambda w: hopper_samples(CAL_SCENE, _sweep_labels()),
        reference=hopper_reference(CAL_SCENE),
        twin_clean=hopper_twin_clean(CAL_SCENE),
    output:
        calibration=f"{RESULTS}/{CAL_SCENE}/calibration/calibration.json",
        table=report(RESULTS + "/tables/calibration.csv", caption="../report/calibration.rst",
                     category="Hopper"),
        record=RESULTS + "/tables/calibration.yaml",
    params:
        percolation_lengths=lambda w: [HOPPER_RUNS[CAL_SCENE][r]["S"] for r in _sweep_labels()],
        twin_S=HSEG["twin"]["percolation_length"],
        twin_noise=HSEG["twin"]["noise"],
        posterior=HSEG["posterior"],
        code=script_code("calibrate_percolation_length.py"),
    log:
        f"{RESULTS}/{CAL_SCENE}/logs/calibrate_percolation_length.log",
    priority: 10  # the hopper chain to the calibration is the critical path
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/calibrate_percolation_length.py"


rule plot_figure_09:
    message:
        "Fig. 9: calibration error vs S"
    input:
        calibration=f"{RESULTS}/{CAL_SCENE}/calibration/calibration.json",
    output:
        png=report(RESULTS + "/figures/fig09.png", caption="../report/fig09.rst", category="Hopper"),
        pdf=RESULTS + "/figures/fig09.pdf",
        record=RESULTS + "/figures/fig09.yaml",
    params:
        dpi=config["figures"]["dpi"],
        code=script_code("plot_figure_09.py"),
    log:
        RESULTS + "/logs/plot_figure_09.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_figure_09.py"


rule run_calibration_coverage:
    message:
        "Coverage of the S posterior's credible interval over synthetic twins of {CAL_SCENE}"
    input:
        flow=f"{RESULTS}/{CAL_SCENE}/flow/fields.nc",
    output:
        table=report(RESULTS + "/tables/calibration_coverage.csv",
                     caption="../report/calibration_coverage.rst", category="Hopper"),
        summary=RESULTS + "/tables/calibration_coverage.json",
        record=RESULTS + "/tables/calibration_coverage.yaml",
    params:
        coverage=HSEG["coverage"],
        posterior=HSEG["posterior"],
        sweep=lambda w: sorted(config["scenes"][CAL_SCENE]["calibration"]["percolation_length"]),
        discrepancy_S=HSEG["twin"]["percolation_length"],
        diffusivity=config["scenes"][CAL_SCENE]["segregation"]["diffusivity"],
        initial_fines=HSEG["calibration_fines"],
        noise=HSEG["twin"]["noise"],
        sample_fraction=HSEG["sample_fraction"],
        geometry=HSEG["geometry"],
        output_every=HSEG["output_every"],
        scheme=HSEG["scheme"],
        code=script_code("run_calibration_coverage.py"),
    log:
        f"{RESULTS}/{CAL_SCENE}/logs/run_calibration_coverage.log",
    benchmark:
        f"{RESULTS}/{CAL_SCENE}/benchmarks/run_calibration_coverage.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/run_calibration_coverage.py"
