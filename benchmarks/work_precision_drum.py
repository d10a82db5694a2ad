"""The lens-drum work-precision ratio of several source trees, timed side by side in one run.

Each round times the default scheme and the paper's scheme on every drum grid of the study once
per source tree, each tree in a fresh Python process (``PYTHONPATH=<tree>/src``), the trees in
turn; a tree's time of a run is its median over the rounds. The errors are those of a study
table (``results/tables/work_precision_ads.csv``): every tree must end each run in the same
field, to round-off (:data:`FIELD_TOL`), else the script stops. Prints,
per tree, the median of ``error(default) / error(paper)`` at equal wall time
(:func:`granseg.studies.work_precision.equal_time_ratio`, as in
``work_precision_ads_ratio.csv``) and the median times per run.

    python benchmarks/work_precision_drum.py --table results/tables/work_precision_ads.csv \\
        --tree old=/path/to/old/checkout --tree new=. --rounds 5
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from granseg.config import load as load_config  # noqa: E402
from granseg.studies import common, work_precision  # noqa: E402

SCHEMES = (work_precision.DEFAULT_SCHEME, work_precision.PAPER_SCHEME)

#: Run in each tree's own process: only functions that every tree since the study began has.
CHILD = """
import json, sys
import numpy as np
from granseg.studies.common import warm_up
from granseg.studies.work_precision import drum_run
spec = json.load(sys.stdin)
warm_up({s for s, _ in spec["runs"]})
for s in dict.fromkeys(s for s, _ in spec["runs"]):  # as the study's references run first
    drum_run(min(n for _, n in spec["runs"]), s, **spec["problem"])
try:  # the sparse solver of trees that factorise by PARDISO
    from granseg import sparse
    sparse.warm_up()
except (ImportError, AttributeError):
    pass
out, fields = [], {}
for i, (s, n) in enumerate(spec["runs"]):
    c, _, tm = drum_run(n, s, **spec["problem"])
    out.append((tm.wall_s, tm.cpu_s))
    fields[f"c{i}"] = c
np.savez(spec["fields"], **fields)
print(json.dumps(out))
"""

#: Largest difference of a final field between trees (c in [0, 1]) that leaves the table's
#: errors theirs: round-off, e.g. of another factorisation of the flux projection.
FIELD_TOL = 1e-12


def problem_of(cfg: dict) -> tuple[list[int], dict]:
    """The drum grids and the problem keywords of the study in ``cfg``."""
    wp = cfg["studies"]["work_precision"]
    drum = cfg["scenes"][cfg["paper"]["drum_scene"]]
    seg = drum["segregation"]
    return list(wp["ads_drum_grids"]), {
        "radius": drum["geometry"]["radius"], "delta0": drum["flow"]["lens"]["delta0"],
        "omega": drum["rotation_rate"], "diffusivity": seg["diffusivity"],
        "percolation_length": seg["percolation_length"], "initial_fines": seg["initial_fines"],
        "t_end": wp["ads_drum_t_end"]}


def time_tree(tree: Path, runs, problem, fields: Path) -> tuple[list, list]:
    """The ``(wall, cpu)`` of each run in a fresh process of ``tree``, and the final fields."""
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    res = subprocess.run([sys.executable, "-c", CHILD], input=json.dumps(
        {"runs": runs, "problem": problem, "fields": str(fields)}), text=True,
        capture_output=True, env=env, check=False)
    if res.returncode != 0:
        sys.exit(f"{tree}: timing process failed: "
                 f"{(res.stderr.strip().splitlines() or ['no output'])[-1]}")
    with np.load(fields) as z:
        cs = [z[f"c{i}"] for i in range(len(runs))]
    return json.loads(res.stdout.strip().splitlines()[-1]), cs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--table", type=Path, required=True, help="work_precision_ads.csv")
    ap.add_argument("--tree", action="append", required=True, metavar="NAME=DIR",
                    help="a source tree (a checkout with src/granseg); repeat")
    ap.add_argument("--rounds", type=int, default=5, help="fresh processes per tree")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "config.yaml")
    a = ap.parse_args(argv)
    if a.rounds < 1:
        sys.exit(f"--rounds must be >= 1, got {a.rounds}")
    trees = []
    for t in a.tree:
        name, sep, d = t.partition("=")
        if not sep or not (Path(d) / "src" / "granseg").is_dir():
            sys.exit(f"--tree {t!r}: give NAME=DIR, DIR a checkout with src/granseg")
        trees.append((name, Path(d).resolve()))
    grids, problem = problem_of(load_config(base=a.config))
    table = [r for r in common.read_csv(a.table) if r["role"] == "study"]
    errors = {(r["scheme"], int(r["resolution"])): float(r["error"]) for r in table}
    runs = [(s, n) for s in SCHEMES for n in grids]
    missing = [r for r in runs if r not in errors]
    if missing:
        sys.exit(f"{a.table}: no study row for {missing[0]}: a table of another config")
    walls = {name: [] for name, _ in trees}
    first, worst = {}, 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(a.rounds):
            for name, tree in trees:
                out, cs = time_tree(tree, runs, problem, Path(tmp) / "fields.npz")
                walls[name].append([w for w, _ in out])
                for run, c in zip(runs, cs, strict=True):
                    c0 = first.setdefault(run, c)
                    same = np.isnan(c) == np.isnan(c0)
                    d = float(np.nanmax(np.abs(c - c0))) if same.all() else np.inf
                    if d > FIELD_TOL:
                        sys.exit(f"{name}: {run} ends {d:.3g} away from the first tree's "
                                 f"field: the trees' errors differ")
                    worst = max(worst, d)
                print(f"round {k + 1}/{a.rounds} {name}: {sum(walls[name][-1]):.3f} s",
                      file=sys.stderr, flush=True)
    print(f"median over {a.rounds} fresh processes per tree; errors from {a.table}; "
          f"final fields of the trees within {worst:.1e} of each other")
    print(f"{'tree':<12}{'ratio median':>14}{'min':>9}{'max':>9}   wall s per grid "
          f"({', '.join(map(str, grids))})")
    for name, _ in trees:
        med = np.median(np.array(walls[name]), axis=0)
        rows = [{"case": "lens-drum", "scheme": s, "error": errors[(s, n)], "wall_time_s": t}
                for (s, n), t in zip(runs, med, strict=True)]
        r = work_precision.equal_time_ratio(rows)
        print(f"{name:<12}{r['ratio_median']:>14.4f}{r['ratio_min']:>9.4f}"
              f"{r['ratio_max']:>9.4f}")
        for s in SCHEMES:
            ts = [t for (s2, _), t in zip(runs, med, strict=True) if s2 == s]
            print(f"{'':<12}{s:>32}: " + " ".join(f"{t:.4f}" for t in ts))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
