"""Solve the ADS equation for the fines concentration in a given bulk flow field.

PDE (paper eq. 5, fines ``c = c_s``, percolating along ``-y``), in conservative form

    dc/dt + div(v c) = div(D grad c) + d/dy[ S |gamma| (1 - c) c ]

on the material cells of the contract's cell-centred grid (finite volumes, planar or
axisymmetric, optionally periodic in ``x``), with zero flux through walls and material
boundaries. ``D`` is a number or a cell field ``D(x, t)`` (face conductances from the harmonic
mean of the two cells, :meth:`~granseg.ads.grid.Grid.face_conductances`). ``|gamma|`` is
``|dv_x/dy|`` (paper eq. 3, ``shear="dvx_dy"``) or the strain-rate magnitude ``sqrt(2 D:D)``
(``shear="magnitude"``). Face volume fluxes are projected to be exactly divergence-free on the
material cells before transport (see :mod:`granseg.ads.grid`); the schemes are in
:mod:`granseg.ads.schemes`.
"""

from __future__ import annotations

import math
import tempfile
import time as _time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import io, metadata
from ..errors import ParameterError, StabilityError
from ..progress import Progress
from . import schemes as _schemes
from .grid import DIRECTION_DEFINITIONS, DIRECTIONS, SHEAR_DEFINITIONS, Grid
from .problem import build_problem, crop, diffusivity_field, load_projection, material_box
from .stepping import march

if TYPE_CHECKING:  # a run from a file to a file (run, the CLI) does not import xarray
    import xarray as xr

#: Automatic time step as a fraction of the scheme's stability limit.
SAFETY = 0.9
#: Default material threshold on ``material_fraction``.
MATERIAL_THRESHOLD = 0.5


def _number(name, value, unit, *, positive=False, allow_none=False):
    if value is None and allow_none:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number ({unit}), got {value!r}") from None
    if not np.isfinite(v) or v < 0 or (positive and v == 0):
        kind = "positive" if positive else "non-negative"
        raise ParameterError(f"{name} must be a {kind} finite number ({unit}), got {value!r}")
    return v


def as_flow(flow) -> io.FlowField:
    """A validated :class:`~granseg.io.FlowField` from a FlowField, a path or a dataset."""
    if isinstance(flow, io.FlowField):
        return flow
    if isinstance(flow, (str, Path)):
        return io.load_flow(flow)
    import xarray as xr

    if isinstance(flow, xr.Dataset):
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "flow.nc"
            io.write_netcdf(flow, p)
            f = io.load_flow(p)
        f.path, f.checksum = None, None
        return f
    raise ParameterError(
        f"flow must be a FlowField, a dataset or a path, got {type(flow).__name__}"
    )


def initial_state(initial_fines, flow: io.FlowField, active: np.ndarray,
                  required: np.ndarray | None = None) -> tuple[np.ndarray, float | str]:
    """Initial fines concentration ``(ny, nx)`` (0 outside material) and its description
    (the number itself for a well-mixed load).

    Values must be finite and in [0, 1] on the ``required`` cells (default ``active``: the
    material at the start); elsewhere in ``active`` a missing (NaN) value counts as 0.
    """
    required = active if required is None else required
    shape = flow.shape
    if isinstance(initial_fines, (str, Path)):
        c = io.load_concentration(initial_fines, flow.x, flow.y)
        what = f"file {initial_fines}"
    elif np.ndim(initial_fines) == 0:
        c0 = _number("initial_fines", initial_fines, "1")
        if c0 > 1:
            raise ParameterError(f"initial_fines must lie in [0, 1], got {initial_fines!r}")
        return np.where(active, c0, 0.0), c0
    else:
        c = np.asarray(initial_fines, float)
        what = "array"
        if c.shape != shape:
            raise ParameterError(f"initial_fines array has shape {c.shape}, expected {shape}")
    vals = c[required]
    bad = ~np.isfinite(vals) | (vals < 0) | (vals > 1)
    other = active & ~required & np.isfinite(c)
    if np.any(bad) or np.any((c[other] < 0) | (c[other] > 1)):
        mask = required if np.any(bad) else other
        vals = c[mask]
        bad = ~np.isfinite(vals) | (vals < 0) | (vals > 1)
        i, j = (a[bad][0] for a in np.nonzero(mask))
        raise ParameterError(
            f"initial_fines ({what}) has value {float(c[i, j])!r} at y={flow.y[i]:.6g} m, "
            f"x={flow.x[j]:.6g} m inside the material; expected a number in [0, 1]"
        )
    return np.where(active & np.isfinite(c), c, 0.0), what


def _output_times(t_end, output_every, output_times):
    if output_times is not None:
        ts = np.unique(np.asarray(output_times, float).ravel())
        if ts.size == 0 or not np.all(np.isfinite(ts)) or ts[0] < 0 or ts[-1] > t_end * (1 + 1e-12):
            raise ParameterError(
                f"output_times must be finite and within [0, t_end={t_end!r}] s, got "
                f"{np.asarray(output_times).tolist()!r}"
            )
        return ts
    if output_every is not None:
        every = _number("output_every", output_every, "s", positive=True)
        n = int(np.floor(t_end / every * (1 + 1e-12)))
        ts = every * np.arange(n + 1)
        if t_end - ts[-1] > 1e-9 * every:
            ts = np.append(ts, t_end)
        return ts
    return np.array([0.0, t_end])



def _field_stats(Dc: np.ndarray, flow: io.FlowField, grid: Grid, threshold: float) -> dict:
    """Min, volume-weighted mean and max of a D field over the material of each sample."""
    phi = flow.material_fraction
    vals, vols = [], []
    for k in range(Dc.shape[0]):
        sel = phi[k] >= threshold if Dc.shape[0] > 1 else (phi >= threshold).any(axis=0)
        vals.append(Dc[k][sel])
        vols.append(grid.V[sel])
    v, w = np.concatenate(vals), np.concatenate(vols)
    return {"diffusivity_min_m2_per_s": float(v.min()),
            "diffusivity_mean_m2_per_s": float(np.sum(v * w) / np.sum(w)),
            "diffusivity_max_m2_per_s": float(v.max())}



class _Progress:
    """Progress of a run to ``t_end``: to a :class:`granseg.progress.Progress` (fraction
    ``t / t_end``), to standard error (``True``, a line every 2 s) or, for any other callable, a
    dict with ``t``, ``t_end``, ``steps``, ``elapsed_s`` and ``eta_s`` (checked every 2 s)."""

    def __init__(self, progress, t_end, interval=2.0):
        if progress is True:
            progress = Progress(every=0.0, interval=interval, label="ads")
        self.fn = progress if callable(progress) else None
        self.t_end, self.interval = t_end, interval
        self.start = self.last = _time.perf_counter()
        self._r0 = self._rmin = None  # first and smallest residual of a steady run
        self._rf = 0.0  # fraction of a time-stepped steady run's residual reduction (log scale)

    def __call__(self, t, steps, force=False, steady=False, rate=None, tol=None):
        if self.fn is None:
            return
        if rate is not None and tol is not None:
            self._residual(rate, tol)
        now = _time.perf_counter()
        if not force and now - self.last < self.interval:
            return
        self.last = now
        if isinstance(self.fn, Progress):
            f = 1.0 if steady or self.t_end <= 0 else max(t / self.t_end, self._rf)
            self.fn(f, f"t = {t:.5g} of {self.t_end:.5g} s, {steps} steps"
                    + (", steady" if steady else ""), force=force)
            return
        el = now - self.start
        eta = el * (self.t_end - t) / t if t > 0 else float("inf")
        self.fn({"t": t, "t_end": self.t_end, "steps": steps, "elapsed_s": el, "eta_s": eta})

    def _residual(self, rate, tol):
        """A time-stepped run that stops once steady ends long before ``t_end``: its fraction
        done is at least the share of the residual's reduction achieved on a log scale,
        ``log(r0 / r_min) / log(r0 / tol)``, which grows about linearly once the slowest mode
        dominates (the steady verification layers stop at a few seconds of 40)."""
        if not (math.isfinite(rate) and rate > 0.0 and tol > 0.0):
            return
        if self._r0 is None:
            self._r0 = self._rmin = rate
        self._rmin = min(self._rmin, rate)
        if self._r0 > tol:
            self._rf = max(self._rf, min(math.log(self._r0 / self._rmin)
                                         / math.log(self._r0 / tol), 1.0))

    #: the most an implicit steady iteration is credited with: the drum's solves take 15-48
    #: iterations, and the first one's drop from the uniform start (10-16 % of the log range) says
    #: little about the plateau that follows
    STEADY_STEP = 1.0 / 12.0

    def steady(self, iteration, rate, tol):
        """An iteration of the implicit steady solve. Its iteration count is not known in
        advance; the estimate of the fraction done is the share of the residual's reduction
        achieved on a log scale, ``log(r0 / r_min) / log(r0 / tol)`` (``r0`` the first residual,
        ``r_min`` the smallest so far), advanced by at most :attr:`STEADY_STEP` per iteration and
        1 once the solve has converged."""
        if iteration == 0:
            self._r0 = self._rmin = rate
            self._f = 0.0
        self._rmin = min(self._rmin, rate)
        if isinstance(self.fn, Progress):
            span = math.log(self._r0 / tol) if self._r0 > tol > 0 else 0.0
            f = math.log(self._r0 / self._rmin) / span if span > 0 else 1.0
            f = 1.0 if rate <= tol else min(max(f, self._f), self._f + self.STEADY_STEP, 1.0)
            self._f = f
            self.fn(f,
                    f"implicit steady iteration {iteration}, max|dc/dt| = {rate:.3g} of "
                    f"{tol:.3g} 1/s", force=True)
        elif self.fn is not None:
            self.fn({"t": float("nan"), "t_end": self.t_end, "steps": iteration,
                     "elapsed_s": _time.perf_counter() - self.start, "eta_s": float("nan"),
                     "rate": rate})


def solve(flow, **kwargs) -> xr.Dataset:
    """:func:`solve_variables` as an xarray dataset (the concentration dataset)."""
    return io.dataset(*solve_variables(flow, **kwargs))


def solve_variables(
    flow, *, diffusivity, percolation_length, initial_fines, t_end, output_every=None,
    output_times=None, scheme=_schemes.DEFAULT_SCHEME, dt=None, shear="dvx_dy", steady_tol=None,
    progress=None, material_threshold=MATERIAL_THRESHOLD, steady_solver="explicit",
    direction="gravity", projection=None,
) -> tuple[dict, dict]:
    """Transport the fines concentration through ``flow``; return the concentration dataset's
    variables (``name: (dims, values, attrs)``) and global attributes (:func:`io.dataset`).

    Parameters
    ----------
    flow : FlowField, path or xarray.Dataset
        Contract flow field (validated on reading).
    diffusivity : float or array
        Diffusion coefficient ``D`` (m^2/s): a number >= 0, or a cell field of shape
        ``(ny, nx)`` or ``(nt, ny, nx)`` (the flow's time axis; linearly interpolated in time
        like the velocity), finite and >= 0 on the material cells. The conductance of a face
        is ``D_face A / h`` with ``D_face`` the harmonic mean of its two cells (flux-continuous
        for a conductivity; see :meth:`~granseg.ads.grid.Grid.face_conductances`), the stable
        step uses the local ``D`` of every face, and the implicit steady solver uses the
        field. The paper's Lax-Wendroff schemes take a constant ``D`` only (eqs. 9-10) and
        refuse a field. The output records ``diffusivity_kind`` (``scalar`` or ``field``)
        and, for a field, its min / volume-weighted mean / max over the material
        (``diffusivity_m2_per_s`` is then the mean).
    percolation_length : float
        Percolation length scale ``S`` (m), >= 0.
    initial_fines : float, path or array
        Initial fines concentration: a number in [0, 1] (well mixed), the path of a
        concentration file on the same grid (its last time is used) or a ``(ny, nx)`` array.
    t_end : float
        Simulated end time (s), > 0; the run starts at ``t = 0`` on the flow file's clock.
    output_every, output_times : float or sequence, optional
        Output interval (s) or explicit output instants in ``[0, t_end]``; default ``0`` and
        ``t_end``.
    scheme : str
        A name in :data:`granseg.ads.SCHEMES`.
    dt : float, optional
        Fixed time step (s); default ``SAFETY`` times the scheme's stability limit. A step above
        the limit raises :class:`StabilityError` quoting the limit.
    shear : {"dvx_dy", "magnitude"}
        ``|dv_x/dy|`` (paper eq. 3) or ``sqrt(2 D:D)`` (strain-rate magnitude).
    direction : {"gravity", "shear_normal"}
        Direction of the percolation flux: along gravity (paper eq. 5, y-faces only) or along
        the gravity component normal to the local shear plane, ``S gamma c (1 - c) (g . n) n``
        with ``n`` normal to the face velocity (Gray & Thornton 2005; Fan et al. 2014), which
        adds x-face percolation (:meth:`granseg.ads.grid.Grid.face_percolation`). Only the
        finite-volume schemes support ``shear_normal``.
    steady_tol : float, optional
        Stop once ``max |c^{n+1} - c^n| / dt`` over material cells (the max norm of ``dc/dt``,
        1/s) falls to ``steady_tol``; the state then is the last output, at the time reached.
    progress : bool, granseg.progress.Progress or callable, optional
        ``True``: a progress line on stderr every 2 s; a :class:`~granseg.progress.Progress`
        receives the fraction ``t / t_end``; another callable a dict with ``t``, ``t_end``,
        ``steps``, ``elapsed_s``, ``eta_s`` every 2 s.
    material_threshold : float
        Cells with ``material_fraction >= material_threshold`` are material cells.
    steady_solver : {"explicit", "implicit"}
        With ``steady_tol``: ``"explicit"`` marches in time until steady (time-accurate, the
        steady time is recorded); ``"implicit"`` finds the same steady state of the scheme by
        implicit pseudo-transient continuation (:mod:`granseg.ads.steady`; steady flow fields and
        finite-volume schemes only). Its result is labelled with time ``t_end``; the physical
        time to reach it is not resolved.
    projection : path or dict, optional
        The flow's projected face fluxes for the same ``material_threshold``
        (:func:`granseg.ads.projection.project_flow`, or the file of ``write_projection``;
        checked against the flow): taken instead of computed, the same numbers.
    """
    wall0 = _time.perf_counter()
    field = np.ndim(diffusivity) > 0
    D = None if field else _number("diffusivity", diffusivity, "m2 s-1")
    S = _number("percolation_length", percolation_length, "m")
    t_end = _number("t_end", t_end, "s", positive=True)
    sch = _schemes.get(scheme)
    if shear not in SHEAR_DEFINITIONS:
        raise ParameterError(f"shear must be one of {SHEAR_DEFINITIONS}, got {shear!r}")
    if direction not in DIRECTIONS:
        raise ParameterError(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    if direction not in getattr(sch, "directions", ("gravity",)):
        raise ParameterError(
            f"scheme {sch.name!r} percolates along gravity only; direction={direction!r} needs "
            f"a finite-volume scheme (e.g. {_schemes.DEFAULT_SCHEME!r})")
    thr = _number("material_threshold", material_threshold, "1", positive=True)
    if thr > 1:
        raise ParameterError(f"material_threshold must lie in (0, 1], got {material_threshold!r}")
    tol = _number("steady_tol", steady_tol, "s-1", positive=True, allow_none=True)
    fixed_dt = _number("dt", dt, "s", positive=True, allow_none=True)
    if steady_solver not in ("explicit", "implicit"):
        raise ParameterError(
            f"steady_solver must be 'explicit' or 'implicit', got {steady_solver!r}"
        )
    if steady_solver == "implicit" and tol is None:
        raise ParameterError("steady_solver='implicit' needs steady_tol (1/s)")
    stops = _output_times(t_end, output_every, output_times)
    full = as_flow(flow)
    sl = material_box(full, thr)
    flow = crop(full, sl)
    d_stats = {"diffusivity_kind": "scalar"}
    if field:
        Dfull = diffusivity_field(diffusivity, full, thr)
        D = np.ascontiguousarray(Dfull[(slice(None),) + sl])
        d_stats = {"diffusivity_kind": "field", "diffusivity_time_samples": int(D.shape[0]),
                   **_field_stats(D, flow, Grid(flow.x, flow.y, flow.geometry,
                                                flow.periodic_x), thr)}
    projected = None if projection is None or not sch.uses_projection else \
        projection if isinstance(projection, dict) else load_projection(projection)
    problem, diag = build_problem(flow, D=D, S=S, shear=shear, threshold=thr,
                                  project=sch.uses_projection, direction=direction,
                                  projected=projected)
    active = problem.active
    active_full = np.zeros(full.shape, bool)
    active_full[sl] = active
    start = np.zeros(full.shape, bool)
    start[sl] = active & (flow.material_fraction[0] >= thr)
    c_full, init_what = initial_state(initial_fines, full, active_full, start)
    c = np.ascontiguousarray(c_full[sl])
    stepper = sch.prepare(problem)
    limit = stepper.dt_limit
    if fixed_dt is not None:
        if fixed_dt > limit * (1 + 1e-12):
            raise StabilityError(
                f"dt={fixed_dt!r} s exceeds the stability limit {limit:.6g} s of scheme "
                f"{sch.name!r} ({stepper.bound})"
            )
        step_dt = fixed_dt
    else:
        step_dt = SAFETY * limit if np.isfinite(limit) else t_end / 10.0
    grid = problem.grid
    variable = hasattr(stepper, "discharged_m")
    m = stepper.m if variable else np.where(active, grid.V, 0.0)
    q_init = float(np.sum(c * m))
    l_init = float(np.sum((1 - c) * m))
    frames, ftimes, out_m, out_q = [], [], [], []

    def record(t):
        f = c.copy()
        if variable:
            f[stepper.m < thr * grid.V] = np.nan
            out_m.append(stepper.discharged_m)
            out_q.append(stepper.discharged_q)
        frames.append(f)
        ftimes.append(t)

    if stops[0] <= 0.0:
        record(0.0)
    report = _Progress(progress, t_end)
    steady_time = None
    t, steps = 0.0, 0
    implicit = {}
    if steady_solver == "implicit":
        if not sch.uses_projection or problem.transient:
            raise ParameterError(
                f"steady_solver='implicit' needs a steady flow field and a finite-volume scheme, "
                f"not {sch.name!r}" + (" with a transient field" if problem.transient else "")
            )
        from .steady import pseudo_transient

        implicit = pseudo_transient(stepper, c, tol=tol,
                                    progress=lambda it, r: report.steady(it, r, tol))
        t, steps, steady_time = t_end, implicit["iterations"], "not resolved (implicit solve)"
        record(t_end)
    # steps never straddle flow sample times (the volume-change fields are per interval)
    halts = np.union1d(stops, problem.times[(problem.times > 0) & (problem.times < t_end)])
    marching = march(stepper, c, t0=0.0, t_end=t_end, dt=step_dt, stops=halts, rate_stop=tol)
    # output stops as floats, and the first one not yet passed: t only grows, so a stop more
    # than the tolerance below t stays so (the test of every stop, |stop - t| <= tol, per step)
    stop_list, ks = [float(s) for s in stops], 0
    for t, steps, rate in (marching if steady_solver == "explicit" else ()):
        if tol is not None and rate <= tol:
            steady_time = t
            record(t)
            break
        near = 1e-12 * max(1.0, t)
        while ks < len(stop_list) and stop_list[ks] - t < -near:
            ks += 1
        if ks < len(stop_list) and abs(stop_list[ks] - t) <= near:
            record(t)
        report(t, steps, rate=rate, tol=tol)
    if steady_solver == "explicit":
        report(t, steps, force=True, steady=steady_time is not None)
    if variable:
        q_end = float(np.sum(stepper.q)) + stepper.discharged_q
        l_end = float(np.sum(stepper.m - stepper.q)) + stepper.discharged_m - stepper.discharged_q
    else:
        q_end = float(np.sum(c * m))
        l_end = float(np.sum((1 - c) * m))
    conc = np.full((len(frames),) + full.shape, np.nan)
    conc[(slice(None),) + sl] = np.array(frames)
    conc[:, ~active_full] = np.nan
    wall = _time.perf_counter() - wall0
    attrs = io.global_attrs(
        "fines concentration from the advection-diffusion-segregation equation",
        f"ADS solver (granseg.ads, scheme {sch.name})",
        diffusivity_m2_per_s=d_stats.get("diffusivity_mean_m2_per_s", D), **d_stats,
        percolation_length_m=S, initial_fines=init_what,
        scheme=sch.name, scheme_description=sch.description,
        grid=f"{full.shape[0]}x{full.shape[1]}",
        computed_box=f"rows {sl[0].start}:{sl[0].stop}, columns {sl[1].start}:{sl[1].stop}",
        nx=full.shape[1], ny=full.shape[0], dx_m=grid.dx, dy_m=grid.dy, geometry=grid.geometry,
        periodic_x=grid.periodic_x, dt_s=step_dt, dt_fixed_by_user=fixed_dt is not None,
        dt_limit_s=limit, dt_bound=stepper.bound, t_end_s=t_end, t_reached_s=t, steps=steps,
        shear_definition=("|dv_x/dy| (paper eq. 3)" if shear == "dvx_dy"
                          else "sqrt(2 D:D), D the strain-rate tensor"),
        shear=shear, percolation_direction=direction,
        percolation_direction_definition=DIRECTION_DEFINITIONS[direction],
        material_threshold=thr, material_cells=int(active.sum()),
        steady_tol_per_s=tol if tol is not None else "none",
        steady_norm="max over material cells of |c(n+1) - c(n)| / dt, 1/s",
        steady_time_s=steady_time if steady_time is not None else "not reached",
        fines_relative_change=(q_end - q_init) / q_init if q_init > 0 else 0.0,
        large_relative_change=(l_end - l_init) / l_init if l_init > 0 else 0.0,
        flow_file=flow.path or "in-memory", flow_sha256=flow.checksum or "none",
        package_version=metadata.__version__, git_revision=metadata.git_revision(),
        wall_time_s=round(wall, 3), row_tiles=getattr(stepper, "tiles", 1),
        steady_solver=steady_solver,
        steady_iterations=implicit.get("iterations", "none"),
        steady_final_rate_per_s=implicit.get("rate", "none"), **diag,
        **getattr(stepper, "clip_attrs", dict)(),
    )
    variables = {
        "concentration_small": (("time", "y", "x"), conc, metadata.attrs("concentration_small")),
        "time": (("time",), np.asarray(ftimes), metadata.attrs("time")),
        "y": (("y",), full.y, metadata.attrs("y")),
        "x": (("x",), full.x, metadata.attrs("x")),
    }
    if problem.outlet is not None:
        total = float(np.sum(problem.m0)) if variable else float(np.sum(m))
        om, oq = np.asarray(out_m or [0.0] * len(frames)), np.asarray(out_q or [0.0] * len(frames))
        dm, dq = np.diff(om, prepend=0.0), np.diff(oq, prepend=0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            fines = np.where(dm > 0, dq / np.where(dm > 0, dm, 1.0), np.nan)
        if not variable:
            # a single snapshot fixes the material volume of every cell: nothing can leave, so
            # the discharge is undefined (NaN), not zero; a transient field is needed for it
            om, fines = np.full(len(frames), np.nan), np.full(len(frames), np.nan)
            attrs["discharge"] = ("not computed: a steady (single-snapshot) field holds a "
                                     "fixed material volume; discharge needs a transient field")
        else:
            attrs["discharge"] = "computed from the transient material volume"
            attrs["redistributed_fines_rel"] = (
                stepper.redistributed / q_init if q_init > 0 else 0.0)
        variables["discharged_mass_fraction"] = (("time",), om / total,
                                                 metadata.attrs("discharged_mass_fraction"))
        variables["discharged_fines_fraction"] = (("time",), fines,
                                                  metadata.attrs("discharged_fines_fraction"))
    return variables, attrs



def run(flow_path, output_path, **kwargs) -> Path:
    """:func:`solve` the flow file ``flow_path`` and write the result atomically to ``output_path``.

    The output records the flow file's path and SHA-256. Nothing is written if the run fails.
    """
    return io.write_variables(*solve_variables(flow_path, **kwargs), output_path)
