# FEM report items: Fig. 4 (drum surface velocity, FEM vs the lens model), Table 1 (FEM mesh
# study, results/tables/table1.csv, also rendered as a figure) and the drum run's summary.json
# rendered as a table figure. Table 1's solves are separate from the flow run that feeds the ADS.


def fem_targets():
    """Final targets of the FEM part: empty while the drum's flow source is not fem."""
    if "drum" not in fem_scenes():
        return []
    return (figure("fig04") + figure("table1") + figure("fem_drum_summary")
            + ["results/tables/table1.csv", "results/drum/flow/fields.nc"])


rule tabulate_fem_mesh_study:
    message:
        "Table 1: FEM mesh study of the drum"
    input:
        code=package_code(*FEM_DRUM_CODE),
    output:
        table="results/tables/table1.csv",
        record="results/tables/table1.yaml",
    params:
        scene=fem_scene_inputs("drum"),
        overrides={k: v for k, v in fem_overrides("drum").items() if k != "size_surface"},
        mesh_levels=DRUM["flow"]["fem"]["mesh_levels"],
        points=DRUM["flow"]["fem"].get("table1_points", 10),
    log:
        "results/drum/logs/tabulate_fem_mesh_study.log",
    benchmark:
        "results/drum/benchmarks/tabulate_fem_mesh_study.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/tabulate_fem_mesh_study.py"


rule plot_table_01:
    message:
        "Table 1 rendered as a figure"
    input:
        table="results/tables/table1.csv",
        code=package_code("plotting/fem.py"),
    output:
        png=report("results/figures/table1.png", caption="../report/table1.rst",
                   category="FEM flow"),
        pdf="results/figures/table1.pdf",
        record="results/figures/table1.yaml",
    params:
        kind="table1",
        title="Table 1: FEM mesh study (surface velocity at 10 stations vs next finer level)",
        dpi=config["figures"]["dpi"],
    log:
        "results/figures/logs/plot_table_01.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_fem_tables.py"


rule plot_flow_summary:
    message:
        "Summary of the FEM drum flow rendered as a figure"
    input:
        table="results/drum/flow/summary.json",
        code=package_code("plotting/fem.py"),
    output:
        png=report("results/figures/fem_drum_summary.png",
                   caption="../report/fem_drum_summary.rst", category="FEM flow"),
        pdf="results/figures/fem_drum_summary.pdf",
        record="results/figures/fem_drum_summary.yaml",
    params:
        kind="summary",
        title="FEM drum flow (results/drum/flow/summary.json)",
        dpi=config["figures"]["dpi"],
    log:
        "results/figures/logs/plot_flow_summary.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_fem_tables.py"


rule plot_figure_04:
    message:
        "Fig. 4: drum surface velocity, FEM vs lens model"
    input:
        profile="results/drum/flow/surface_velocity.csv",
        code=package_code("plotting/fem.py"),
    output:
        png=report("results/figures/fig04.png", caption="../report/fig04.rst", category="Drum"),
        pdf="results/figures/fig04.pdf",
        record="results/figures/fig04.yaml",
    params:
        eta_min=DRUM["flow"]["fem"]["viscosity_min"],
        dpi=config["figures"]["dpi"],
    log:
        "results/figures/logs/plot_figure_04.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_figure_04.py"
