"""The scene-report plan (granseg.plan.report): which scenes have a page, what a page reads and
its benchmark files, for a drum (its baseline run) and a hopper (its report run)."""

import copy

import pytest

from granseg import config as gconfig
from granseg import scenes as gscenes
from granseg.plan import report as pr

R = "res"


@pytest.fixture(scope="module")
def cfg():
    return gscenes.load(gconfig.ROOT / "config" / "examples" / "my_scenes.yaml")


@pytest.fixture(scope="module")
def drum_runs(cfg):
    return gscenes.runs_of_drum(cfg, "drum", studies=True)


def test_pages_of_the_fem_scenes(cfg):
    names = pr.scenes(cfg)
    assert {"drum", "hopper55", "hopper15", "my_hopper"} <= set(names)
    assert all(cfg["scenes"][s]["flow"]["source"] == "fem" for s in names)
    assert pr.targets(cfg, R)[:2] == [f"res/{names[0]}/report.png", f"res/{names[0]}/report.pdf"]
    sel = copy.deepcopy(cfg)
    sel["report_scenes"] = ["my_hopper"]
    assert pr.targets(sel, R, selected=True) == ["res/my_hopper/report.png",
                                                 "res/my_hopper/report.pdf"]
    assert len(pr.targets(sel, R)) == 2 * len(names)  # `all` builds every page


def test_a_lens_drum_has_no_page(cfg):
    lens = copy.deepcopy(cfg)
    lens["scenes"]["drum"]["flow"]["source"] = "lens"
    assert "drum" not in pr.scenes(lens)


def test_drum_page_reads_its_baseline(cfg, drum_runs):
    base = pr.baseline(drum_runs)
    assert "baseline" in drum_runs[base]["roles"]
    assert pr.inputs(cfg, R, "drum", drum_runs) == {
        "summary": "res/drum/flow/summary.json", "flow": "res/drum/flow/fields.nc",
        "concentration": f"res/drum/segregation/{base}/concentration.nc"}
    b = pr.benchmarks(cfg, R, "drum", drum_runs)
    assert b["ADS run"] == f"res/drum/benchmarks/solve_segregation/{base}.tsv"
    page = pr.page(cfg, R, "drum", drum_runs)
    assert page["rotation_rate"] == cfg["scenes"]["drum"]["rotation_rate"]
    assert page["kind"] == "drum"


def test_hopper_page_reads_its_report_run(cfg):
    i = pr.inputs(cfg, R, "my_hopper")
    assert i["samples"] == "res/my_hopper/segregation/S2_c0.2_axi/samples.csv"
    assert i["concentration"] == "res/my_hopper/segregation/S2_c0.2_axi/concentration.nc"
    b = pr.benchmarks(cfg, R, "my_hopper")
    assert b["ADS run"] == "res/my_hopper/benchmarks/solve_hopper_segregation/S2_c0.2_axi.tsv"
    assert b["FEM discharge"] == "res/my_hopper/benchmarks/solve_hopper_flow.tsv"
    cal = copy.deepcopy(cfg)
    cal["scenes"]["my_hopper"]["segregation"]["percolation_length"] = "calibrated"
    assert pr.inputs(cal, R, "my_hopper")["samples"] == "res/my_hopper/prediction/c0.2/samples.csv"
    assert pr.benchmarks(cal, R, "my_hopper")["ADS run"] == \
        "res/my_hopper/benchmarks/predict_hopper_segregation/c0.2.tsv"
    page = pr.page(cfg, R, "my_hopper")
    assert page["particle_diameter"] == cfg["scenes"]["my_hopper"]["particles"]["d_large"]
    assert page["kind"] == "hopper"
