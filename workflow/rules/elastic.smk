# Issue 3: do the paper's elastic constants (E, nu) and dilation angle (psi) change the FEM
# velocity field? check_elastic_constants restores the drum's converged FEM state from
# solve_flow's native.vtu + summary.json (no new drum solve), re-solves it on the same mesh and
# free surface with the volume source div u = sin(psi) gamma_dot - u . grad(p) / K
# (granseg.fem.elastic), runs the 1-D elasto-viscoplastic flowing layer against the rigid one
# (granseg.fem.evp_layer), and writes results/<paper drum>/flow/elastic_check.json; plot_elastic_check
# draws it as a report figure.

# elastic_targets() (in fem_common.smk) adds both outputs to `rule all`.


rule check_elastic_constants:
    message:
        "Drum: effect of E, nu and the dilation angle on the FEM velocity field"
    input:
        native=f"{RESULTS}/{DRUM_SCENE}/flow/native.vtu",
        summary=f"{RESULTS}/{DRUM_SCENE}/flow/summary.json",
    output:
        check=report(
            f"{RESULTS}/{DRUM_SCENE}/flow/elastic_check.json",
            caption="../report/elastic_check_json.rst",
            category="FEM flow",
        ),
        record=f"{RESULTS}/{DRUM_SCENE}/flow/elastic_check.yaml",
    params:
        material={k: DRUM["material"][k]
                  for k in ("youngs_modulus", "poisson_ratio", "dilation_angle")},
        settings=DRUM.get("elastic_check"),
        code=script_code("check_elastic_constants.py"),
    log:
        f"{RESULTS}/{DRUM_SCENE}/logs/check_elastic_constants.log",
    benchmark:
        f"{RESULTS}/{DRUM_SCENE}/benchmarks/check_elastic_constants.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    script:
        "../scripts/check_elastic_constants.py"


rule plot_elastic_check:
    message:
        "Figure of the elastic-constants and dilatancy check"
    input:
        check=f"{RESULTS}/{DRUM_SCENE}/flow/elastic_check.json",
    output:
        png=report(RESULTS + "/figures/elastic_check.png", caption="../report/elastic_check.rst",
                   category="FEM flow"),
        pdf=RESULTS + "/figures/elastic_check.pdf",
        record=RESULTS + "/figures/elastic_check.yaml",
    params:
        dpi=config["figures"]["dpi"],
        code=script_code("plot_elastic_check.py"),
    log:
        RESULTS + "/figures/logs/plot_elastic_check.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_elastic_check.py"
