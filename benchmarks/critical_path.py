"""Per-job wall times and the critical path of a finished workflow run.

Reads the records Snakemake keeps for every output (``.snakemake/metadata``: rule, inputs,
start and end time of the job that made it), so it needs nothing but the run's working
directory::

    python benchmarks/critical_path.py [WORKDIR] [--csv FILE] [--top N]

Prints the run's span (first job start to last job end), the sum of job wall times and what
two cores would need at least (the larger of half that sum and the longest chain of dependent
jobs), the longest jobs, the job time per rule, the critical path (from the job that ended
last, back through the input that became ready last, each job with its wall time and how long
it waited after that input) and the longest chain. ``--csv`` writes one row per job.
"""

from __future__ import annotations

import argparse
import base64
import csv
import json
import sys
from collections import defaultdict
from pathlib import Path


def jobs(workdir: Path) -> list[dict]:
    """One dict per job (``rule``, ``outputs``, ``inputs``, ``start``, ``end``, ``wall``) from
    the metadata records of ``workdir``; the outputs of one job share rule, job hash and end."""
    meta = workdir / ".snakemake" / "metadata"
    if not meta.is_dir():
        raise SystemExit(f"error: no Snakemake metadata in {meta} (run the workflow there first)")
    byjob: dict[tuple, dict] = {}
    for f in sorted(meta.iterdir()):
        try:
            rec = json.loads(f.read_text())
            out = base64.b64decode(f.name.replace("@", "/")).decode()
        except (ValueError, UnicodeDecodeError):
            continue
        if rec.get("incomplete") or rec.get("starttime") is None or rec.get("endtime") is None:
            continue
        key = (rec["rule"], rec.get("job_hash"))
        j = byjob.setdefault(key, {"rule": rec["rule"], "outputs": [], "inputs": set(),
                                   "start": rec["starttime"], "end": rec["endtime"]})
        j["start"] = min(j["start"], rec["starttime"])  # each output's record starts apart
        j["end"] = max(j["end"], rec["endtime"])  # and may end some milliseconds apart
        j["outputs"].append(out)
        j["inputs"].update(rec.get("input") or [])
    out = sorted(byjob.values(), key=lambda j: j["start"])
    for j in out:
        j["wall"] = j["end"] - j["start"]
    return out


def critical_path(js: list[dict]) -> list[tuple[dict, float]]:
    """``(job, wait)`` from the first to the last job of the chain that ends last: each job's
    predecessor is the producer of its input that ended last; ``wait`` is the time between
    that input's end (the run's first start for the first job) and the job's start."""
    producer = {o: j for j in js for o in j["outputs"]}
    t0 = min(j["start"] for j in js)
    chain = []
    j = max(js, key=lambda j: j["end"])
    while j is not None:
        preds = [producer[i] for i in j["inputs"] if i in producer and producer[i] is not j]
        p = max(preds, key=lambda p: p["end"]) if preds else None
        chain.append((j, j["start"] - (p["end"] if p else t0)))
        j = p
    return chain[::-1]


def longest_chain(js: list[dict]) -> list[dict]:
    """The chain of dependent jobs with the largest sum of wall times (first to last): what no
    number of cores can run faster."""
    producer = {o: j for j in js for o in j["outputs"]}
    best: dict[int, tuple[float, dict | None]] = {}
    for j in sorted(js, key=lambda j: j["end"]):  # producers end before their consumers
        preds = {id(producer[i]): producer[i] for i in j["inputs"]
                 if i in producer and producer[i] is not j}
        p = max(preds.values(), key=lambda p: best[id(p)][0], default=None)
        best[id(j)] = (j["wall"] + (best[id(p)][0] if p else 0.0), p)
    j = max(js, key=lambda j: best[id(j)][0])
    chain = []
    while j is not None:
        chain.append(j)
        j = best[id(j)][1]
    return chain[::-1]


def _label(j: dict) -> str:
    return f"{j['rule']} ({j['outputs'][0]})"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("workdir", nargs="?", default=".", type=Path)
    ap.add_argument("--csv", type=Path, help="write one row per job here")
    ap.add_argument("--top", type=int, default=15, help="longest jobs listed")
    a = ap.parse_args(argv)
    js = jobs(a.workdir)
    if not js:
        print(f"error: no finished job recorded in {a.workdir}", file=sys.stderr)
        return 1
    t0, t1 = min(j["start"] for j in js), max(j["end"] for j in js)
    total = sum(j["wall"] for j in js)
    chain = critical_path(js)
    crit = sum(j["wall"] for j, _ in chain)
    longest = longest_chain(js)
    deps = sum(j["wall"] for j in longest)
    print(f"{len(js)} jobs; span {(t1 - t0) / 60:.1f} min (first start to last end); job wall "
          f"times add up to {total / 60:.1f} min; 2 cores need at least "
          f"{max(total / 2, deps) / 60:.1f} min (half the sum {total / 120:.1f}, longest chain "
          f"of dependent jobs {deps / 60:.1f})")
    print(f"\nlongest {a.top} jobs:")
    for j in sorted(js, key=lambda j: -j["wall"])[:a.top]:
        print(f"  {j['wall']:7.1f} s  {_label(j)}")
    per = defaultdict(lambda: [0, 0.0])
    for j in js:
        per[j["rule"]][0] += 1
        per[j["rule"]][1] += j["wall"]
    print("\njob wall time per rule (share of the sum):")
    for r, (n, w) in sorted(per.items(), key=lambda kv: -kv[1][1])[:a.top]:
        print(f"  {w:7.1f} s  {100 * w / total:4.1f} %  {n:3d} x {r}")
    print(f"\ncritical path ({crit / 60:.1f} min of jobs, {sum(w for _, w in chain) / 60:.1f} "
          "min waiting to start):")
    for j, wait in chain:
        print(f"  {(j['start'] - t0) / 60:6.1f} min  +{j['wall']:7.1f} s  (waited "
              f"{wait:6.1f} s)  {_label(j)}")
    print(f"\nlongest chain of dependent jobs ({deps / 60:.1f} min):")
    for j in longest:
        print(f"  {(j['start'] - t0) / 60:6.1f} min  +{j['wall']:7.1f} s  {_label(j)}")
    if a.csv:
        a.csv.parent.mkdir(parents=True, exist_ok=True)
        on = {id(j) for j, _ in chain}
        tmp = a.csv.with_name(a.csv.name + ".tmp")
        with tmp.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["rule", "output", "start_s", "wall_s", "critical"])
            for j in js:
                w.writerow([j["rule"], j["outputs"][0], f"{j['start'] - t0:.1f}",
                            f"{j['wall']:.1f}", id(j) in on])
        tmp.replace(a.csv)
        print(f"\nwritten {a.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
