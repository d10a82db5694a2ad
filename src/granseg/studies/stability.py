"""Stability map: stiff and extreme cases of the ADS and FEM solvers, one run per row.

Every case is a real run; a row records whether the result is bounded (all material values in
[0, 1]; for the paper's scheme, which clips, also how many nodes it clipped), conservative
(relative change of the fines volume below :data:`CONSERVATION_TOL`), converged (the steady
state reached when one is asked for, or the FEM free surface steady), the time to solution and,
for a run that stops, the error class and its message (the failure mode).

ADS cases (default scheme and the paper's scheme side by side):

* Peclet number ``Pe = S gamma h / D`` from 0.1 to 1e4 and ``D = 0`` on the closed sheared layer,
  with the error to the exact logistic profile (``D > 0``);
* very strong percolation (S times 10 and 100) and initial fines 0.01, 0.5, 0.99 on the lens drum;
* a velocity field with a shear discontinuity (a slip plane: ``v_x`` jumps at mid-height);
* under-resolved drum grids (flowing layer about one cell thick);
* a hand-fixed step of 0.5, 0.9 and 1.1 times the stability limit, through :func:`solve` (which
  rejects 1.1) and forced past that guard with the stepper itself, to show what the guard
  prevents.

FEM cases (drum, coarse meshes): regularisation lambda towards the rigid-plastic limit, friction
angles 5-45 deg, cohesion 0 vs cohesive, Froude numbers ``omega^2 R / g`` from 1e-5 to 1e-2,
coarse meshes and large pseudo-time steps (CFL), with Newton iteration counts.
"""

from __future__ import annotations

import numpy as np

from ..ads import DEFAULT_SCHEME, solve
from ..ads import schemes as _schemes
from ..ads.problem import build_problem
from ..ads.solver import as_flow, initial_state
from ..ads.stepping import march
from ..ads.verification import LAYER, _logistic_cell_average
from ..errors import GransegError
from ..flows import analytic
from ..progress import report
from .common import Timer, label, warm_up

PAPER_SCHEME = "liu-lax-wendroff"
#: Relative change of the fines volume below which a run counts as conservative.
CONSERVATION_TOL = 1e-10

#: Lens drum of the map (paper drum, DEM layer thickness), SI units.
DRUM = {"radius": 0.075, "delta0": 14.8e-3, "omega": 0.75, "diffusivity": 16.1e-6,
        "percolation_length": 0.29e-3, "initial_fines": 0.5}


def _row(study, case, parameter, value, scheme, grid, **kw):
    base = {"study": study, "case": case, "parameter": parameter, "value": value,
            "scheme": label(scheme), "grid": grid, "bounded": None, "clipped_nodes": None,
            "conservative": None, "fines_relative_change": None, "converged": None,
            "time_to_solution_s": None, "iterations": None, "error": None,
            "failure_mode": "", "message": ""}
    base.update(kw)
    return base


def _verdict(ds, steady_wanted: bool) -> dict:
    c = ds["concentration_small"].values
    fin = c[np.isfinite(c)]
    attrs = ds.attrs
    clipped = (attrs["clipped_nodes_below_0"] + attrs["clipped_nodes_above_1"]
               if "clipped_nodes_below_0" in attrs else None)
    change = float(attrs["fines_relative_change"])
    return {
        "bounded": bool(fin.size and fin.min() >= 0.0 and fin.max() <= 1.0),
        "clipped_nodes": clipped, "fines_relative_change": change,
        "conservative": abs(change) < CONSERVATION_TOL,
        "converged": (not isinstance(attrs["steady_time_s"], str)) if steady_wanted else None,
        "iterations": int(attrs["steps"]),
        "failure_mode": "" if clipped in (None, 0) else "clipping (bounded only by clipping)",
    }


def _failed(exc) -> dict:
    return {"bounded": False, "conservative": False, "converged": False,
            "failure_mode": type(exc).__name__, "message": str(exc)}


def run_case(study, case, parameter, value, scheme, grid, flow, *, exact=None, **kwargs) -> dict:
    """One :func:`solve` run as a map row; ``exact(c)`` gives an error if a solution is known."""
    with Timer() as tm:
        try:
            ds = solve(flow, scheme=scheme, **kwargs)
        except GransegError as exc:
            ds, out = None, _failed(exc)
    row = _row(study, case, parameter, value, scheme, grid, time_to_solution_s=tm.wall_s)
    if ds is not None:
        out = _verdict(ds, kwargs.get("steady_tol") is not None)
        if exact is not None:
            out["error"] = exact(ds["concentration_small"].isel(time=-1).values)
            if out["error"] > 0.05 and not out["failure_mode"]:
                out["failure_mode"] = "inaccurate (error > 0.05)"
    row.update(out)
    return row


def forced_run(flow, scheme, factor, *, t_end, **coef) -> dict:
    """March with ``factor`` times the scheme's stability limit, past :func:`solve`'s guard.

    Returns ``bounded``, ``failure_mode``, ``message`` (the :class:`StabilityError` of
    :func:`granseg.ads.stepping.march` if it stops the run) and the steps taken.
    """
    flow = as_flow(flow)
    problem, _ = build_problem(flow, D=coef["diffusivity"], S=coef["percolation_length"],
                               shear="dvx_dy", threshold=0.5,
                               project=_schemes.get(scheme).uses_projection)
    c, _ = initial_state(coef["initial_fines"], flow, problem.active)
    stepper = _schemes.get(scheme).prepare(problem)
    dt = factor * stepper.dt_limit
    V = np.where(problem.active, problem.grid.V, 0.0)
    q0 = float(np.sum(c * V))
    steps = 0
    try:
        for _, n, _ in march(stepper, c, t0=0.0, t_end=t_end, dt=dt, stops=[]):
            steps = n
    except GransegError as exc:
        return {**_failed(exc), "iterations": steps}
    vals = c[problem.active]
    clipped = getattr(stepper, "clipped_low", 0) + getattr(stepper, "clipped_high", 0)
    change = float(np.sum(c * V)) / q0 - 1.0
    return {"bounded": bool(vals.min() >= 0 and vals.max() <= 1), "iterations": steps,
            "fines_relative_change": change, "conservative": abs(change) < CONSERVATION_TOL,
            "clipped_nodes": clipped if hasattr(stepper, "clipped_low") else None,
            "failure_mode": "clipping (bounded only by clipping)" if clipped else "",
            "message": f"forced dt={dt:.3g} s ({factor:g} x limit {stepper.dt_limit:.3g} s)"}


def _layer_exact(Pe, ny, c0):
    A = (1 - np.exp(-Pe * (1 - c0))) / np.expm1(Pe * c0)
    z = np.arange(ny + 1) / ny
    with np.errstate(over="ignore"):
        return _logistic_cell_average(z[:-1], z[1:], Pe, A)


class _LayerError:
    """Mean ``|c - exact|`` of a layer column against exact cell averages."""

    def __init__(self, exact):
        self.exact = exact

    def __call__(self, c):
        return float(np.mean(np.abs(c[:, 0] - self.exact)))


def ads_rows(*, layer_ny: int = 32, drum_n: int = 32, t_drum: float = 2.0,
             schemes=(DEFAULT_SCHEME, PAPER_SCHEME), peclets=(0.1, 1.0, 10.0, 100.0, 1e3, 1e4),
             under_resolved=(8, 12), percolation_factors=(10.0, 100.0),
             fines=(0.01, 0.5, 0.99), dt_factors=(0.5, 0.9, 1.1),
            forced_factors=(1.1, 3.0), t_layer: float = 10.0, progress=None):
    """ADS rows of the map (see the module docstring). Grid sizes are cells per direction.
    ``progress`` (a :class:`granseg.progress.Progress`) hears each row as an equal share."""
    warm_up(schemes)
    total = len(schemes) * (len(peclets) + 2 + len(percolation_factors) + len(fines)
                            + len(under_resolved) + len(dt_factors) + len(forced_factors))
    rows = _Rows(progress, total)
    h, gam, S, c0 = LAYER["h"], LAYER["gamma"], LAYER["S"], LAYER["c0"]
    layer = analytic.sheared_layer(height=h, length=h / layer_ny, shear_rate=gam, nx=2,
                                   ny=layer_ny)
    for Pe in list(peclets) + [np.inf]:
        D = S * gam * h / Pe
        ex = None
        if np.isfinite(Pe) and Pe <= 700:
            ex = _LayerError(_layer_exact(Pe, layer_ny, c0))
        for s in schemes:
            rows.append(run_case(
                "ads", "peclet (sheared layer, steady)", "Pe = S gamma h / D", Pe, s,
                f"{layer_ny}x2", layer, exact=ex, diffusivity=D, percolation_length=S,
                initial_fines=c0, t_end=t_layer, steady_tol=1e-6))
    # a slip plane: v_x jumps from 0 to gamma h at mid-height (infinite shear rate there)
    slip = analytic.sheared_layer(height=h, length=h / layer_ny, shear_rate=gam, nx=2,
                                  ny=layer_ny)
    y = slip["y"].values
    slip["velocity_x"].values[...] = np.where(y[:, None] > 0.5 * h, gam * h, 0.0) + 0 * slip[
        "velocity_x"].values
    for s in schemes:
        rows.append(run_case(
            "ads", "shear discontinuity (slip plane, layer)", "jump in v_x, m/s", gam * h, s,
            f"{layer_ny}x2", slip, diffusivity=LAYER["D"], percolation_length=S,
            initial_fines=c0, t_end=t_layer, steady_tol=1e-6))
    coef = {k: DRUM[k] for k in ("diffusivity", "percolation_length", "initial_fines")}
    geo = {k: DRUM[k] for k in ("radius", "delta0", "omega")}
    drum = analytic.lens_drum(nx=drum_n, ny=drum_n, **geo)
    drum_flow = as_flow(drum)
    for f in percolation_factors:
        for s in schemes:
            rows.append(run_case(
                "ads", "strong percolation (lens drum)", "S / S_paper", f, s,
                f"{drum_n}x{drum_n}", drum_flow, t_end=t_drum,
                **{**coef, "percolation_length": f * coef["percolation_length"]}))
    for c in fines:
        for s in schemes:
            rows.append(run_case(
                "ads", "initial fines (lens drum)", "c0", c, s, f"{drum_n}x{drum_n}",
                drum_flow, t_end=t_drum, **{**coef, "initial_fines": c}))
    for n in under_resolved:
        coarse = analytic.lens_drum(nx=n, ny=n, **geo)
        for s in schemes:
            rows.append(run_case(
                "ads", "under-resolved grid (lens drum)", "delta0 / dx",
                DRUM["delta0"] / (2 * DRUM["radius"] / n), s, f"{n}x{n}", coarse,
                t_end=t_drum, **coef))
    for s in schemes:
        probe = solve(drum_flow, scheme=s, t_end=1e-6, **coef)
        limit = float(probe.attrs["dt_limit_s"])
        for f in dt_factors:
            rows.append(run_case(
                "ads", "fixed dt (lens drum, solve)", "dt / dt_limit", f, s,
                f"{drum_n}x{drum_n}", drum_flow, t_end=t_drum, dt=f * limit, **coef))
        for f in forced_factors:
            with Timer() as tm:
                out = forced_run(drum_flow, s, f, t_end=t_drum, **coef)
            rows.append(_row("ads", "fixed dt (lens drum, forced past the guard)",
                             "dt / dt_limit", f, s, f"{drum_n}x{drum_n}",
                             time_to_solution_s=tm.wall_s, **out))
    return list(rows)


class _Rows(list):
    """A list of map rows that reports each appended row as ``1 / total`` of the work."""

    def __init__(self, progress, total: int):
        super().__init__()
        self.progress, self.total = progress, total

    def append(self, row):
        super().append(row)
        report(self.progress, len(self) / self.total,
               f"{row['case']} {row['parameter']} = {row['value']:.3g}, {row['scheme']}: "
               f"{row['failure_mode'] or 'ok'}")


def froude_omega(froude: float, radius: float, gravity: float = 9.8) -> float:
    """Rotation rate (rad/s) of the Froude number ``omega^2 R / g``."""
    return float(np.sqrt(froude * gravity / radius))


def fem_rows(*, size: float = 0.012, lambdas=(0.3, 0.03, 0.003), angles=(5.0, 25.0, 45.0),
             cohesions=(0.0, 50.0), froudes=(1e-5, 1e-4, 1e-3, 1e-2), coarse=(0.015,),
             cfls=(2.0, 8.0), max_surface_steps: int = 30, progress=None):
    """FEM drum rows of the map (coarse meshes; see the module docstring). ``progress`` (a
    :class:`granseg.progress.Progress`) hears each case's drum solve as an equal share."""
    from dataclasses import replace

    from ..fem import drum as fd

    base = fd.DrumParameters(size_surface=size, warm_start_size=None, kinematic_tol=0.03,
                             max_surface_steps=max_surface_steps)
    cases = [("regularisation lambda, 1/s", "regularisation", v) for v in lambdas]
    cases += [("friction angle, deg", "friction_angle", v) for v in angles]
    cases += [("cohesion, Pa", "cohesion", v) for v in cohesions]
    cases += [("Froude omega^2 R / g", "froude", v) for v in froudes]
    cases += [("element size, m", "size_surface", v) for v in coarse]
    cases += [("surface step CFL", "cfl", v) for v in cfls]
    rows = []
    done = {}  # a case whose parameters equal an earlier case's (e.g. the base case on two
    #           axes) is that case's run: its row is taken over, and says so
    for k, (what, key, v) in enumerate(cases):
        part = None if progress is None else progress.part(k, len(cases), f"{what} = {v:g}")
        if key == "froude":
            p = replace(base, omega=froude_omega(v, base.radius, base.gravity))
        else:
            kw = {key: v}
            if key == "regularisation":
                kw["regularisation_start"] = max(base.regularisation_start, v)
            if key == "cfl":
                kw["dt_max"] = 1.0
            p = replace(base, **kw)
        if p in done:
            first = done[p]
            rows.append({**first, "case": f"drum: {what.split(',')[0]}", "parameter": what,
                         "value": v, "message": f"{first['message']}; the run of "
                         f"{first['parameter'].split(',')[0]} = {first['value']:g} (same "
                         "parameters)"})
            report(part, 1.0, f"same parameters as {first['parameter']} = {first['value']:g}",
                   force=True)
            continue
        with Timer() as tm:
            try:
                sol = fd.solve_drum(p, progress=part)
                s = fd.summary(sol)
                h = sol.history
                out = {"converged": s["kinematic_residual"] < p.kinematic_tol,
                       "conservative": abs(s["area_error"]) < 0.02,
                       "fines_relative_change": s["area_error"],
                       "bounded": bool(np.all(np.isfinite(sol.u))),
                       "iterations": h["newton_total"],
                       "message": (f"{h['surface_steps']} surface steps, Newton per solve max "
                                   f"{max(h['newton_iterations'])}, fallbacks "
                                   f"{h.get('fallbacks', 0)}, delta0 {s['delta0_m']:.4g} m, "
                                   f"repose {s['repose_angle_deg']:.3g} deg")}
            except GransegError as exc:
                out = _failed(exc)
                hist = getattr(exc, "history", None)
                if isinstance(hist, dict):  # surface not steady: the run's Newton total
                    out["iterations"] = int(np.sum(hist.get("newton_iterations", [])))
                elif hist is not None:  # a Newton solve failed: its iteration count
                    out["iterations"] = len(hist) - 1
        rows.append(_row("fem", f"drum: {what.split(',')[0]}", what, v, "taylor-hood-p2p1",
                         f"h={p.size_surface:g} m", time_to_solution_s=tm.wall_s, **out))
        done[p] = rows[-1]
        report(part, 1.0, rows[-1]["failure_mode"] or "ok", force=True)
    return rows
