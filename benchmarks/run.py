"""ADS benchmark: throughput of the schemes side by side and the drum steady-state wall time.

Runs in one process on one field (the thin-layer lens drum, R = 75 mm, delta0 = 14.8 mm,
omega = 0.75 rad/s, on an N x N grid over the disk): for the default scheme, its two-stage
variant, the paper's scheme compiled with numba and the paper's scheme in plain NumPy it measures
wall and CPU time per step, material-cell updates per second and simulated seconds per wall
second, and the ratio of the time per step to a memory-bandwidth bound measured in the same run
(the time of one streaming pass that reads and writes as many bytes as the scheme's step must:
its state, face or node coefficients and masks read once, its state written once). Then the wall
time of a default-scheme run from a well-mixed load (c0 = 0.5, D = 16.1 mm^2/s, S = 0.29 mm)
until ``max |dc/dt|`` falls below each of the tolerances ``steady_tol`` (1e-2 then 1e-3 1/s by
default; cumulative times), and the wall time of the implicit steady solver
(:mod:`granseg.ads.steady`) to the same tolerances, with the largest difference between the two
steady states. Writes ``benchmarks/results/ads.csv`` (one row per measurement,
with machine, versions and git revision) and prints a table.

``--cli`` instead times the command line as a user runs it: ``granseg ads`` on the lens drum at
0.3 mm cells (500 across) to 1 s simulated, the default scheme on one and on two numba threads
(row tiles; numba's default threading layer, as in a user's shell) and
``liu-lax-wendroff-numpy`` alternately (``--repeat`` times each), wall and CPU time of each
process and their ratio, split into the fixed part (start-up, imports, set-up, loading the
compiled kernels: a run of one step) and the marching; plus a default run with an empty numba
cache (compile time). Writes ``benchmarks/results/ads_cli.csv``.

``--hopper`` instead times the moving-material stepper of the hopper discharges
(:class:`granseg.ads.finite_volume.FVVariableStepper`) on a hopper flow file (default
``results/hopper55/flow/fields.nc``, the S-sweep case: D = 2.5 mm^2/s, S = 2 mm, x_f = 0.1,
axisymmetric; ``--refine 2`` for the synthetic twin's grid): the NumPy form of the step
(``step_reference``) and the compiled step (``step``) march the same steps from t = 0 to
``--t-end`` side by side, alternating in blocks of ``--block`` simulated seconds so both see
the same machine load; per-step wall and CPU time, their ratio, and the largest difference of
the two states (0: the same to the last bit). Writes ``benchmarks/results/ads_hopper.csv``.

Usage: ``python benchmarks/run.py [--n 500] [--steady-tol 1e-2 1e-3] [--no-steady] [--quick]``,
``python benchmarks/run.py --cli [--repeat 2]``,
``python benchmarks/run.py --hopper [--hopper-flow PATH] [--refine 2] [--t-end 1]``
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import granseg
import granseg.ads as ads
from granseg import metadata
from granseg.ads.problem import build_problem, crop, material_box
from granseg.ads.solver import as_flow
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


def step_bytes(stepper) -> tuple[int, int]:
    """Bytes a step of ``stepper`` must read and write at least: ``(read, written)``.

    Finite volumes (one sweep per step): the state, the face fluxes ``Fx``, ``Fy``, the
    percolation conductances ``Wy`` (float64) and the cell and open-face masks (uint8) read,
    the state written. The paper's scheme: the state, ``v dt / h`` in x and y, ``A1``, ``B1``
    (float64) and the interior and material masks (bool) read, the new state written.
    """
    if hasattr(stepper, "ox8"):
        p = stepper.p
        read = (p.active.size * 8 + p.Fx[0].nbytes + p.Fy[0].nbytes + stepper.Wy[0].nbytes
                + stepper.act.nbytes + stepper.ox8.nbytes + stepper.oy8.nbytes)
        return read, p.active.size * 8
    n = stepper.p.active.size
    return 5 * 8 * n + 2 * n, 8 * n


def stream_seconds(read: int, written: int, reps: int = 30) -> float:
    """Best time (s) of one streaming pass reading ``read`` and writing ``written`` bytes
    (a vectorised sum over one array and a fill of another, each as large as the step's)."""
    src = np.ones(max(read // 8, 1))
    dst = np.empty(max(written // 8, 1))
    best = np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        v = src.sum()
        dst.fill(v)
        best = min(best, time.perf_counter() - t0)
    return best


def throughput(problem, name: str, seconds: float) -> dict:
    """Time steps of scheme ``name`` at 0.9 of its stability limit for about ``seconds``.

    ``first_step_s``: the first step, which includes compiling (or loading the cached) kernel.
    """
    stepper = ads.SCHEMES[name].prepare(problem)
    dt = 0.9 * stepper.dt_limit
    c = np.where(problem.active, C0, 0.0)
    t0 = time.perf_counter()
    stepper.step(c, 0.0, dt)  # compile / warm caches
    first = time.perf_counter() - t0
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
    read, written = step_bytes(stepper)
    bound = stream_seconds(read, written)
    return {"scheme": name, "steps": n, "dt_s": dt, "ms_per_step": 1e3 * per_step,
            "cell_updates_per_s": cells / per_step, "sim_s_per_wall_s": dt / per_step,
            "material_cells": cells, "cpu_ms_per_step": 1e3 * cpu / n,
            "cpu_share": cpu / el, "first_step_s": first, "bytes_read_per_step": read,
            "bytes_written_per_step": written, "bandwidth_bound_ms": 1e3 * bound,
            "bandwidth_GB_per_s": (read + written) / bound / 1e9,
            "x_bandwidth_bound": per_step / bound}


def _cli_run(flow: Path, out: Path, scheme: str, t_end: float, env: dict,
             threads: int = 1) -> dict:
    """One ``granseg ads`` process on ``threads`` numba threads: wall and CPU time (s), steps
    and the solver's own time."""
    cmd = [sys.executable, "-m", "granseg.cli", "ads", str(flow), "--diffusivity", str(D),
           "--percolation-length", str(S), "--initial-fines", str(C0), "--t-end", str(t_end),
           "--output", str(out), "--scheme", scheme, "--quiet"]
    env = dict(env, NUMBA_NUM_THREADS=str(threads))
    if threads > 1:  # numba's default layer (OpenMP here), as a user's shell has it
        env.pop("NUMBA_THREADING_LAYER", None)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    import xarray as xr

    with xr.open_dataset(out, decode_times=False) as ds:
        a = dict(ds.attrs)
    return {"scheme": scheme, "threads": threads, "row_tiles": a.get("row_tiles", 1),
            "threading_layer": env.get("NUMBA_THREADING_LAYER", "numba default"),
            "t_end_s": t_end, "wall_s": wall,
            "cpu_s": (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime),
            "steps": a["steps"], "dt_s": a["dt_s"], "solver_wall_s": a["wall_time_s"],
            "material_cells": a["material_cells"]}


def cli_main(repeat: int, info: dict) -> int:
    """``--cli``: the lens drum at 0.3 mm through ``granseg ads``: the default scheme on one
    and on two threads against the NumPy paper scheme (one thread: NumPy's loops are serial)."""
    env = dict(os.environ, OMP_NUM_THREADS="1",
               NUMBA_THREADING_LAYER=os.environ.get("NUMBA_THREADING_LAYER", "workqueue"))
    paper, default = "liu-lax-wendroff-numpy", ads.DEFAULT_SCHEME
    runs = [(default, 1), (default, 2), (paper, 1)]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        flow = Path(tmp) / "lens_drum_0.3mm.nc"
        from granseg import io

        io.write_netcdf(analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=500,
                                           ny=500), flow)
        out = Path(tmp) / "out.nc"
        for th in (1, 2):  # fill the numba cache
            _cli_run(flow, out, default, 1e-5, env, th)
        for _ in range(repeat):  # alternate, so all see the same machine load
            for scheme, th in runs:
                rows.append({"case": "cli-1s", **_cli_run(flow, out, scheme, 1.0, env, th)})
            for th in (1, 2):  # one step: start-up, imports, set-up, loading the kernels
                rows.append({"case": "cli-fixed", **_cli_run(flow, out, default, 1e-5, env,
                                                            th)})
        cold = dict(env, NUMBA_CACHE_DIR=str(Path(tmp) / "numba-cache"))
        rows.append({"case": "cli-fixed-cold-cache",
                     **_cli_run(flow, out, default, 1e-5, cold)})
    for r in rows:
        r.update(grid="500x500", **info)
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / "ads_cli.csv"
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)

    def med(case, scheme, th, key):
        return statistics.median(r[key] for r in rows if r["case"] == case
                                 and r["scheme"] == scheme and r["threads"] == th)

    cold = next(r for r in rows if r["case"] == "cli-fixed-cold-cache")
    print(f"machine: {info['platform']}, {info['cpu_count']} CPUs, numba {info['numba']}, "
          f"git {info['git_revision']}; granseg ads, lens drum 500x500 (0.3 mm), t_end = 1 s, "
          f"medians of {repeat} alternating runs")
    p_wall, p_cpu = med("cli-1s", paper, 1, "wall_s"), med("cli-1s", paper, 1, "cpu_s")
    for scheme, th in runs:
        r = next(r for r in rows if r["case"] == "cli-1s" and r["scheme"] == scheme
                 and r["threads"] == th)
        wall, cpu = med("cli-1s", scheme, th, "wall_s"), med("cli-1s", scheme, th, "cpu_s")
        line = (f"  {scheme:<24} {th} thread{'s' if th > 1 else ' '} ({r['row_tiles']} tiles, "
                f"{r['threading_layer']}): wall {wall:6.2f} s  CPU {cpu:6.2f} s  "
                f"{r['steps']} steps")
        if scheme != paper:
            fixed = med("cli-fixed", scheme, th, "wall_s")
            line += (f"; {paper} / this: wall {p_wall / wall:.2f}x, CPU {p_cpu / cpu:.2f}x; "
                     f"fixed part (one-step run) {fixed:.2f} s, marching {wall - fixed:.2f} s")
        print(line)
    print(f"  with an empty numba cache the one-step run takes {cold['wall_s']:.2f} s "
          f"(compiling {cold['wall_s'] - med('cli-fixed', default, 1, 'wall_s'):.2f} s)")
    print(f"written {path}")
    return 0


def hopper_main(args, info: dict) -> int:
    """``--hopper``: the moving-material step, NumPy form vs compiled, on one hopper flow."""
    from granseg import hopper_ads
    from granseg.ads.solver import SAFETY
    from granseg.ads.stepping import march

    flow = hopper_ads.open_flow(args.hopper_flow)
    if args.refine > 1:
        flow = hopper_ads.refine_flow(flow, args.refine)
    f = as_flow(hopper_ads.section_flow(flow, "axisymmetric"))
    box = crop(f, material_box(f, 0.5))
    t0 = time.perf_counter()
    problem, _ = build_problem(box, D=2.5e-6, S=2e-3, shear="dvx_dy", threshold=0.5)
    setup = time.perf_counter() - t0
    sch = ads.SCHEMES[ads.DEFAULT_SCHEME]
    runs = {}
    for form in ("step_reference", "step"):
        st = sch.prepare(problem)
        c = np.where(problem.active & (box.material_fraction[0] >= 0.5), 0.1, 0.0)
        st.step(c.copy(), 0.0, 1e-9 * st.dt_limit)  # compile / load the cached kernels
        st = sch.prepare(problem)
        runs[form] = {"stepper": st, "c": c, "t": 0.0, "steps": 0, "wall": 0.0, "cpu": 0.0,
                      "step": getattr(st, form)}
    dt = SAFETY * runs["step"]["stepper"].dt_limit
    halts = problem.times[(problem.times > 0) & (problem.times < args.t_end)]
    edges = list(np.arange(args.block, args.t_end, args.block)) + [args.t_end]
    for stop in edges:  # alternate in blocks: both forms see the same machine load
        for r in runs.values():
            st = r["stepper"]
            st.step = r["step"]
            t0, p0 = time.perf_counter(), time.process_time()
            n = sum(1 for _ in march(st, r["c"], t0=r["t"], t_end=stop, dt=dt,
                                     stops=np.union1d(halts, [stop])))
            r["wall"] += time.perf_counter() - t0
            r["cpu"] += time.process_time() - p0
            r["t"], r["steps"] = stop, r["steps"] + n
    a, b = runs["step_reference"], runs["step"]
    diff = max(float(np.max(np.abs(a["stepper"].q - b["stepper"].q))),
               float(np.max(np.abs(a["stepper"].m - b["stepper"].m))),
               abs(a["stepper"].discharged_q - b["stepper"].discharged_q),
               abs(a["stepper"].discharged_m - b["stepper"].discharged_m))
    rows = []
    for form, r in runs.items():
        rows.append({"case": "hopper-step", "form": form, "flow": str(args.hopper_flow),
                     "refine": args.refine, "grid": "x".join(map(str, problem.active.shape)),
                     "material_cells": int(problem.active.sum()), "t_end_s": args.t_end,
                     "steps": r["steps"], "dt_s": dt, "wall_s": r["wall"], "cpu_s": r["cpu"],
                     "ms_per_step": 1e3 * r["wall"] / r["steps"],
                     "cpu_ms_per_step": 1e3 * r["cpu"] / r["steps"],
                     "speedup_wall": a["wall"] / r["wall"], "speedup_cpu": a["cpu"] / r["cpu"],
                     "max_abs_diff_to_reference": diff, "setup_s": setup, **info})
    RESULTS.mkdir(parents=True, exist_ok=True)
    out = RESULTS / "ads_hopper.csv"
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"machine: {info['platform']}, {info['cpu_count']} CPUs, numba {info['numba']}, "
          f"git {info['git_revision']}; hopper {args.hopper_flow} refined {args.refine}x, "
          f"grid {rows[0]['grid']}, {rows[0]['material_cells']} material cells, "
          f"t = 0..{args.t_end:g} s, {b['steps']} steps of {1e3 * dt:.4g} ms")
    print(f"{'form':<16}{'wall s':>9}{'CPU s':>9}{'ms/step':>10}{'CPU ms/step':>13}"
          f"{'x wall':>8}{'x CPU':>8}")
    for r in rows:
        print(f"{r['form']:<16}{r['wall_s']:>9.2f}{r['cpu_s']:>9.2f}{r['ms_per_step']:>10.3f}"
              f"{r['cpu_ms_per_step']:>13.3f}{r['speedup_wall']:>8.2f}{r['speedup_cpu']:>8.2f}")
    print(f"largest difference of the states (q, m, discharged): {diff:.3g}"
          + (" (the same to the last bit)" if diff == 0 else ""))
    print(f"written {out}")
    return 0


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
    ap.add_argument("--cli", action="store_true",
                    help="time granseg ads on the lens drum at 0.3 mm, default vs the NumPy "
                    "paper scheme")
    ap.add_argument("--repeat", type=int, default=2, help="--cli: runs per scheme")
    ap.add_argument("--hopper", action="store_true",
                    help="time the moving-material (hopper) step, NumPy form vs compiled")
    ap.add_argument("--hopper-flow", type=Path, default=Path("results/hopper55/flow/fields.nc"),
                    help="--hopper: the hopper flow file")
    ap.add_argument("--refine", type=int, default=1, help="--hopper: grid refinement factor")
    ap.add_argument("--t-end", type=float, default=1.0, help="--hopper: simulated time, s")
    ap.add_argument("--block", type=float, default=0.25,
                    help="--hopper: simulated seconds per alternating block")
    args = ap.parse_args(argv)
    if args.quick:
        args.n, args.seconds = 128, 1.0
    info = machine()
    if args.cli:
        return cli_main(args.repeat, info)
    if args.hopper:
        return hopper_main(args, info)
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
          f"{'sim s/wall s':>14}{'x numpy/step':>14}{'x numpy/sim s':>15}{'(CPU)':>8}"
          f"{'bound ms':>10}{'x bound':>9}{'1st step s':>12}")
    for r in rows:
        if r["case"] == "throughput":
            print(f"{r['scheme']:<24}{r['ms_per_step']:>10.3f}{r['cpu_ms_per_step']:>9.3f}"
                  f"{1e3 * r['dt_s']:>10.4f}"
                  f"{r['cell_updates_per_s'] / 1e6:>13.1f}{r['sim_s_per_wall_s']:>14.4f}"
                  f"{r['speedup_vs_numpy_paper_per_step']:>14.1f}"
                  f"{r['speedup_vs_numpy_paper_per_sim_s']:>15.1f}"
                  f"{r['cpu_speedup_vs_numpy_paper_per_sim_s']:>8.1f}"
                  f"{r['bandwidth_bound_ms']:>10.3f}{r['x_bandwidth_bound']:>9.1f}"
                  f"{r['first_step_s']:>12.3f}")
    bw = [r["bandwidth_GB_per_s"] for r in rows if r["case"] == "throughput"]
    print(f"bandwidth bound: one streaming pass over each step's bytes, {min(bw):.1f}-"
          f"{max(bw):.1f} GB/s measured in this run")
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
