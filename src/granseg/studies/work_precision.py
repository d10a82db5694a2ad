"""Work-precision studies: error against run time for the ADS schemes and the FEM drum levels.

ADS on exact solutions. Each scheme on a series of grids for the steady logistic profile and the
Gray-Thornton shocks of :mod:`granseg.ads.verification` (their docstrings state the exact
solutions); the error is the mean absolute difference to the exact cell averages, the observed
order the slope of a least-squares fit of ``log(error)`` against ``log(1/h)``.

ADS on the lens drum. The thin-layer drum field (:func:`granseg.flows.analytic.lens_drum`) on
``n x n`` grids; every scheme runs the same physical problem to the same time ``t_end``. The
error of a run is the mean over the coarse material cells of ``|c - R c_ref|``, ``R`` the
block average of a reference run on a grid ``k`` times finer (``k`` an integer, so blocks nest
exactly) over the reference's material cells. Two references are used so that neither scheme is
favoured by its own reference: the default scheme and the paper's scheme, both on the finest
grid. :func:`equal_time_ratio` interpolates ``log(error)`` against ``log(wall time)`` piecewise
linearly per scheme and returns the ratio of two schemes' errors at equal wall times.

FEM drum. :func:`granseg.fem.drum.solve_drum` at a series of element sizes; velocity error against
the finest level by the paper's Table 1 metric (``mean |u_c - u_f| / mean |u_f|`` of the surface
speed at 10 stations, :func:`granseg.studies.mesh_convergence.averaged_difference`) and by the
relative L2 norm of the velocity field exported to one common contract grid (cells that are material
at both levels); then the ADS steady state on each level's export (same grid, default scheme,
implicit steady solver) and the mean absolute difference of its centre-line c_s profile to the
finest level's, on common depths ``delta / R0``.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

from .. import io as gio
from ..ads import DEFAULT_SCHEME, solve, verification
from ..flows import analytic
from ..progress import members, report
from .common import Timer, label, scheme_names, warm_up
from .mesh_convergence import averaged_difference

PAPER_SCHEME = "liu-lax-wendroff"

#: Exact-solution cases of the ADS study: name -> function(scheme, ny) -> result dict.
EXACT_CASES = {
    "steady-logistic": verification.steady_logistic,
    "gray-thornton": verification.gray_thornton,
}

#: Estimated cost (s) of one run with ``n`` cells across, for the progress weights only: the
#: steady layer marches to steady (cost ~ n^2.5; 1.9 s at 64 and 10.8 s at 128 cells with the
#: default scheme, 9.5-20 s at 128 with the others), the Gray-Thornton front runs a fixed time
#: (0.1-0.3 s at 128); a lens-drum run is cells times steps (4-6 s at 384 cells across)
#: [measured, one core]. The exact-solution part is 5-8 times the drum part.
RUN_COST = {
    "steady-logistic": lambda n: 8e-5 * n**2.5,
    "gray-thornton": lambda n: 0.02 + 1e-5 * n**2,
    "lens-drum": lambda n: 8e-8 * n**3,
}


def ads_exact_cost(grids, schemes, measured=None) -> float:
    """Estimated seconds of :func:`ads_exact_rows` (:data:`RUN_COST`), but for the runs in
    ``measured``."""
    measured = measured or {}
    return sum(RUN_COST[case](n) for s in schemes for case in EXACT_CASES for n in grids
               if (label(s), case, n) not in measured)


def ads_drum_cost(grids, reference_grid: int, schemes, references=None) -> float:
    """Estimated seconds of :func:`ads_drum_rows` (:data:`RUN_COST`)."""
    refs = DRUM_REFERENCES if references is None else references
    cost = RUN_COST["lens-drum"]
    return len(refs) * cost(reference_grid) + len(list(schemes)) * sum(cost(n) for n in grids)


def fit_order(resolutions, errors) -> float:
    """Slope of ``log(error)`` against ``log(resolution)`` (cells per length), least squares."""
    n, e = np.asarray(resolutions, float), np.asarray(errors, float)
    ok = np.isfinite(e) & (e > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(-np.polyfit(np.log(n[ok]), np.log(e[ok]), 1)[0])


#: The verification case (:data:`granseg.ads.verification.CASES`) of each exact case: the same
#: function with the same arguments, so its rows are this study's runs.
VERIFICATION_CASES = {"steady-logistic": "steady-logistic", "gray-thornton": "gray-thornton-shocks"}


def verification_runs(rows) -> dict:
    """The runs of the ADS verification table (rows of ``results/verification/ads.csv``, as
    read) that are exact cases of this study: ``{(scheme, case, n): row}``."""
    case_of = {v: k for k, v in VERIFICATION_CASES.items()}
    out = {}
    for r in rows:
        case, (n, _, width) = case_of.get(r["case"]), r["grid"].partition("x")
        if case is None or width != "2" or not r.get("cpu_time_s") or r["error"] in ("", "nan"):
            continue
        out[(r["scheme"], case, int(n))] = r
    return out


def ads_exact_rows(grids, schemes, progress=None, measured=None) -> list[dict]:
    """Rows ``case, scheme, resolution, error, observed_order, wall_time_s, cpu_time_s, ...``;
    ``progress`` (a :class:`granseg.progress.Progress`) hears each run. ``measured``
    (:func:`verification_runs`) holds runs the ADS verification made and timed: those are
    taken from it (``timed_by`` says which job timed a row), the others run here."""
    measured = measured or {}
    runs = [(scheme, case, n) for scheme in schemes for case in EXACT_CASES for n in grids]
    todo = [(s, case, n) for s, case, n in runs if (label(s), case, n) not in measured]
    warm_up({s for s, *_ in todo})
    parts = iter(members(progress, [RUN_COST[case](n) for _, case, n in todo],
                         [f"{case}, {label(s)}, n = {n}" for s, case, n in todo]))
    rows = []
    for scheme in schemes:
        for case, fn in EXACT_CASES.items():
            part = []
            for n in grids:
                known = measured.get((label(scheme), case, n))
                if known is not None:
                    r = {k: float(known[k]) for k in ("error", "mass_error", "min_c", "max_c",
                                                       "wall_time_s", "cpu_time_s")}
                    timed_by = "ADS verification"
                else:
                    run = next(parts)
                    # the steady layer reports as it goes (its largest runs are ~10 % of the
                    # study)
                    kw = {"progress": run} if case == "steady-logistic" and run is not None else {}
                    with Timer() as tm:
                        r = fn(scheme, n, **kw)
                    r.update(wall_time_s=tm.wall_s, cpu_time_s=tm.cpu_s)
                    timed_by = "work-precision study"
                    report(run, 1.0, f"error {r['error']:.3g}")
                part.append({
                    "case": case, "scheme": label(scheme), "resolution": n,
                    "resolution_kind": "cells across the layer", "error": r["error"],
                    "error_kind": "mean |c - exact cell average|",
                    "mass_error": r["mass_error"], "min_c": r["min_c"], "max_c": r["max_c"],
                    "wall_time_s": r["wall_time_s"], "cpu_time_s": r["cpu_time_s"],
                    "timed_by": timed_by,
                })
            order = fit_order(grids, [r["error"] for r in part])
            for r in part:
                r["observed_order"] = order
            rows += part
    return rows


def drum_run(n: int, scheme, *, radius: float, delta0: float, omega: float, diffusivity: float,
             percolation_length: float, initial_fines: float, t_end: float, progress=None):
    """One ADS run of the lens drum on an ``n x n`` grid: final field, attributes, times."""
    flow = analytic.lens_drum(radius=radius, delta0=delta0, omega=omega, nx=n, ny=n)
    flow = gio_flow(flow)
    with Timer() as tm:
        ds = solve(flow, diffusivity=diffusivity, percolation_length=percolation_length,
                   initial_fines=initial_fines, t_end=t_end, scheme=scheme, progress=progress)
    c = ds["concentration_small"].isel(time=-1).values
    return c, dict(ds.attrs), tm


def gio_flow(ds):
    """The validated FlowField of an in-memory contract dataset (one validation per grid)."""
    from ..ads.solver import as_flow

    return as_flow(ds)


def restrict(c_fine: np.ndarray, k: int) -> np.ndarray:
    """Block average over ``k x k`` blocks of the finite (material) cells; NaN for none."""
    ny, nx = c_fine.shape
    b = c_fine.reshape(ny // k, k, nx // k, k)
    ok = np.isfinite(b)
    cnt = ok.sum(axis=(1, 3))
    tot = np.where(ok, b, 0.0).sum(axis=(1, 3))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(cnt > 0, tot / np.where(cnt > 0, cnt, 1), np.nan)


def field_error(c: np.ndarray, c_ref: np.ndarray) -> float:
    """Mean ``|c - R c_ref|`` over cells that are material on both grids."""
    k = c_ref.shape[0] // c.shape[0]
    if k * c.shape[0] != c_ref.shape[0] or k * c.shape[1] != c_ref.shape[1]:
        raise ValueError(f"reference grid {c_ref.shape} is not a multiple of {c.shape}")
    r = restrict(c_ref, k)
    both = np.isfinite(c) & np.isfinite(r)
    return float(np.mean(np.abs(c[both] - r[both])))


#: References of the drum study: the default scheme, the paper's scheme and a different
#: limiter, each on the reference grid.
DRUM_REFERENCES = (DEFAULT_SCHEME, PAPER_SCHEME, "muscl-minmod")


def ads_drum_rows(grids, reference_grid: int, schemes, *, references=DRUM_REFERENCES,
                  progress=None, timing_processes: int = 1, **problem) -> list[dict]:
    """Every scheme on every grid of the lens drum, errors against each reference run.

    ``problem`` holds ``radius, delta0, omega, diffusivity, percolation_length, initial_fines,
    t_end`` (SI). Rows: ``case=lens-drum, scheme, resolution (cells across the diameter),
    error`` (against the default-scheme reference), ``error_vs_<reference>`` for each reference,
    mass change, clipped nodes, wall and CPU time; the reference runs themselves are rows with
    ``role=reference``. ``error_lower_bound_conservation = c0 |fines relative change|`` bounds
    the error against *any* conservative solution from below (the exact solution keeps the
    fines volume of the closed drum, and ``mean |c - c*| >= |mean c - mean c*|`` on the run's
    own material cells), so it needs no reference. ``progress`` (a
    :class:`granseg.progress.Progress`) hears each run, weighted by cells times steps (n^3,
    :data:`RUN_COST`).

    ``timing_processes`` > 1: the study runs are timed again in ``timing_processes - 1`` fresh
    Python processes, one after the other (:func:`fresh_process_times`), and a row's
    ``wall_time_s`` and ``cpu_time_s`` are the medians over all its timings
    (``timing_processes``; ``wall_time_s_min``, ``wall_time_s_max`` their range). One timing is
    not enough: the same run takes up to 1.5 times as long in one process as in another, while
    repeats within a process agree to a few per cent [measured: the paper's scheme on 96^2,
    0.024-0.038 s in six processes]. Each timed run must end in the field whose error is
    reported (SHA-1 of the final field), else RuntimeError.
    """
    for n in grids:
        if reference_grid % n:
            raise ValueError(f"reference grid {reference_grid} is not a multiple of grid {n}")
    warm_up(set(schemes) | set(references))
    runs = [(ref, reference_grid) for ref in references] + [(s, n) for s in schemes
                                                              for n in grids]
    parts = iter(members(progress, [RUN_COST["lens-drum"](n) for _, n in runs],
                         [f"lens drum, {label(s)}, n = {n}" for s, n in runs]))
    refs = {}
    rows = []
    for ref in references:
        c, attrs, tm = drum_run(reference_grid, ref, progress=next(parts), **problem)
        refs[label(ref)] = c
        rows.append(_drum_row(ref, reference_grid, attrs, tm, role="reference"))
    study, digests = [], []
    for scheme in schemes:
        part = []
        for n in grids:
            c, attrs, tm = drum_run(n, scheme, progress=next(parts), **problem)
            digests.append(field_digest(c))
            row = _drum_row(scheme, n, attrs, tm, role="study")
            row["error_lower_bound_conservation"] = problem["initial_fines"] * abs(
                float(attrs["fines_relative_change"]))
            for name, cr in refs.items():
                row[f"error_vs_{name}"] = field_error(c, cr)
            row["error"] = row[f"error_vs_{label(references[0])}"]
            part.append(row)
        for name in refs:
            order = fit_order(grids, [r[f"error_vs_{name}"] for r in part])
            for r in part:
                r[f"observed_order_vs_{name}"] = order
        for r in part:
            r["observed_order"] = r[f"observed_order_vs_{label(references[0])}"]
        rows += part
        study += part
    if timing_processes > 1:
        runs = [(s, n) for s in schemes for n in grids]
        more = fresh_process_times(runs, problem, timing_processes - 1, digests)
        for i, r in enumerate(study):
            walls = [r["wall_time_s"]] + [m[i][0] for m in more]
            cpus = [r["cpu_time_s"]] + [m[i][1] for m in more]
            r.update(wall_time_s=float(np.median(walls)), cpu_time_s=float(np.median(cpus)),
                     timing_processes=len(walls), wall_time_s_min=min(walls),
                     wall_time_s_max=max(walls))
    return rows


def field_digest(c: np.ndarray) -> str:
    """SHA-1 of a final concentration field (NaN outside the material included)."""
    return hashlib.sha1(np.ascontiguousarray(c).tobytes()).hexdigest()


def drum_times(runs, problem) -> list[tuple[float, float, str]]:
    """``(wall s, cpu s, field digest)`` of each lens-drum run ``(scheme, n)`` of ``runs``, in
    order, after a warm-up of the schemes (:func:`drum_run`; ``problem`` its keywords): each
    scheme once on the smallest grid too, and the sparse solver of the flux projection
    (:func:`granseg.sparse.warm_up`), as the study's references run before its runs: a
    process's first PARDISO factorisation costs 20-30 ms more, which its first run on a grid of
    600 cells or more would pay (the 48^2 drum: 0.011-0.049 s in five processes, median 0.034,
    in a full run of 8a75daa)."""
    from .. import sparse

    warm_up({s for s, _ in runs})
    sparse.warm_up()
    for s in dict.fromkeys(s for s, _ in runs):
        drum_run(min(n for _, n in runs), s, **problem)
    out = []
    for s, n in runs:
        c, _, tm = drum_run(n, s, **problem)
        out.append((tm.wall_s, tm.cpu_s, field_digest(c)))
    return out


def fresh_process_times(runs, problem, processes: int, digests=None) -> list[list]:
    """:func:`drum_times` of ``runs`` in ``processes`` fresh Python processes, one after the
    other (the environment, and so the thread settings, inherited); a list of ``(wall, cpu)``
    per run for each process. With ``digests`` (one per run) a process whose field differs
    raises RuntimeError."""
    payload = json.dumps({"runs": [(label(s), int(n)) for s, n in runs],
                          "problem": {k: float(v) for k, v in problem.items()}})
    src = str(Path(__file__).resolve().parents[2])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [src] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    code = "from granseg.studies.work_precision import _timing_main; _timing_main()"
    out = []
    for k in range(processes):
        res = subprocess.run([sys.executable, "-c", code], input=payload, text=True,
                             capture_output=True, env=env, check=False)
        lines = res.stdout.strip().splitlines()
        if res.returncode != 0 or not lines:
            last = (res.stderr.strip().splitlines() or ["no output"])[-1]
            raise RuntimeError(f"timing process {k + 1} of {processes} failed: {last}")
        times = json.loads(lines[-1])
        if len(times) != len(runs):
            raise RuntimeError(f"timing process {k + 1}: {len(times)} runs, not {len(runs)}")
        if digests is not None:
            for (s, n), (_, _, d), d0 in zip(runs, times, digests, strict=True):
                if d != d0:
                    raise RuntimeError(f"timing process {k + 1}: {label(s)} on {n}^2 ended in "
                                       f"another field than the run whose error is reported")
        out.append([(w, c) for w, c, _ in times])
    return out


def _timing_main() -> None:
    """Entry of a timing process: runs and problem as JSON on stdin, times on stdout."""
    spec = json.load(sys.stdin)
    schemes = {label(s): s for s in scheme_names()}  # the registered ones and the variant
    runs = [(schemes[s], n) for s, n in spec["runs"]]
    print(json.dumps(drum_times(runs, spec["problem"])))


def _drum_row(scheme, n, attrs, tm, role):
    return {
        "case": "lens-drum", "scheme": label(scheme), "resolution": n,
        "resolution_kind": "cells across the diameter", "role": role,
        "error_kind": "mean |c - block average of the reference| at t_end",
        "mass_error": attrs["fines_relative_change"],
        "clipped_nodes": (attrs["clipped_nodes_below_0"] + attrs["clipped_nodes_above_1"]
                          if "clipped_nodes_below_0" in attrs else None),
        "steps": attrs["steps"], "dt_s": attrs["dt_s"],
        "wall_time_s": tm.wall_s, "cpu_time_s": tm.cpu_s, "timed_by": "work-precision study",
    }


def _log_interp(rows, key, time_key):
    pts = sorted((float(r[time_key]), float(r[key])) for r in rows
                 if float(r[key]) > 0 and float(r[time_key]) > 0)
    t = np.log([p[0] for p in pts])
    e = np.log([p[1] for p in pts])
    return t, e


def equal_time_ratio(rows, scheme_a=DEFAULT_SCHEME, scheme_b=PAPER_SCHEME, *, key="error",
                     time_key="wall_time_s", case="lens-drum", samples: int = 16,
                     key_b: str | None = None, target: float = 0.1) -> dict:
    """Ratio ``error_a / error_b`` of two schemes at equal run time.

    Each scheme's points ``(log time, log error)`` (sorted by time) are interpolated piecewise
    linearly; the ratio is evaluated at ``samples`` log-spaced times in the overlap of the two
    time ranges. With no overlap, both series are fitted by power laws ``error ~ time^p`` and the
    ratio is evaluated at the geometric mean of the two ranges (``extrapolated=True``).
    ``key_b`` (default ``key``) is the error column of ``scheme_b``. ``share_at_target`` is
    the share of the sampled times with ratio <= ``target`` and ``target_from_s`` the earliest
    sampled time from which on every ratio is <= ``target`` (NaN if none).
    """
    sel = [r for r in rows if r["case"] == case and r.get("role", "study") == "study"]
    ta, ea = _log_interp([r for r in sel if r["scheme"] == scheme_a], key, time_key)
    tb, eb = _log_interp([r for r in sel if r["scheme"] == scheme_b], key_b or key, time_key)
    if ta.size < 2 or tb.size < 2:
        return {"ratio_min": np.nan, "ratio_median": np.nan, "ratio_max": np.nan,
                "extrapolated": False, "overlap_s": (np.nan, np.nan),
                "share_at_target": np.nan, "target_from_s": np.nan}
    lo, hi = max(ta[0], tb[0]), min(ta[-1], tb[-1])
    if hi > lo:
        ts = np.linspace(lo, hi, samples)
        ratio = np.exp(np.interp(ts, ta, ea) - np.interp(ts, tb, eb))
        extrap = False
    else:
        pa, pb = np.polyfit(ta, ea, 1), np.polyfit(tb, eb, 1)
        ts = np.array([0.25 * (ta[0] + ta[-1] + tb[0] + tb[-1])])
        ratio = np.exp(np.polyval(pa, ts) - np.polyval(pb, ts))
        extrap = True
    ok = ratio <= target
    tail = np.nonzero(~ok)[0]
    start = 0 if tail.size == 0 else tail[-1] + 1
    return {"ratio_min": float(ratio.min()), "ratio_median": float(np.median(ratio)),
            "ratio_max": float(ratio.max()), "extrapolated": extrap,
            "overlap_s": (float(np.exp(ts[0])), float(np.exp(ts[-1]))),
            "share_at_target": float(ok.mean()),
            "target_from_s": float(np.exp(ts[start])) if start < ts.size else np.nan}


def ratio_rows(rows, schemes_b=(PAPER_SCHEME,), references=DRUM_REFERENCES):
    """Equal-wall-time (and equal-CPU-time) ratios default / other for each reference."""
    out = []
    for b in schemes_b:
        for ref in references:
            for time_key in ("wall_time_s", "cpu_time_s"):
                r = equal_time_ratio(rows, DEFAULT_SCHEME, label(b), key=f"error_vs_{ref}",
                                     time_key=time_key)
                out.append(_ratio_row(b, ref, time_key, r))
        # reference-free: the default's error against its reference over the paper scheme's
        # conservation lower bound (a ratio that can only overstate the default's error share)
        for time_key in ("wall_time_s", "cpu_time_s"):
            r = equal_time_ratio(rows, DEFAULT_SCHEME, label(b), key=f"error_vs_{references[0]}",
                                 key_b="error_lower_bound_conservation", time_key=time_key)
            out.append(_ratio_row(b, f"{references[0]} / conservation bound of {label(b)}",
                                  time_key, r))
    return out


def _ratio_row(b, ref, time_key, r):
    return {"case": "lens-drum", "scheme": f"{DEFAULT_SCHEME} / {label(b)}", "reference": ref,
            "time": time_key, **{k: v for k, v in r.items() if k != "overlap_s"},
            "time_from_s": r["overlap_s"][0], "time_to_s": r["overlap_s"][1]}


# ----------------------------------------------------------------------------------------------
# FEM drum levels
# ----------------------------------------------------------------------------------------------


def fem_levels(sizes, *, base=None, grid_spacing: float = 2.5e-3, diffusivity: float,
               percolation_length: float, initial_fines: float, steady_tol: float = 1e-3,
               n_points: int = 10, progress=None) -> tuple[list[dict], dict]:
    """The FEM drum at each element size of ``sizes`` (m), errors against the finest.

    ``progress`` (a :class:`granseg.progress.Progress`) hears each level's drum solve, weighted
    by its element count (~ 1/h^2).

    Returns the rows (``case=fem-drum``, ``mesh_level``, ``resolution`` = element size in m,
    elements, the Table 1 metric ``error`` and ``velocity_l2_rel`` against the finest level,
    FEM wall time, ADS centre-line ``profile_error``, ADS wall time) and the centre-line
    profiles ``{size: (delta_over_R0, c)}``.
    """
    from ..fem import drum as fd
    from ..plotting.profiles import centre_line

    base = base or fd.DrumParameters()
    sizes = sorted((float(h) for h in sizes), reverse=True)
    levels = []
    parts = members(progress, [h**-2 for h in sizes],
                    [f"level {k + 1} of {len(sizes)}, h = {h:g} m" for k, h in enumerate(sizes)])
    with tempfile.TemporaryDirectory() as tmp:
        for k, h in enumerate(sizes):
            p = replace(base, size_surface=h, warm_start_size=None)
            with Timer() as tm:
                sol = fd.solve_drum(p, progress=parts[k])
            prof = fd.surface_profile(sol, n_stations=41)
            t, n, mid, L, s, _ = fd.surface_frame(sol)
            xs = np.linspace(-0.9 * L, 0.9 * L, n_points)
            us = np.interp(xs, prof["x"], prof["u_s"])
            path = Path(tmp) / f"level{k}.nc"
            fd.write_outputs(sol, path, Path(tmp) / f"l{k}.vtu", Path(tmp) / f"l{k}.json",
                             grid_spacing=grid_spacing)
            flow = gio.load_flow(path)
            with Timer() as ta:
                ds = solve(flow, diffusivity=diffusivity, percolation_length=percolation_length,
                           initial_fines=initial_fines, t_end=1.0, steady_tol=steady_tol,
                           steady_solver="implicit")
            d, c, _ = centre_line(ds, p.radius)
            levels.append({"size": h, "elements": sol.drum.elements, "u_s": us,
                           "flow": flow, "profile": (d, c), "fem": tm, "ads": ta,
                           "newton": sol.history["newton_total"],
                           "delta0": float(np.nanmax(prof["delta"])),
                           "steady": ds.attrs["steady_time_s"]})
    fine = levels[-1]
    mf = fine["flow"].material_fraction[0] >= 0.5
    rows = []
    for k, lv in enumerate(levels):
        m = (lv["flow"].material_fraction[0] >= 0.5) & mf
        du = np.hypot(lv["flow"].velocity_x[0] - fine["flow"].velocity_x[0],
                      lv["flow"].velocity_y[0] - fine["flow"].velocity_y[0])
        uf = np.hypot(fine["flow"].velocity_x[0], fine["flow"].velocity_y[0])
        l2 = float(np.sqrt(np.sum(du[m] ** 2) / np.sum(uf[m] ** 2)))
        table1 = averaged_difference(lv["u_s"], fine["u_s"])
        depth = np.linspace(-0.95, -0.02, 48)
        ca = np.interp(depth, lv["profile"][0][::-1], lv["profile"][1][::-1])
        cf = np.interp(depth, fine["profile"][0][::-1], fine["profile"][1][::-1])
        rows.append({
            "case": "fem-drum", "scheme": "taylor-hood-p2p1", "mesh_level": k,
            "resolution": lv["size"], "resolution_kind": "element size at the surface, m",
            "elements": lv["elements"], "role": "reference" if lv is fine else "study",
            "error": table1,
            "error_kind": "Table 1: mean |u_s - u_s,finest| / mean |u_s,finest|, 10 stations",
            "velocity_l2_rel": l2, "delta0_m": lv["delta0"], "newton_iterations": lv["newton"],
            "wall_time_s": lv["fem"].wall_s, "cpu_time_s": lv["fem"].cpu_s,
            "profile_error": float(np.mean(np.abs(ca - cf))),
            "profile_error_kind": "mean |c_s - c_s,finest| on the centre line (ADS implicit "
            f"steady, {fine['flow'].shape[1]}x{fine['flow'].shape[0]} grid)",
            "centreline_max_c": float(np.max(lv["profile"][1])),
            "ads_wall_time_s": lv["ads"].wall_s,
        })
    profiles = {lv["size"]: lv["profile"] for lv in levels}
    return rows, profiles
