# Figures, each as results/figures/<name>.png and .pdf and a report() item with a caption in
# workflow/report. Figure numbers follow the paper.


rule plot_figure_05:
    message:
        "Fig. 5: drum concentration snapshots"
    input:
        concentration=concentration([SNAPSHOT_RUN]),
    output:
        png=report(RESULTS + "/figures/fig05.png", caption="../report/fig05.rst", category="Drum"),
        pdf=RESULTS + "/figures/fig05.pdf",
        record=RESULTS + "/figures/fig05.yaml",
    params:
        times=DRUM["figures"]["snapshot_times"],
        radius=DRUM["geometry"]["radius"],
        dpi=config["figures"]["dpi"],
        code=script_code("plot_figure_05.py"),
    log:
        RESULTS + "/figures/logs/plot_figure_05.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_figure_05.py"


rule plot_figure_06:
    message:
        "Fig. 6: steady centre-line profile of the drum"
    input:
        concentration=concentration([BASELINE]),
        reference=reference_file(DRUM["reference"].get("dem_centreline")),
        band=[RESULTS + "/tables/drum_ensemble_band.json"] if ENSEMBLE_RUNS else [],
    output:
        png=report(RESULTS + "/figures/fig06.png", caption="../report/fig06.rst", category="Drum"),
        pdf=RESULTS + "/figures/fig06.pdf",
        record=RESULTS + "/figures/fig06.yaml",
    params:
        radius=DRUM["geometry"]["radius"],
        dpi=config["figures"]["dpi"],
        code=script_code("plot_figure_06.py"),
    log:
        RESULTS + "/figures/logs/plot_figure_06.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_figure_06.py"


rule plot_figure_07:
    message:
        "Fig. 7: sweeps of D and S in the drum"
    input:
        sweep_D=concentration(SWEEP_D),
        sweep_S=concentration(SWEEP_S),
    output:
        png=report(RESULTS + "/figures/fig07.png", caption="../report/fig07.rst", category="Drum"),
        pdf=RESULTS + "/figures/fig07.pdf",
        record=RESULTS + "/figures/fig07.yaml",
    params:
        D=[DRUM_RUNS[r]["diffusivity"] for r in SWEEP_D],
        S=[DRUM_RUNS[r]["percolation_length"] for r in SWEEP_S],
        radius=DRUM["geometry"]["radius"],
        dpi=config["figures"]["dpi"],
        code=script_code("plot_figure_07.py"),
    log:
        RESULTS + "/figures/logs/plot_figure_07.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_figure_07.py"


rule plot_ads_verification:
    message:
        "ADS verification figure"
    input:
        table=RESULTS + "/verification/ads.csv",
    output:
        png=report(
            RESULTS + "/figures/verification_ads.png",
            caption="../report/verification_ads.rst",
            category="Verification",
        ),
        pdf=RESULTS + "/figures/verification_ads.pdf",
        record=RESULTS + "/figures/verification_ads.yaml",
    params:
        dpi=config["figures"]["dpi"],
        code=script_code("plot_ads_verification.py"),
    log:
        RESULTS + "/figures/logs/plot_ads_verification.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_ads_verification.py"
