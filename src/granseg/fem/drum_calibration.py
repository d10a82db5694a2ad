"""The drum's viscosity floor eta_min as a calibration: the eta_min whose FEM flowing layer is as
thick as the DEM's.

The floor eta_min of the regularised viscoplastic law (:mod:`granseg.fem.rheology`) acts as a
Newtonian "collisional" viscosity in the near-surface skin where p -> 0, and sets the maximum
flowing-layer thickness delta0 (:func:`granseg.fem.drum.summary`): about 11 mm as
eta_min -> 0, 14.4 mm at 0.1 Pa s on the 3 mm mesh. The paper calibrated its FEM against DEM;
here the same is done openly: find eta_min with

    f(eta_min) = delta0(eta_min) - delta0_DEM = 0.

Each evaluation of f is a full steady drum solve (:func:`granseg.fem.drum.solve_drum`), so the
root is found in two stages to keep the cost down:

1. a secant iteration on the coarse mesh (``coarse_size``, the run's warm-start mesh: about a
   fifth of the fine solve's cost) to ``coarse_rtol``;
2. on the run's own mesh (with its warm start), a Newton step from the coarse root using the
   coarse curve's slope (the meshes differ mostly by an offset of delta0, not by its slope),
   then secant steps between the fine points, to ``rtol``.

Every evaluation is recorded (level, element size, eta_min, delta0, wall time), so the
delta0(eta_min) curve is a by-product of the root find.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from granseg.errors import ConvergenceError, ParameterError
from granseg.fem import drum


@dataclass(frozen=True)
class CalibrationSettings:
    """Settings of :func:`calibrate_viscosity_floor`.

    Parameters
    ----------
    target : float
        delta0 to match (m), the DEM value.
    initial : tuple of float
        The first two eta_min of the coarse secant (Pa s).
    bounds : tuple of float
        Range eta_min is kept in (Pa s).
    rtol : float
        Accept the fine solve when ``|delta0 / target - 1| < rtol``.
    coarse_rtol : float
        Stop the coarse secant at this relative error.
    coarse_size : float or None
        Element size (m) of the coarse stage; ``None`` (or not coarser than the run's mesh):
        no coarse stage, the secant runs on the run's mesh from ``initial``.
    max_coarse, max_fine : int
        Limits of the coarse and fine solves.
    """

    target: float
    initial: tuple[float, float] = (0.1, 0.15)
    bounds: tuple[float, float] = (0.03, 1.0)
    rtol: float = 0.01
    coarse_rtol: float = 0.005
    coarse_size: float | None = None
    max_coarse: int = 6
    max_fine: int = 4

    def __post_init__(self):
        lo, hi = self.bounds
        if not (self.target > 0 and 0 < lo < hi):
            raise ParameterError(f"calibration needs target > 0 and 0 < bounds[0] < bounds[1], "
                                 f"got target={self.target!r}, bounds={self.bounds!r}")
        a, b = self.initial
        if not (lo <= a <= hi and lo <= b <= hi and a != b):
            raise ParameterError(f"initial eta_min {self.initial!r} must be two different "
                                 f"values inside bounds {self.bounds!r}")
        if not (0 < self.rtol < 1 and 0 < self.coarse_rtol < 1):
            raise ParameterError("rtol and coarse_rtol must lie in (0, 1)")
        if self.max_fine < 1 or self.max_coarse < 2:
            raise ParameterError("calibration needs max_coarse >= 2 and max_fine >= 1")


def secant_step(x0: float, f0: float, x1: float, f1: float, bounds) -> float:
    """The secant root estimate from two points, kept inside ``bounds``; a flat or wrong-signed
    slope (delta0 grows with eta_min) falls back to halving or doubling ``x1`` toward the
    root."""
    lo, hi = bounds
    slope = (f1 - f0) / (x1 - x0)
    if not np.isfinite(slope) or slope <= 0:
        x = x1 * (2.0 if f1 < 0 else 0.5)
    else:
        x = x1 - f1 / slope
    return float(np.clip(x, lo, hi))


def calibrate_viscosity_floor(params: drum.DrumParameters, settings: CalibrationSettings,
                              solve=None, progress=None) -> dict:
    """eta_min such that the drum's delta0 matches ``settings.target``.

    ``params`` are the parameters of the run to calibrate (its mesh and warm start included);
    ``solve(params, progress) -> delta0`` (m) defaults to a
    :func:`granseg.fem.drum.solve_drum` run (replaceable for tests). ``progress`` (a
    :class:`granseg.progress.Progress`) hears each solve, through the solve's own progress, as
    an equal share of the largest possible number of solves.

    Returns ``viscosity_min_Pa_s``, ``delta0_m`` (of the accepted fine solve), ``target_m``,
    ``relative_error``, ``converged``, ``evaluations`` (a row per solve: ``level``,
    ``size_surface_m``, ``viscosity_min_Pa_s``, ``delta0_m``, ``wall_time_s``, ``status``),
    the solve counts and the total wall time (s).

    Raises
    ------
    ConvergenceError
        If no fine solve succeeds.
    """
    s = settings
    t_start = time.perf_counter()
    if solve is None:
        def solve(p, progress=None):
            return drum.summary(drum.solve_drum(p, progress=progress))["delta0_m"]

    coarse_on = s.coarse_size is not None and s.coarse_size > params.size_surface
    # progress plan: the usual sequence (two coarse starts and a secant step, then a step of the
    # coarse slope and one secant step on the run mesh; two starts without the coarse stage),
    # each solve weighted by its element count, ~ 1 / h^2; a solve beyond the plan takes half
    # of what is left, so the fraction only rises
    w_coarse = (params.size_surface / s.coarse_size) ** 2 if coarse_on else 0.0
    plan = {"coarse": [w_coarse] * (3 if coarse_on else 0), "fine": [1.0, 1.0]}
    rows = []
    done = [0.0]  # fraction reached

    def span(level):
        if level == "fine":
            plan["coarse"].clear()  # the coarse stage is over: its unused solves leave the plan
        planned = bool(plan[level])
        w = plan[level].pop(0) if planned else (w_coarse if level == "coarse" else 1.0)
        rest = sum(plan["coarse"]) + sum(plan["fine"])
        lo = done[0]
        done[0] = lo + (1.0 - lo) * (0.5 if not planned and rest == 0 else w / (w + rest))
        return lo, done[0]

    def evaluate(level, p):
        k = len(rows)
        part = None if progress is None else progress.span(*span(level))
        t0 = time.perf_counter()
        try:
            d0, status = float(solve(p, progress=part)), "ok"
        except ConvergenceError as err:
            d0, status = float("nan"), f"not converged: {str(err)[:120]}"
        rows.append({"level": level, "size_surface_m": p.size_surface,
                     "viscosity_min_Pa_s": p.viscosity_min, "delta0_m": d0,
                     "wall_time_s": time.perf_counter() - t0, "status": status})
        if part is not None:
            part.done(f"{level} solve {k + 1}, h = {p.size_surface:g} m, eta_min = "
                      f"{p.viscosity_min:.4g} Pa s: delta0 = {d0 * 1e3:.3f} mm")
        return d0 - s.target

    def secant(level, p_of, x0, x1, max_n, tol, slope_needed=False):
        """Secant iteration; returns the good points (eta, f) in evaluation order."""
        pts = []
        for x in (x0, x1):  # the second start only if the first is not already close enough
            if pts and abs(pts[-1][1]) <= tol * s.target and not slope_needed:
                break
            f = evaluate(level, p_of(x))
            if np.isfinite(f):
                pts.append((x, f))
        while len(pts) >= 1 and abs(pts[-1][1]) > tol * s.target:
            n_level = sum(r["level"] == level for r in rows)
            if n_level >= max_n:
                break
            if len(pts) >= 2:
                x = secant_step(*pts[-2], *pts[-1], s.bounds)
            else:
                x = float(np.clip(pts[-1][0] * (2.0 if pts[-1][1] < 0 else 0.5), *s.bounds))
            f = evaluate(level, p_of(x))
            if not np.isfinite(f):  # a failed solve: step back halfway (geometric) instead
                x = float(np.sqrt(x * pts[-1][0]))
                f = evaluate(level, p_of(x))
            if np.isfinite(f):
                pts.append((x, f))
        return pts

    fine_of = lambda x: replace(params, viscosity_min=float(x))  # noqa: E731
    if coarse_on:
        coarse_of = lambda x: replace(params, viscosity_min=float(x),  # noqa: E731
                                      size_surface=s.coarse_size, warm_start_size=None)
        cp = secant("coarse", coarse_of, *s.initial, s.max_coarse, s.coarse_rtol,
                    slope_needed=True)
        if len(cp) < 2:
            raise ConvergenceError(f"coarse calibration solves failed: {rows!r}")
        cp_sorted = sorted(cp, key=lambda q: abs(q[1]))
        (xa, fa), (xb, fb) = cp_sorted[0], cp_sorted[1]
        slope = (fb - fa) / (xb - xa)
        x = xa
        fp = []
        f = evaluate("fine", fine_of(x))
        if np.isfinite(f):
            fp.append((x, f))
        while fp and abs(fp[-1][1]) > s.rtol * s.target and \
                sum(r["level"] == "fine" for r in rows) < s.max_fine:
            if len(fp) >= 2:
                x = secant_step(*fp[-2], *fp[-1], s.bounds)
            else:
                x = float(np.clip(fp[-1][0] - fp[-1][1] / slope, *s.bounds)) if slope > 0 \
                    else secant_step(xb, fb, *fp[-1], s.bounds)
            f = evaluate("fine", fine_of(x))
            if np.isfinite(f):
                fp.append((x, f))
    else:
        fp = secant("fine", fine_of, *s.initial, s.max_fine, s.rtol)
    if not fp:
        raise ConvergenceError(f"no fine calibration solve converged: {rows!r}")
    x_best, f_best = min(fp, key=lambda q: abs(q[1]))
    rel = f_best / s.target
    return {"viscosity_min_Pa_s": float(x_best), "delta0_m": float(f_best + s.target),
            "target_m": s.target, "relative_error": float(rel),
            "converged": bool(abs(rel) <= s.rtol), "rtol": s.rtol,
            "size_surface_m": params.size_surface,
            "coarse_size_m": s.coarse_size if coarse_on else None,
            "coarse_solves": sum(r["level"] == "coarse" for r in rows),
            "fine_solves": sum(r["level"] == "fine" for r in rows),
            "evaluations": rows, "wall_time_s": time.perf_counter() - t_start}


def settings_from_config(block: dict, target: float, warm_start_size: float | None):
    """:class:`CalibrationSettings` from ``flow.fem.viscosity_min_calibration`` (``target``
    m: the block's ``target`` or, if null, the caller's, the DEM delta0; ``coarse_size``
    defaults to the run's warm-start size)."""
    b = dict(block)
    b.pop("enabled", None)
    tgt = b.pop("target", None)
    if b.get("coarse_size") is None:
        b["coarse_size"] = warm_start_size
    for k in ("initial", "bounds"):
        if k in b:
            b[k] = tuple(float(v) for v in b[k])
    return CalibrationSettings(target=float(tgt if tgt is not None else target), **b)


def calibrated_overrides(overrides: dict, calibration_files) -> dict:
    """``overrides`` of :func:`granseg.fem.drum.params_from_config` with ``viscosity_min`` from
    the calibration JSON when one is given (``calibration_files``: ``[]`` or ``[path]``)."""
    out = dict(overrides)
    files = list(calibration_files or [])
    if len(files) > 1:
        raise ParameterError(f"at most one eta_min calibration file, got {files!r}")
    if files:
        cal = json.loads(Path(files[0]).read_text())
        out["viscosity_min"] = float(cal["viscosity_min_Pa_s"])
    return out
