"""benchmarks/critical_path.py: jobs and the critical path from Snakemake's metadata records."""

import base64
import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("critical_path", ROOT / "benchmarks" /
                                              "critical_path.py")
cp = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cp)


def _record(meta: Path, out: str, rule: str, inputs, start: float, end: float, job: int):
    name = base64.b64encode(out.encode()).decode().replace("/", "@")
    (meta / name).write_text(json.dumps({"rule": rule, "input": inputs, "starttime": start,
                                         "endtime": end, "job_hash": job,
                                         "incomplete": False}))


def test_jobs_and_the_chain_through_the_input_ready_last(tmp_path, capsys):
    """mesh -> flow (long) and mesh -> side (short), both -> figure: the chain runs through
    the flow; the outputs of one job (records started or ended apart) count once."""
    meta = tmp_path / ".snakemake" / "metadata"
    meta.mkdir(parents=True)
    _record(meta, "r/mesh.npz", "mesh", [], 0.0, 2.0, 1)
    _record(meta, "r/flow.nc", "flow", ["r/mesh.npz"], 2.5, 100.0, 2)
    _record(meta, "r/flow.yaml", "flow", ["r/mesh.npz"], 2.6, 100.0, 2)
    _record(meta, "r/side.csv", "side", ["r/mesh.npz"], 2.5, 10.0, 3)
    _record(meta, "r/side.png", "side", ["r/mesh.npz"], 2.5, 10.004, 3)  # ends apart
    _record(meta, "r/fig.png", "figure", ["r/flow.nc", "r/side.csv", "config.yaml"], 130.0,
            131.0, 4)
    js = cp.jobs(tmp_path)
    assert sorted(j["rule"] for j in js) == ["figure", "flow", "mesh", "side"]
    flow = next(j for j in js if j["rule"] == "flow")
    assert flow["start"] == 2.5 and flow["wall"] == pytest.approx(97.5)
    chain = cp.critical_path(js)
    assert [j["rule"] for j, _ in chain] == ["mesh", "flow", "figure"]
    assert [w for _, w in chain] == pytest.approx([0.0, 0.5, 30.0])
    assert [j["rule"] for j in cp.longest_chain(js)] == ["mesh", "flow", "figure"]
    assert cp.main([str(tmp_path), "--csv", str(tmp_path / "jobs.csv")]) == 0
    text = capsys.readouterr().out
    assert "4 jobs; span 2.2 min" in text and "longest chain of dependent jobs 1.7)" in text
    assert "critical path (1.7 min of jobs, 0.5 min waiting to start)" in text
    assert (tmp_path / "jobs.csv").read_text().count("\n") == 5


def test_no_records_is_a_clear_error(tmp_path):
    with pytest.raises(SystemExit, match="no Snakemake metadata"):
        cp.jobs(tmp_path)
