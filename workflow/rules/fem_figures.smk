# FEM report items: Fig. 4 (drum surface velocity, FEM vs the lens model), Table 1 (FEM mesh
# studies: rows per scene in results/<scene>/flow/mesh_study.csv, joined in
# results/tables/table1.csv, also rendered as a figure) and the drum run's summary.json
# rendered as a table figure. Table 1's solves are separate from the flow run that feeds the ADS.


rule tabulate_table_01:
    message:
        "Table 1: FEM mesh studies of all scenes"
    input:
        rows=expand(RESULTS + "/{scene}/flow/mesh_study.csv", scene=table1_scenes()),
    output:
        table=RESULTS + "/tables/table1.csv",
        record=RESULTS + "/tables/table1.yaml",
    params:
        code=script_code("tabulate_table_01.py"),
    log:
        RESULTS + "/figures/logs/tabulate_table_01.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/tabulate_table_01.py"


rule tabulate_hopper_mesh_study:
    message:
        "Table 1 rows of {wildcards.scene}: FEM mesh study of the open-outlet flow"
    output:
        table=RESULTS + "/{scene}/flow/mesh_study.csv",
        record=RESULTS + "/{scene}/flow/mesh_study.yaml",
    params:
        hopper=lambda w: hopper_config(w.scene),
        mesh_levels=lambda w: config["scenes"][w.scene]["flow"]["fem"]["mesh_levels"],
        code=script_code("tabulate_hopper_mesh_study.py"),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("hopper")),
    log:
        RESULTS + "/{scene}/logs/tabulate_hopper_mesh_study.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/tabulate_hopper_mesh_study.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/tabulate_hopper_mesh_study.py"


rule tabulate_fem_mesh_study:
    message:
        "Table 1 rows of {wildcards.scene}: FEM mesh study"
    input:
        viscosity_min=lambda w: drum_eta_input(w.scene),
    output:
        table=RESULTS + "/{scene}/flow/mesh_study.csv",
        record=RESULTS + "/{scene}/flow/mesh_study.yaml",
    params:
        scene=lambda w: fem_scene_inputs(w.scene),
        overrides=lambda w: {k: v for k, v in fem_overrides(w.scene).items()
                             if k != "size_surface"},
        mesh_levels=lambda w: config["scenes"][w.scene]["flow"]["fem"]["mesh_levels"],
        points=lambda w: config["scenes"][w.scene]["flow"]["fem"].get("table1_points", 10),
        code=script_code("tabulate_fem_mesh_study.py"),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("drum")),
    log:
        RESULTS + "/{scene}/logs/tabulate_fem_mesh_study.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/tabulate_fem_mesh_study.tsv"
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
        table=RESULTS + "/tables/table1.csv",
    output:
        png=report(RESULTS + "/figures/table1.png", caption="../report/table1.rst",
                   category="FEM flow"),
        pdf=RESULTS + "/figures/table1.pdf",
        record=RESULTS + "/figures/table1.yaml",
    params:
        kind="table1",
        title="Table 1: FEM mesh study (velocity difference to the next finer level)",
        dpi=config["figures"]["dpi"],
        code=script_code("plot_fem_tables.py"),
    log:
        RESULTS + "/figures/logs/plot_table_01.log",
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
        table=f"{RESULTS}/{DRUM_SCENE}/flow/summary.json",
    output:
        png=report(RESULTS + "/figures/fem_drum_summary.png",
                   caption="../report/fem_drum_summary.rst", category="FEM flow"),
        pdf=RESULTS + "/figures/fem_drum_summary.pdf",
        record=RESULTS + "/figures/fem_drum_summary.yaml",
    params:
        kind="summary",
        title=f"FEM drum flow (results/{DRUM_SCENE}/flow/summary.json)",
        dpi=config["figures"]["dpi"],
        code=script_code("plot_fem_tables.py"),
    log:
        RESULTS + "/figures/logs/plot_flow_summary.log",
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
        profile=f"{RESULTS}/{DRUM_SCENE}/flow/surface_velocity.csv",
        summary=f"{RESULTS}/{DRUM_SCENE}/flow/summary.json",
    output:
        png=report(RESULTS + "/figures/fig04.png", caption="../report/fig04.rst", category="Drum"),
        pdf=RESULTS + "/figures/fig04.pdf",
        record=RESULTS + "/figures/fig04.yaml",
    params:
        dpi=config["figures"]["dpi"],
        code=script_code("plot_figure_04.py"),
    log:
        RESULTS + "/figures/logs/plot_figure_04.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_figure_04.py"


rule run_beverloo_study:
    message:
        "Beverloo study of {wildcards.scene}: discharge rate against outlet diameter"
    output:
        study=RESULTS + "/{scene}/flow/beverloo.json",
    params:
        hopper=lambda w: hopper_config(w.scene),
        study=lambda w: config["scenes"][w.scene]["flow"]["fem"]["beverloo"],
        particle_diameter=lambda w: config["scenes"][w.scene]["particles"]["d_large"],
        code=script_code("run_beverloo_study.py"),
    wildcard_constraints:
        scene=_alternatives(fem_scenes("hopper")),
    log:
        RESULTS + "/{scene}/logs/run_beverloo_study.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/run_beverloo_study.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/run_beverloo_study.py"


rule plot_beverloo:
    message:
        "Discharge rate against outlet diameter (FEM) with Beverloo's correlation"
    input:
        studies=expand(RESULTS + "/{scene}/flow/beverloo.json", scene=beverloo_scenes()),
    output:
        png=report(RESULTS + "/figures/beverloo.png", caption="../report/beverloo.rst",
                   category="FEM flow"),
        pdf=RESULTS + "/figures/beverloo.pdf",
        ratios=RESULTS + "/tables/discharge_rate_ratio.json",
        record=RESULTS + "/figures/beverloo.yaml",
    params:
        dpi=config["figures"]["dpi"],
        code=script_code("plot_beverloo.py"),
    log:
        RESULTS + "/figures/logs/plot_beverloo.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_beverloo.py"
