"""The Snakemake workflow: planned jobs, config rejection, and what a parameter edit reruns.

Each test works in a temporary copy of the workflow (Snakefile, workflow/, config/), so results/
of the checkout is never touched. The end-to-end run of the test DAG is in .ci/run, not here; the
rerun test executes only a microscopic DAG (a 16 x 16 grid, half a second of simulated time).
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
       "NUMBA_NUM_THREADS": "1", "NUMBA_THREADING_LAYER": "workqueue"}


@pytest.fixture
def workdir(tmp_path):
    shutil.copy(ROOT / "Snakefile", tmp_path)
    for d in ("workflow", "config"):
        shutil.copytree(ROOT / d, tmp_path / d, ignore=shutil.ignore_patterns("__pycache__"))
    return tmp_path


def snakemake(workdir, *args, check=True, env=None):
    proc = subprocess.run([str(SNAKEMAKE), "--workflow-profile", "none", *args], cwd=workdir,
                          env={**ENV, **(env or {})}, capture_output=True, text=True,
                          timeout=600)
    if check and proc.returncode:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{proc.stdout}\n{proc.stderr}")
    return proc


def planned(workdir, *args, env=None) -> dict[str, int]:
    """Jobs a dry run would execute, by rule (from the 'Job stats' table)."""
    out = snakemake(workdir, "-n", *args, env=env).stdout
    if "Nothing to be done" in out:
        return {}
    table = out.split("Job stats:", 1)[1].split("total", 1)[0]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)\s*$", table, re.M)}


def write_config(workdir, name, override):
    path = workdir / "config" / name
    path.write_text(yaml.safe_dump(override))
    return f"config/{name}"


def test_dry_run_of_test_config_plans_the_whole_dag(workdir):
    jobs = planned(workdir, "--configfile", "config/test.yaml")
    # the drum flow comes from the FEM (mesh, solve, export on the main and the scaled grid);
    # five ADS runs: baseline, one sweep value each, the half grid, the time-stepped Fig. 5 run;
    # two more: the Fig. 6 ensemble's members (its central run is the half-grid run)
    fem = {"generate_mesh": 1, "solve_flow": 1, "export_fields": 1, "export_fields_on_grid": 1,
           "tabulate_fem_mesh_study": 1, "plot_table_01": 1, "plot_flow_summary": 1,
           "plot_figure_04": 1, "tabulate_table_01": 1,
           # both hoppers: mesh, discharge run, export; Table 1 rows of the 15 deg hopper
           "generate_hopper_mesh": 2, "solve_hopper_flow": 2, "export_hopper_fields": 2,
           "tabulate_hopper_mesh_study": 1,
           # issue 3: the elastic-constants check of the stored drum solve and its figure
           "check_elastic_constants": 1, "plot_elastic_check": 1}
    assert {k: v for k, v in jobs.items() if k in fem} == fem
    assert "generate_flow_field" not in jobs and "generate_flow_field_on_grid" not in jobs
    ads = {"solve_segregation": 7, "tabulate_drum_ensemble": 1, "compare_ads_grids": 1,
           "tabulate_drum_runs": 1,
           "plot_figure_05": 1, "plot_figure_06": 1, "plot_figure_07": 1, "all": 1}
    assert {k: v for k, v in jobs.items() if k in ads} == ads
    # issue 13: the order variants of the test config, the paper's model and the heap fill on
    # both hoppers, the two flux variants on the 15 deg one, the Gray-Thornton direction on
    # both; their table and figure
    order = {"run_hopper_order_variant": 8, "tabulate_hopper_order_variants": 1,
             "plot_hopper_order_variants": 1, "diagnose_hopper_flow": 1}
    assert {k: v for k, v in jobs.items() if k in order} == order


def test_order_variant_scenes_and_null_variants_set_the_planned_runs(workdir):
    one = write_config(workdir, "order.yaml", {"hopper_segregation": {"order_variants": {
        "heap-axi": None, "invariant-axi": None, "gt-axi": None,
        "dfield-axi": {"scenes": ["hopper55"]}}}})
    jobs = planned(workdir, "results-test/tables/hopper_order_variants.csv",
                   "--configfile", "config/test.yaml", one)
    assert jobs["run_hopper_order_variant"] == 3  # default-axi x 2, dfield-axi on 55 deg only
    bad = write_config(workdir, "bad_fill.yaml", {"hopper_segregation": {"order_variants": {
        "heap-axi": {"fill": "pile"}}}})
    proc = snakemake(workdir, "-n", "--configfile", "config/test.yaml", bad, check=False)
    assert proc.returncode != 0 and "'pile' is not one of" in proc.stdout + proc.stderr


def output_roots(workdir, *args) -> set[str]:
    """First path component of every output and log file of the DAG (``--summary``)."""
    out = snakemake(workdir, "-c1", "--summary", *args).stdout.splitlines()
    assert out and out[0].startswith("output_file"), out[:3]
    paths = [p for row in out[1:] if row.strip()
             for i, p in enumerate(row.split("\t")) if i in (0, 3) and p != "-"]
    assert len(paths) > 100
    return {p.split("/", 1)[0] for p in paths}


def test_test_config_writes_beside_the_full_results_never_over_them(workdir):
    assert output_roots(workdir) == {"results"}
    assert output_roots(workdir, "--configfile", "config/test.yaml") == {"results-test"}


def test_lens_source_plans_the_analytic_field_and_no_fem_job(workdir):
    lens = write_config(workdir, "lens.yaml", {"scenes": {"drum": {"flow": {"source": "lens"}}}})
    jobs = planned(workdir, "--configfile", "config/test.yaml", lens)
    assert jobs["generate_flow_field"] == 1 and jobs["generate_flow_field_on_grid"] == 1
    assert not {"generate_mesh", "solve_flow", "export_fields", "export_fields_on_grid",
                "plot_figure_04", "tabulate_fem_mesh_study"} & set(jobs)


def test_bad_config_stops_the_workflow_naming_the_value(workdir):
    bad = write_config(workdir, "bad.yaml", {"scenes": {"drum": {"segregation": {
        "initial_fines": 1.5}}}})
    proc = snakemake(workdir, "-n", "--configfile", bad, check=False)
    assert proc.returncode != 0
    assert "1.5 is greater than the maximum of 1" in proc.stdout + proc.stderr


def test_missing_reference_file_stops_the_workflow(workdir):
    cfg = write_config(workdir, "ref.yaml", {"scenes": {"drum": {"reference": {
        "dem_centreline": "config/reference/dem.csv"}}}})
    proc = snakemake(workdir, "-n", f"--configfile={cfg}", check=False)
    assert proc.returncode != 0
    assert "reference data file 'config/reference/dem.csv' does not exist" in proc.stdout


MICRO = {
    "scenes": {"drum": {
        "ensemble": None,  # Fig. 6 without its band: these tests follow the baseline run
        "flow": {"source": "lens"},
        "ads": {"nx": 16, "ny": 16, "t_end": 0.5},
        "figures": {"snapshot_times": [0.0, 0.5]},
        "sweeps": {"diffusivity": [16.1e-6], "percolation_length": [0.29e-3, 0.58e-3]},
    }},
    "figures": {"dpi": 50},
}
TARGETS = ["results/figures/fig06.png", "results/figures/fig07.png"]


def test_editing_S_sweep_reruns_only_segregation_and_figures(workdir):
    pytest.importorskip("granseg.ads")
    micro = write_config(workdir, "micro.yaml", MICRO)
    snakemake(workdir, "-c1", *TARGETS, "--configfile", micro)
    assert planned(workdir, *TARGETS, "--configfile", micro) == {}

    # A new S value: one new ADS run and Fig. 7; neither the flow nor Fig. 6 (baseline only).
    edited = yaml.safe_load(yaml.safe_dump(MICRO))
    edited["scenes"]["drum"]["sweeps"]["percolation_length"] = [0.29e-3, 0.87e-3]
    s_edit = write_config(workdir, "s_edit.yaml", edited)
    assert planned(workdir, *TARGETS, "--configfile", s_edit) == {
        "solve_segregation": 1, "plot_figure_07": 1}

    # A new baseline S: the new baseline run, Figs. 6 and 7; the flow rule takes no S.
    edited = yaml.safe_load(yaml.safe_dump(MICRO))
    edited["scenes"]["drum"]["segregation"] = {"percolation_length": 0.4e-3}
    s0_edit = write_config(workdir, "s0_edit.yaml", edited)
    assert planned(workdir, *TARGETS, "--configfile", s0_edit) == {
        "solve_segregation": 1, "plot_figure_06": 1, "plot_figure_07": 1}

    # The run parameters reach the runs through params: a new t_end reruns every ADS run and
    # figure but still not the flow field.
    edited = yaml.safe_load(yaml.safe_dump(MICRO))
    edited["scenes"]["drum"]["ads"]["t_end"] = 0.6
    edited["scenes"]["drum"]["figures"]["snapshot_times"] = [0.0, 0.6]
    t_edit = write_config(workdir, "t_edit.yaml", edited)
    assert planned(workdir, *TARGETS, "--configfile", t_edit) == {
        "solve_segregation": 2, "plot_figure_06": 1, "plot_figure_07": 1}

    # Control: a flow parameter does rerun the flow field, and everything downstream of it.
    edited = yaml.safe_load(yaml.safe_dump(MICRO))
    edited["scenes"]["drum"]["flow"] = {"source": "lens", "lens": {"delta0": 12.0e-3}}
    d_edit = write_config(workdir, "d_edit.yaml", edited)
    assert planned(workdir, *TARGETS, "--configfile", d_edit) == {
        "generate_flow_field": 1, "solve_segregation": 2, "plot_figure_06": 1,
        "plot_figure_07": 1}

    # A reference CSV, once configured, is an input of Fig. 6 only, and is recorded with it.
    ref = workdir / "config" / "reference" / "dem.csv"
    ref.parent.mkdir(exist_ok=True)
    ref.write_text("# source: synthetic test file\ndelta_over_R0,c_small\n-0.5,0.5\n")
    edited = yaml.safe_load(yaml.safe_dump(MICRO))
    edited["scenes"]["drum"]["reference"] = {"dem_centreline": "config/reference/dem.csv"}
    r_edit = write_config(workdir, "r_edit.yaml", edited)
    assert planned(workdir, *TARGETS, "--configfile", r_edit) == {"plot_figure_06": 1}
    snakemake(workdir, "-c1", TARGETS[0], "--configfile", r_edit)
    record = yaml.safe_load((workdir / "results/figures/fig06.yaml").read_text())
    assert "config/reference/dem.csv" in record["inputs"]

    # The records beside the results carry the parameters they were made with.
    record = yaml.safe_load((workdir / "results/drum/segregation/D16.1_S0.58/concentration.yaml")
                            .read_text())
    assert record["params"]["percolation_length"] == 0.58e-3
    assert "results/drum/flow/fields.nc" in record["inputs"]


FEM_MICRO = {
    "scenes": {"drum": {
        "ensemble": None,
        "flow": {"fem": {"size_surface": 0.012, "warm_start_size": None,
                         "mesh_levels": [0.014, 0.012]}},
        "ads": {"nx": 16, "ny": 16, "t_end": 0.5},
        "figures": {"snapshot_times": [0.0, 0.5]},
        "sweeps": {"diffusivity": [16.1e-6], "percolation_length": [0.29e-3]},
        "convergence": {"grid_factors": [0.5, 1.0]},
    }},
    "figures": {"dpi": 50},
}
FEM_JOBS = {"generate_mesh", "solve_flow", "export_fields", "export_fields_on_grid"}


def test_editing_D_or_S_reruns_no_fem_job_but_the_grid_only_the_export(workdir):
    pytest.importorskip("granseg.fem.drum")
    micro = write_config(workdir, "fem_micro.yaml", FEM_MICRO)
    target = "results/drum/flow/fields.nc"
    snakemake(workdir, "-c1", target, "--configfile", micro)
    assert planned(workdir, target, "--configfile", micro) == {}
    fig6 = "results/figures/fig06.png"
    before = set(planned(workdir, fig6, "--configfile", micro))
    assert before == {"solve_segregation", "plot_figure_06"}

    for key, value in (("diffusivity", 8.0e-6), ("percolation_length", 0.58e-3)):
        edited = yaml.safe_load(yaml.safe_dump(FEM_MICRO))
        edited["scenes"]["drum"]["segregation"] = {key: value}
        path = write_config(workdir, f"{key}.yaml", edited)
        jobs = planned(workdir, fig6, "--configfile", path)
        assert jobs.get("solve_segregation") == 1
        assert not FEM_JOBS & set(jobs)

    # a new ADS grid re-exports the same solve; it does not solve again
    edited = yaml.safe_load(yaml.safe_dump(FEM_MICRO))
    edited["scenes"]["drum"]["ads"].update(nx=20, ny=20)
    path = write_config(workdir, "grid.yaml", edited)
    assert planned(workdir, target, "--configfile", path) == {"export_fields": 1}

    # control: a FEM model value (eta_min sets delta0) does rerun the solve and the export
    edited = yaml.safe_load(yaml.safe_dump(FEM_MICRO))
    edited["scenes"]["drum"]["flow"]["fem"]["viscosity_min"] = 0.2
    path = write_config(workdir, "eta.yaml", edited)
    jobs = planned(workdir, target, "--configfile", path)
    assert jobs.get("solve_flow") == 1 and jobs.get("export_fields") == 1

    # the exported file is a contract file the ADS CLI runs on
    flow = workdir / target
    out = workdir / "c.nc"
    cli = Path(sys.executable).parent / "granseg"
    proc = subprocess.run([str(cli), "ads", str(flow), "--output", str(out), "--diffusivity",
                           "16.1e-6", "--percolation-length", "0.29e-3", "--initial-fines",
                           "0.5", "--t-end", "1.0", "--steady-tol", "1e-3", "--steady-solver",
                           "implicit", "--quiet"], capture_output=True, text=True, env=ENV,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert out.is_file()


def test_example_scene_reports_plans_only_the_example_scenes(workdir):
    """config/examples/my_scenes.yaml: `scene_reports` plans mesh, FEM flow, export, one ADS
    run (for the hopper, on the projection of its flow) and the page of each of its two
    scenes, and none of the paper's scenes or studies."""
    out = snakemake(workdir, "-n", "scene_reports", "--configfile",
                    "config/examples/my_scenes.yaml").stdout
    table = out.split("Job stats:", 1)[1].split("total", 1)[0]
    jobs = {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)\s*$", table, re.M)}
    assert jobs == {"generate_hopper_mesh": 1, "solve_hopper_flow": 1, "export_hopper_fields": 1,
                    "project_hopper_flow": 1, "solve_hopper_segregation": 1, "generate_mesh": 1,
                    "solve_flow": 1, "export_fields": 1, "solve_segregation": 1,
                    "plot_scene_report": 2, "scene_reports": 1}
    for scene in ("drum", "hopper55", "hopper15"):
        assert f"results/{scene}/" not in out
    assert "results/my_hopper/segregation/S2_c0.2_axi/samples.csv" in out
    assert "results/my_drum/segregation/D16.1_S0.29/concentration.nc" in out
    assert "results/my_hopper/report.png" in out and "results/my_drum/report.png" in out


def test_example_config_still_plans_the_paper_run_with_all(workdir):
    jobs = planned(workdir, "--configfile", "config/examples/my_scenes.yaml")
    assert jobs["plot_scene_report"] == 5  # three paper scenes and the two new ones
    assert jobs["calibrate_percolation_length"] == 1 and jobs["plot_figure_10"] == 1


def test_bad_scene_geometry_stops_the_workflow_naming_the_key(workdir):
    override = write_config(workdir, "bad_scene.yaml", {"scenes": {"h": {
        "kind": "hopper", "geometry": {"half_angle": 30.0, "outlet_diameter": 0.02,
                                       "fill_height": 0.3, "height": 0.2}}}})
    proc = snakemake(workdir, "-n", "--configfile", override, check=False)
    assert proc.returncode != 0
    assert "scenes.h.geometry.fill_height=0.3 m is above the vessel" in proc.stdout + proc.stderr


def test_the_workflow_names_no_scene():
    """No rule, helper, script or caption names one of the paper's scenes: they read roles."""
    pattern = re.compile(r"hopper15|hopper55|\[.drum.\]|scenes\.drum")
    hits = [f"{p.relative_to(ROOT)}:{n}" for p in (ROOT / "workflow").rglob("*")
            if p.is_file() and p.suffix in (".smk", ".py", ".rst", ".yaml")
            for n, line in enumerate(p.read_text().splitlines(), 1) if pattern.search(line)]
    assert hits == []


def test_a_scene_at_the_calibrated_S_runs_the_calibration_first(workdir):
    override = write_config(workdir, "calibrated.yaml", {"report_scenes": ["h2"], "scenes": {
        "h2": {"kind": "hopper",
               "geometry": {"half_angle": 40.0, "outlet_diameter": 0.02, "fill_height": 0.1},
               "segregation": {"percolation_length": "calibrated", "fines_fractions": [0.3]}}}})
    jobs = planned(workdir, "scene_reports", "--configfile", override)
    assert jobs["calibrate_percolation_length"] == 1 and jobs["predict_hopper_segregation"] == 1
    assert jobs["plot_scene_report"] == 1 and "plot_figure_10" not in jobs
