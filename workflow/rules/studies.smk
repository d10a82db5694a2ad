# Work-precision studies (error against run time of the ADS schemes and the FEM drum levels) and
# the stability map (stiff and extreme cases, each row one run). Logic in granseg.studies.
STUDIES = config["studies"]


def studies_targets():
    """Final targets of the studies: tables and figures."""
    return (
        [
            RESULTS + "/tables/work_precision_ads.csv",
            RESULTS + "/tables/work_precision_ads_ratio.csv",
            RESULTS + "/tables/work_precision_fem.csv",
            RESULTS + "/tables/stability_map.csv",
        ]
        + figure("work_precision")
        + figure("stability_map")
    )


rule run_ads_work_precision_study:
    message:
        "ADS work-precision study (exact solutions and the lens drum)"
    input:
        # its exact-solution runs that the verification made, with their times
        verification=RESULTS + "/verification/ads.csv",
    output:
        table=report(
            RESULTS + "/tables/work_precision_ads.csv",
            caption="../report/work_precision_ads.rst",
            category="Studies",
        ),
        ratio=report(
            RESULTS + "/tables/work_precision_ads_ratio.csv",
            caption="../report/work_precision_ratio.rst",
            category="Studies",
        ),
        record=RESULTS + "/tables/work_precision_ads.yaml",
    params:
        exact_grids=STUDIES["work_precision"]["ads_exact_grids"],
        drum_grids=STUDIES["work_precision"]["ads_drum_grids"],
        drum_reference_grid=STUDIES["work_precision"]["ads_drum_reference_grid"],
        drum_t_end=STUDIES["work_precision"]["ads_drum_t_end"],
        drum_timing_processes=STUDIES["work_precision"]["ads_drum_timing_processes"],
        include_numpy=STUDIES["work_precision"]["include_numpy_backend"],
        radius=DRUM["geometry"]["radius"],
        delta0=DRUM["flow"]["lens"]["delta0"],
        omega=DRUM["rotation_rate"],
        diffusivity=DRUM["segregation"]["diffusivity"],
        percolation_length=DRUM["segregation"]["percolation_length"],
        initial_fines=DRUM["segregation"]["initial_fines"],
        code=script_code("run_ads_work_precision_study.py"),
    log:
        RESULTS + "/studies/logs/run_ads_work_precision_study.log",
    benchmark:
        RESULTS + "/studies/benchmarks/run_ads_work_precision_study.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    script:
        "../scripts/run_ads_work_precision_study.py"


rule run_fem_work_precision_study:
    message:
        "FEM work-precision study (drum mesh levels, ADS profile on each export)"
    output:
        table=report(
            RESULTS + "/tables/work_precision_fem.csv",
            caption="../report/work_precision_fem.rst",
            category="Studies",
        ),
        record=RESULTS + "/tables/work_precision_fem.yaml",
    params:
        scene={k: v for k, v in DRUM.items() if k != "kind"},  # kind picks rules, no input
        sizes=STUDIES["work_precision"]["fem_sizes"],
        kinematic_tol=STUDIES["work_precision"]["fem_kinematic_tol"],
        grid_spacing=STUDIES["work_precision"]["fem_grid_spacing"],
        steady_tol=STUDIES["work_precision"]["ads_steady_tol"],
        code=script_code("run_fem_work_precision_study.py"),
    log:
        RESULTS + "/studies/logs/run_fem_work_precision_study.log",
    benchmark:
        RESULTS + "/studies/benchmarks/run_fem_work_precision_study.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    script:
        "../scripts/run_fem_work_precision_study.py"


rule run_stability_map_part:
    message:
        "Stability map, {wildcards.part} cases"
    output:
        table=RESULTS + "/studies/stability_{part}.csv",
        record=RESULTS + "/studies/stability_{part}.yaml",
    params:
        part=lambda w: w.part,
        options=lambda w: STUDIES["stability"][w.part],
        code=script_code("run_stability_map_part.py"),
    wildcard_constraints:
        part="ads|fem",
    log:
        RESULTS + "/studies/logs/run_stability_map_{part}.log",
    benchmark:
        RESULTS + "/studies/benchmarks/run_stability_map_{part}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    script:
        "../scripts/run_stability_map_part.py"


rule tabulate_stability_map:
    message:
        "Stability map table"
    input:
        parts=expand(RESULTS + "/studies/stability_{part}.csv", part=["ads", "fem"]),
    output:
        table=report(
            RESULTS + "/tables/stability_map.csv",
            caption="../report/stability_map.rst",
            category="Studies",
        ),
        record=RESULTS + "/tables/stability_map.yaml",
    params:
        code=script_code("run_stability_map.py"),
    log:
        RESULTS + "/studies/logs/tabulate_stability_map.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/run_stability_map.py"


rule plot_work_precision_study:
    message:
        "Work-precision figure"
    input:
        ads=RESULTS + "/tables/work_precision_ads.csv",
        fem=RESULTS + "/tables/work_precision_fem.csv",
    output:
        png=report(
            RESULTS + "/figures/work_precision.png",
            caption="../report/work_precision.rst",
            category="Studies",
        ),
        pdf=RESULTS + "/figures/work_precision.pdf",
        record=RESULTS + "/figures/work_precision.yaml",
    params:
        dpi=config["figures"]["dpi"],
        code=script_code("plot_work_precision_study.py"),
    log:
        RESULTS + "/figures/logs/plot_work_precision_study.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_work_precision_study.py"


rule plot_stability_map:
    message:
        "Stability-map figure"
    input:
        table=RESULTS + "/tables/stability_map.csv",
    output:
        png=report(
            RESULTS + "/figures/stability_map.png",
            caption="../report/stability_map_figure.rst",
            category="Studies",
        ),
        pdf=RESULTS + "/figures/stability_map.pdf",
        record=RESULTS + "/figures/stability_map.yaml",
    params:
        dpi=config["figures"]["dpi"],
        code=script_code("plot_stability_map.py"),
    log:
        RESULTS + "/figures/logs/plot_stability_map.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_stability_map.py"
