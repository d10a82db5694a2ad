"""Cluster runs: every compute rule declares threads and resources (mem_mb, runtime), and a dry
run with the SLURM profile (workflow/profiles/slurm) plans the DAG; a dry run needs no SLURM."""

import re
from pathlib import Path

import yaml
from test_workflow import ROOT, snakemake, workdir  # noqa: F401 (fixture)


def _rules():
    for f in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        for block in re.split(r"^(?=rule \w+:)", f.read_text(), flags=re.M):
            m = re.match(r"rule (\w+):", block)
            if m:
                # the rule body ends at the next unindented line
                yield f.name, m[1], re.split(r"\n(?=\S)", block)[0]


def test_every_compute_rule_declares_threads_and_resources():
    missing = []
    rules = list(_rules())
    assert len(rules) > 20
    for name, rule, body in rules:
        if not re.search(r"^\s+(script|shell|run|notebook):", body, re.M):
            continue
        for key in ("threads:", "resources:", "mem_mb=", "runtime="):
            if key not in body:
                missing.append(f"{name}:{rule} lacks {key}")
    assert not missing, missing


def test_slurm_profile_uses_the_plugin_and_plans_the_dag(workdir):  # noqa: F811
    profile = yaml.safe_load((Path(workdir) / "workflow/profiles/slurm/config.yaml").read_text())
    assert profile["executor"] == "slurm"
    proc = snakemake(workdir, "--profile", "workflow/profiles/slurm", "-n",
                     "--configfile=config/test.yaml", "all")
    out = proc.stdout
    assert "Job stats:" in out
    for rule in ("solve_hopper_segregation", "calibrate_percolation_length", "solve_hopper_flow"):
        assert re.search(rf"^{rule}\s+\d+", out, re.M), rule
