# Shared definitions: the roles of the paper's studies, the run tables built from the
# configuration, wildcard constraints, the code hash of each rule's script and the list of final
# targets. The logic itself is in granseg.config, granseg.scenes, granseg.provenance and
# granseg.plan (the run tables, inputs and targets the rules read). No rule
# names a scene: the paper's studies read the roles of config `paper:`.
import functools
import re
from pathlib import Path

from granseg import config as gconfig
from granseg import drum_ensemble as gens
from granseg import hopper_variants
from granseg import provenance
from granseg import scenes as gscenes
from granseg.plan import fem as pfem
from granseg.plan import files as pfiles

gconfig.check_consistency(config)
gscenes.check(config)

# Root of every output; config/test.yaml moves its small runs out of the way of the full ones.
RESULTS = config["results_dir"].rstrip("/")

PAPER = config["paper"]
DRUM_SCENE = PAPER["drum_scene"]  # the paper's drum (Figs. 4-7, sweeps, grid study, Table 1)
DRUM = config["scenes"][DRUM_SCENE]
# ADS runs of every drum scene by label: the paper drum's whole table, the baseline of the others
SCENE_RUNS = {s: gscenes.runs_of_drum(config, s, studies=s == DRUM_SCENE)
              for s, v in config["scenes"].items() if v["kind"] == "drum"}
DRUM_RUNS = SCENE_RUNS[DRUM_SCENE]
# the Fig. 6 ensemble's members (granseg.drum_ensemble) and its baseline on the members' grid
for _label, _run in gens.member_runs(DRUM).items():
    DRUM_RUNS.setdefault(_label, {**_run, "roles": []})["roles"] += _run["roles"]
DRUM_RUN_LABELS = sorted({r for runs in SCENE_RUNS.values() for r in runs})
BASELINE = gconfig.runs_with_role(DRUM_RUNS, "baseline")[0]
SWEEP_D = gconfig.runs_with_role(DRUM_RUNS, "sweep_D")
SWEEP_S = gconfig.runs_with_role(DRUM_RUNS, "sweep_S")
GRID_RUNS = gconfig.runs_with_role(DRUM_RUNS, "grid")
GRID_FACTORS = [DRUM_RUNS[r]["grid_factor"] for r in GRID_RUNS]
SNAPSHOT_RUN = gconfig.runs_with_role(DRUM_RUNS, "snapshots")[0]
ENSEMBLE_RUNS = gconfig.runs_with_role(DRUM_RUNS, "ensemble")
ENSEMBLE_CENTRAL = gconfig.runs_with_role(DRUM_RUNS, "ensemble_central")
# the runs of the drum run table (the ensemble's members are tabulated on their own)
TABLE_RUNS = [r for r, v in DRUM_RUNS.items() if set(v["roles"]) - {"ensemble", "ensemble_central"}]
# every scaled ADS grid some drum run reads a flow field on (grid study, Fig. 5 run)
SCALED_GRIDS = sorted({gconfig.grid_label(r["grid_factor"]) for r in DRUM_RUNS.values()
                       if r["grid_factor"] != 1.0})
FIGURE_FORMATS = pfiles.FIGURE_FORMATS


def _alternatives(values):
    """A regex matching exactly the given strings (one that never matches when there are none)."""
    return "|".join(re.escape(v) for v in values) or "(?!)"


def scenes_with_flow_source(source):
    return pfem.scenes_with_flow_source(config, source)


@functools.cache
def script_code(script):
    """Hash of the code a job runs: workflow/scripts/``script`` and every granseg module it
    imports, transitively (granseg.provenance.code_hash, docstrings and comments left out).

    Every rule with a script passes the hash of its script as its ``code`` param, so
    Snakemake's params rerun trigger reruns the job after a change to the code it runs, and
    only then. Computed once per script per Snakemake run.
    """
    return provenance.code_hash(Path(workflow.basedir, "workflow", "scripts", script))


def drum_flow(scene, run):
    """Flow-field file an ADS run of a drum reads: the main grid, or a scaled grid of the grid
    study."""
    f = SCENE_RUNS[scene][run]["grid_factor"]
    if f == 1.0:
        return f"{RESULTS}/{scene}/flow/fields.nc"
    return f"{RESULTS}/{scene}/convergence/{gconfig.grid_label(f)}/fields.nc"


def concentration(runs, scene=DRUM_SCENE):
    """Concentration files of the given runs of a drum (default the paper's)."""
    return [f"{RESULTS}/{scene}/segregation/{r}/concentration.nc" for r in runs]


def reference_file(path):
    return pfiles.reference_file(path)


def figure(name):
    return pfiles.figure(RESULTS, name)


def headline_inputs():
    """The summary files of this run's targets that granseg.headline reads."""
    targets = set(all_targets())
    ends = ("/flow/summary.json", "/tables/table1.csv", "/verification/ads.csv",
            "/tables/work_precision_ads_ratio.csv")
    out = {f for f in targets if f.endswith(ends)}
    if DRUM_SCENE in fem_scenes("drum"):
        out.add(f"{RESULTS}/{DRUM_SCENE}/flow/summary.json")
    out.update(f"{RESULTS}/{s}/flow/beverloo.json" for s in beverloo_scenes())
    if RESULTS + "/tables/calibration.csv" in targets:
        out.add(f"{RESULTS}/{CAL_SCENE}/calibration/calibration.json")
    if RESULTS + "/tables/calibration_coverage.csv" in targets:
        out.add(RESULTS + "/tables/calibration_coverage.json")
    if RESULTS + "/figures/fig10.png" in targets:
        out.add(RESULTS + "/figures/fig10_measures.json")
    return sorted(out)


def all_targets():
    """Everything `rule all` builds. Hopper scenes join once their FEM flow rules exist."""
    return (
        figure("fig05")
        + figure("fig06")
        + figure("fig07")
        + figure("verification_ads")
        + [RESULTS + "/verification/ads.csv", RESULTS + "/tables/ads_grid_study.csv"]
        + [RESULTS + "/tables/drum_runs.csv"]
        + ([RESULTS + "/tables/drum_ensemble_band.csv"] if ENSEMBLE_RUNS else [])
        + fem_targets()
        + studies_targets()
        + hopper_targets()
        + scene_report_targets()
    )
