"""The studies rules in the DAG: planned by `all` in the test configuration, and their tables
carry the rows the pipeline computes (dry run only; the end-to-end run is in .ci/run)."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def test_test_config_plans_every_study_job(tmp_path):
    shutil.copy(ROOT / "Snakefile", tmp_path)
    for d in ("workflow", "config"):
        shutil.copytree(ROOT / d, tmp_path / d, ignore=shutil.ignore_patterns("__pycache__"))
    proc = subprocess.run(
        [str(SNAKEMAKE), "--workflow-profile", "none", "-n", "--configfile", "config/test.yaml"],
        cwd=tmp_path, env=ENV, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    table = proc.stdout.split("Job stats:", 1)[1].split("total", 1)[0]
    jobs = {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)\s*$", table, re.M)}
    want = {"run_ads_work_precision_study": 1, "run_fem_work_precision_study": 1,
            "run_stability_map_part": 2, "tabulate_stability_map": 1,
            "plot_work_precision_study": 1, "plot_stability_map": 1}
    assert {k: v for k, v in jobs.items() if k in want} == want
