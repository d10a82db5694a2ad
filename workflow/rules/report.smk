# One-page report per scene: results/<scene>/report.png and .pdf (granseg.plotting.scene_report)
# from the scene's FEM flow summary and export and its ADS run at the configured (or calibrated)
# S and D: the drum's baseline run (SCENE_RUNS), the hopper's report run
# (granseg.scenes.hopper_run). `snakemake -c2 scene_reports` builds the pages of the scenes
# of config `report_scenes` (null: every configured scene) and only the jobs they need; `all`
# builds every page. Scenes whose flow is not the FEM solution (a `lens` drum) have no page.
# The pages, their inputs and params are planned by granseg.plan.report.

from granseg.plan import report as preport

REPORT_SCENES = preport.scenes(config)


def scene_report_targets(selected=False):
    return preport.targets(config, RESULTS, selected)


def _report_inputs(w):
    return preport.inputs(config, RESULTS, w.scene, SCENE_RUNS.get(w.scene))


def _report_params(scene):
    return preport.page(config, RESULTS, scene, SCENE_RUNS.get(scene))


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
