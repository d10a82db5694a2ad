"""The plan of the one-page scene reports (workflow/rules/report.smk): which scenes have a page,
the files a page reads and its params. A page shows the scene's FEM flow summary and export and
its ADS run at the configured (or calibrated) S and D: the drum's baseline run, the hopper's
report run (:func:`granseg.scenes.hopper_run`). Scenes whose flow is not the FEM solution (a
``lens`` drum) have no page."""

from granseg import config as gconfig
from granseg import scenes as gscenes
from granseg.plan import hopper as phopper
from granseg.plan.files import FIGURE_FORMATS, lookup


def scenes(config: dict) -> list[str]:
    """The scenes with a page: those whose flow is the FEM solution (config order)."""
    return [s for s, v in lookup(config, "scenes").items() if v["flow"]["source"] == "fem"]


def targets(config: dict, results: str, selected: bool = False) -> list[str]:
    """The pages of every FEM scene, or (``selected``) of those of config ``report_scenes``
    (null: every FEM scene)."""
    names = scenes(config)
    if selected and config.get("report_scenes") is not None:
        names = config["report_scenes"]
    return [f"{results}/{s}/report.{ext}" for s in names for ext in FIGURE_FORMATS]


def baseline(runs: dict) -> str:
    """The baseline run of a drum's run table ``runs``."""
    return gconfig.runs_with_role(runs, "baseline")[0]


def inputs(config: dict, results: str, scene: str, runs: dict | None = None) -> dict[str, str]:
    """Files of the page of ``scene``: flow summary, export, ADS result (and hopper samples);
    ``runs`` is a drum's run table (unused for a hopper)."""
    s = lookup(config, f"scenes.{scene}")
    out = {"summary": f"{results}/{scene}/flow/summary.json",
           "flow": f"{results}/{scene}/flow/fields.nc"}
    if s["kind"] == "hopper":
        samples = phopper.report_samples(config, results, scene)
        return {**out, "samples": samples,
                "concentration": samples.replace("samples.csv", "concentration.nc")}
    return {**out,
            "concentration": f"{results}/{scene}/segregation/{baseline(runs)}/concentration.nc"}


def benchmarks(config: dict, results: str, scene: str, runs: dict | None = None) -> dict:
    """Benchmark files of the jobs behind a page (their wall times are on it)."""
    s = lookup(config, f"scenes.{scene}")
    b = f"{results}/{scene}/benchmarks"
    if s["kind"] == "hopper":
        run = gscenes.hopper_run(config, scene)
        ads = (f"predict_hopper_segregation/c{run['c0']:g}" if run["S"] == "calibrated" else
               "solve_hopper_segregation/" + phopper.run_label(run["S"], run["c0"],
                                                               run["geometry"]))
        jobs = {"FEM mesh": "generate_hopper_mesh", "FEM discharge": "solve_hopper_flow",
                "export": "export_hopper_fields", "ADS run": ads}
    else:
        jobs = {"FEM mesh": "generate_mesh", "FEM flow": "solve_flow",
                "export": "export_fields", "ADS run": f"solve_segregation/{baseline(runs)}"}
    return {k: f"{b}/{v}.tsv" for k, v in jobs.items()}


def page(config: dict, results: str, scene: str, runs: dict | None = None) -> dict:
    """The ``page`` param of the page of ``scene``: what granseg.plotting.scene_report shows."""
    s = lookup(config, f"scenes.{scene}")
    out = {"kind": s["kind"], "name": scene, "geometry": s["geometry"],
           "parameters": gscenes.report_parameters(config, scene),
           "benchmarks": benchmarks(config, results, scene, runs)}
    if s["kind"] == "hopper":
        return {**out, "cylinder_height": gscenes.cylinder_height(s["geometry"]),
                "density": s["material"]["density"], "gravity": s["gravity"],
                "particle_diameter": s["particles"]["d_large"]}
    return {**out, "rotation_rate": s["rotation_rate"]}
