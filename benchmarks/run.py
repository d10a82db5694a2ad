"""ADS benchmark: throughput of the schemes side by side and the drum steady-state wall time.

Runs in one process on one field (the thin-layer lens drum, R = 75 mm, delta0 = 14.8 mm,
omega = 0.75 rad/s, on an N x N grid over the disk): for the default scheme, the paper's scheme
compiled with numba and the paper's scheme in plain NumPy it measures wall time per step,
material-cell updates per second and simulated seconds per wall second, then the wall time of a
default-scheme run from a well-mixed load (c0 = 0.5, D = 16.1 mm^2/s, S = 0.29 mm) until
``max |dc/dt|`` falls below each of the tolerances ``steady_tol`` (1e-2 then 1e-3 1/s by
default; cumulative times), and the wall time of the implicit steady solver
(:mod:`granseg.ads.steady`) to the same tolerances, with the largest difference between the two
steady states. Writes ``benchmarks/results/ads.csv`` (one row per measurement,
with machine, versions and git revision) and prints a table.

Usage: ``python benchmarks/run.py [--n 500] [--steady-tol 1e-2 1e-3] [--no-steady] [--quick]``
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import granseg
import granseg.ads as ads
from granseg import metadata
from granseg.ads.solver import as_flow, build_problem, crop, material_box
from granseg.flows import analytic

D, S, C0 = 16.1e-6, 0.29e-3, 0.5
RESULTS = Path(__file__).resolve().parent / "results"


def machine() -> dict:
    import numba
    import scipy
    import xarray

    return {
        "platform": platform.platform(), "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(), "python": platform.python_version(),
        "numpy": np.__version__, "numba": numba.__version__, "scipy": scipy.__version__,
        "xarray": xarray.__version__, "granseg": granseg.__version__,
        "git_revision": metadata.git_revision(),
        "numba_threads": os.environ.get("NUMBA_NUM_THREADS", "default"),
    }


def throughput(problem, name: str, seconds: float) -> dict:
    """Time steps of scheme ``name`` at 0.9 of its stability limit for about ``seconds``."""
    stepper = ads.SCHEMES[name].prepare(problem)
    dt = 0.9 * stepper.dt_limit
    c = np.where(problem.active, C0, 0.0)
    stepper.step(c, 0.0, dt)  # compile / warm caches
    n, t0, p0 = 0, time.perf_counter(), time.process_time()
    while True:
        stepper.step(c, n * dt, dt)
        n += 1
        el = time.perf_counter() - t0
        if el >= seconds and n >= 3:
            break
    cpu = time.process_time() - p0
    per_step = el / n
    cells = int(problem.active.sum())
    return {"scheme": name, "steps": n, "dt_s": dt, "ms_per_step": 1e3 * per_step,
            "cell_updates_per_s": cells / per_step, "sim_s_per_wall_s": dt / per_step,
            "material_cells": cells, "cpu_ms_per_step": 1e3 * cpu / n,
            "cpu_share": cpu / el}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=500, help="grid cells per direction over the disk")
    ap.add_argument("--steady-tol", type=float, nargs="+", default=[1e-2, 1e-3],
                    help="steady criteria max|dc/dt| (1/s), reached one after the other")
    ap.add_argument("--t-max", type=float, default=400.0, help="cap on simulated time, s")
    ap.add_argument("--seconds", type=float, default=4.0, help="timing window per scheme, s")
    ap.add_argument("--no-steady", action="store_true", help="skip the explicit steady run")
    ap.add_argument("--no-implicit", action="store_true", help="skip the implicit steady runs")
    ap.add_argument("--quick", action="store_true", help="n = 128, 1 s windows")
    args = ap.parse_args(argv)
    if args.quick:
        args.n, args.seconds = 128, 1.0
    info = machine()
    flow = as_flow(analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=args.n,
                                      ny=args.n))
    t0 = time.perf_counter()
    box = crop(flow, material_box(flow, 0.5))
    problem, diag = build_problem(box, D=D, S=S, shear="dvx_dy", threshold=0.5)
    setup = time.perf_counter() - t0
    rows = []
    for name in (ads.DEFAULT_SCHEME, "muscl-vanleer-rk2", "liu-lax-wendroff",
                 "liu-lax-wendroff-numpy"):
        r = throughput(problem, name, args.seconds)
        r.update(case="throughput", grid=f"{args.n}x{args.n}")
        rows.append(r)
    ref = rows[-1]
    for r in rows:
        r["speedup_vs_numpy_paper_per_step"] = ref["ms_per_step"] / r["ms_per_step"]
        r["speedup_vs_numpy_paper_per_sim_s"] = r["sim_s_per_wall_s"] / ref["sim_s_per_wall_s"]
        # CPU-time ratios are less disturbed by other jobs on a shared machine
        r["cpu_speedup_vs_numpy_paper_per_sim_s"] = (
            (r["dt_s"] / r["cpu_ms_per_step"]) / (ref["dt_s"] / ref["cpu_ms_per_step"]))
    if not args.no_steady:
        # one run from the well-mixed load, continued through tightening tolerances: the wall
        # time to each tolerance is cumulative
        c, t_done, wall, cpu, steps = C0, 0.0, 0.0, 0.0, 0
        for tol in sorted(args.steady_tol, reverse=True):
            t0, p0 = time.perf_counter(), time.process_time()
            ds = ads.solve(flow, diffusivity=D, percolation_length=S, initial_fines=c,
                           t_end=args.t_max - t_done, steady_tol=tol, progress=True)
            wall += time.perf_counter() - t0
            cpu += time.process_time() - p0
            a = ds.attrs
            t_done += a["t_reached_s"]
            steps += a["steps"]
            c = ds["concentration_small"].values[-1]
            rows.append({
                "case": "drum-steady", "scheme": a["scheme"], "grid": f"{args.n}x{args.n}",
                "steps": steps, "dt_s": a["dt_s"], "material_cells": a["material_cells"],
                "wall_s": wall, "cpu_s": cpu, "cpu_share": cpu / wall,
                "steady_tol_per_s": tol, "reached": a["steady_time_s"] != "not reached",
                "t_reached_s": t_done, "fines_relative_change": a["fines_relative_change"],
                "sim_s_per_wall_s": t_done / wall,
            })
            if a["steady_time_s"] == "not reached":
                break
        explicit_state = c
    if not args.no_implicit:
        for tol in sorted(args.steady_tol, reverse=True):
            t0, p0 = time.perf_counter(), time.process_time()
            ds = ads.solve(flow, diffusivity=D, percolation_length=S, initial_fines=C0,
                           t_end=args.t_max, steady_tol=tol, steady_solver="implicit",
                           progress=True)
            wall, cpu = time.perf_counter() - t0, time.process_time() - p0
            a = ds.attrs
            ci = ds["concentration_small"].values[-1]
            row = {
                "case": "drum-steady-implicit", "scheme": a["scheme"],
                "grid": f"{args.n}x{args.n}", "steps": a["steady_iterations"],
                "material_cells": a["material_cells"], "wall_s": wall, "cpu_s": cpu,
                "cpu_share": cpu / wall, "steady_tol_per_s": tol, "reached": True,
                "fines_relative_change": a["fines_relative_change"],
            }
            if not args.no_steady and tol == min(args.steady_tol):
                row["max_abs_diff_to_explicit"] = float(np.nanmax(np.abs(ci - explicit_state)))
            rows.append(row)
    for r in rows:
        r.update(setup_s=setup, divergence_before_projection_rel_l1=diag[
            "flow_divergence_before_projection_rel_l1"], **info)
    RESULTS.mkdir(parents=True, exist_ok=True)
    out = RESULTS / "ads.csv"
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    print(f"machine: {info['platform']}, {info['cpu_count']} CPUs, numba {info['numba']}, "
          f"git {info['git_revision']}; grid {args.n}x{args.n}, "
          f"{rows[0]['material_cells']} material cells; set-up {setup:.2f} s")
    print(f"{'scheme':<24}{'ms/step':>10}{'CPU ms':>9}{'dt (ms)':>10}{'Mcell-upd/s':>13}"
          f"{'sim s/wall s':>14}{'x numpy/step':>14}{'x numpy/sim s':>15}{'(CPU)':>8}")
    for r in rows:
        if r["case"] == "throughput":
            print(f"{r['scheme']:<24}{r['ms_per_step']:>10.3f}{r['cpu_ms_per_step']:>9.3f}"
                  f"{1e3 * r['dt_s']:>10.4f}"
                  f"{r['cell_updates_per_s'] / 1e6:>13.1f}{r['sim_s_per_wall_s']:>14.4f}"
                  f"{r['speedup_vs_numpy_paper_per_step']:>14.1f}"
                  f"{r['speedup_vs_numpy_paper_per_sim_s']:>15.1f}"
                  f"{r['cpu_speedup_vs_numpy_paper_per_sim_s']:>8.1f}")
    for r in rows:
        if r["case"] == "drum-steady-implicit":
            diff = r.get("max_abs_diff_to_explicit")
            print(f"drum ({r['scheme']}, implicit steady solver) max|dc/dt| <= "
                  f"{r['steady_tol_per_s']:g} 1/s: {r['steps']} iterations, wall "
                  f"{r['wall_s']:.1f} s (CPU {r['cpu_s']:.1f} s)"
                  + (f"; max |c_implicit - c_explicit| = {diff:.2g}" if diff is not None else ""))
        if r["case"] == "drum-steady":
            state = "steady" if r["reached"] else "NOT steady"
            print(f"drum ({r['scheme']}) max|dc/dt| <= {r['steady_tol_per_s']:g} 1/s: {state} at "
                  f"t = {r['t_reached_s']:.4g} s after {r['steps']} steps, "
                  f"wall {r['wall_s']:.1f} s (CPU {r['cpu_s']:.1f} s, "
                  f"{100 * r['cpu_share']:.0f} % of a core)")
    print(f"written {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
