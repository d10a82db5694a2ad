# One-page report per scene: results/<scene>/report.png and .pdf (granseg.plotting.scene_report)
# from the scene's FEM flow summary and export and its ADS run at the configured (or calibrated)
# S and D: the drum's baseline run (SCENE_RUNS), the hopper's report run
# (granseg.scenes.hopper_run). `snakemake -c2 scene_reports` builds the pages of the scenes
# of config `report_scenes` (null: every configured scene) and only the jobs they need; `all`
# builds every page. Scenes whose flow is not the FEM solution (a `lens` drum) have no page.

REPORT_SCENES = fem_scenes()


def scene_report_targets(selected=False):
    """The report pages of every FEM scene, or (``selected``) of those of `report_scenes`."""
    names = REPORT_SCENES
    if selected and config.get("report_scenes") is not None:
        names = config["report_scenes"]
    return [f"{RESULTS}/{s}/report.{ext}" for s in names for ext in FIGURE_FORMATS]


def _baseline(scene):
    return gconfig.runs_with_role(SCENE_RUNS[scene], "baseline")[0]


def _report_inputs(w):
    """Files of the page of ``w.scene``: flow summary, export, ADS result (and hopper samples)."""
    s = config["scenes"][w.scene]
    out = {"summary": f"{RESULTS}/{w.scene}/flow/summary.json",
           "flow": f"{RESULTS}/{w.scene}/flow/fields.nc"}
    if s["kind"] == "hopper":
        samples = hopper_report_samples(w.scene)
        return {**out, "samples": samples,
                "concentration": samples.replace("samples.csv", "concentration.nc")}
    return {**out, "concentration": concentration([_baseline(w.scene)], w.scene)[0]}


def _report_benchmarks(scene):
    """Benchmark files of the jobs behind a page (their wall times are on it)."""
    s = config["scenes"][scene]
    b = f"{RESULTS}/{scene}/benchmarks"
    if s["kind"] == "hopper":
        run = gscenes.hopper_run(config, scene)
        ads = (f"predict_hopper_segregation/c{run['c0']:g}" if run["S"] == "calibrated" else
               "solve_hopper_segregation/" + hopper_run_label(run["S"], run["c0"], run["geometry"]))
        jobs = {"FEM mesh": "generate_hopper_mesh", "FEM discharge": "solve_hopper_flow",
                "export": "export_hopper_fields", "ADS run": ads}
    else:
        jobs = {"FEM mesh": "generate_mesh", "FEM flow": "solve_flow",
                "export": "export_fields", "ADS run": f"solve_segregation/{_baseline(scene)}"}
    return {k: f"{b}/{v}.tsv" for k, v in jobs.items()}


def _report_params(scene):
    s = config["scenes"][scene]
    out = {"kind": s["kind"], "name": scene, "geometry": s["geometry"],
           "parameters": gscenes.report_parameters(config, scene),
           "benchmarks": _report_benchmarks(scene)}
    if s["kind"] == "hopper":
        return {**out, "cylinder_height": gscenes.cylinder_height(s["geometry"]),
                "density": s["material"]["density"], "gravity": s["gravity"],
                "particle_diameter": s["particles"]["d_large"]}
    return {**out, "rotation_rate": s["rotation_rate"]}


rule plot_scene_report:
    message:
        "One-page report of scene {wildcards.scene}"
    input:
        unpack(_report_inputs),
    output:
        png=report(RESULTS + "/{scene}/report.png", caption="../report/scene_report.rst",
                   category="Scenes", subcategory="{scene}"),
        pdf=RESULTS + "/{scene}/report.pdf",
        record=RESULTS + "/{scene}/report.yaml",
    params:
        page=lambda w: _report_params(w.scene),
        dpi=config["figures"]["dpi"],
        code=script_code("plot_scene_report.py"),
    wildcard_constraints:
        scene=_alternatives(REPORT_SCENES),
    log:
        RESULTS + "/{scene}/logs/plot_scene_report.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    script:
        "../scripts/plot_scene_report.py"
