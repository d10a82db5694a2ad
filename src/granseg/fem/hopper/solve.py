"""The hopper discharge: settle, open the outlet, then quasi-static stages with a moving free
surface (:func:`run_discharge`, recorded in a :class:`DischargeResult`)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ...errors import ConvergenceError, ParameterError
from ...progress import members, report
from .. import export
from ..hopper_mesh import (
    axisym_volume,
    flat_surface,
    hopper_mesh,
    surface_is_cut,
)
from .config import HopperConfig
from .stage import _flow, flow_mode_index, outlet_profile, solve_stage, transfer, velocity_at
from .surface import _advance_surface, _limit_outlet_approach, surface_rate


@dataclass
class DischargeResult:
    """Time series of a discharge run (SI units)."""

    config: HopperConfig
    times: list = field(default_factory=list)
    rates: list = field(default_factory=list)
    vessel_mass: list = field(default_factory=list)
    discharged_mass: list = field(default_factory=list)
    surfaces: list = field(default_factory=list)
    snapshots: list = field(default_factory=list)
    elements: list = field(default_factory=list)
    iterations: list = field(default_factory=list)
    index: list = field(default_factory=list)
    outlet_speed: list = field(default_factory=list)
    first_state: tuple | None = None
    settle_velocity: float = float("nan")
    wall_time_s: float = 0.0
    end_reason: str = ""

    @property
    def initial_mass(self) -> float:
        return self.vessel_mass[0]

    def mass_balance_error(self) -> float:
        """max_t |M_vessel + M_discharged − M_0| / M_0."""
        m = np.asarray(self.vessel_mass) + np.asarray(self.discharged_mass)
        return float(np.max(np.abs(m - self.initial_mass)) / self.initial_mass)

    def steady_rate(self) -> float:
        """Median W (kg/s) over stages whose discharged fraction lies in ``steady_window``."""
        frac = np.asarray(self.discharged_mass) / self.initial_mass
        lo, hi = self.config.steady_window
        sel = (frac >= lo) & (frac <= hi)
        w = np.asarray(self.rates)
        if not np.any(sel):
            sel = np.ones_like(frac, bool)
        return float(np.median(w[sel]))


def _end_reason(cfg: HopperConfig, res: DischargeResult, stage: int, m0: float) -> str:
    """Why the discharge ends after the stage just recorded ('' to go on): the residue is down
    to ``stop_mass_fraction`` of the initial mass, the rate has fallen below
    ``stop_rate_fraction`` of its steady value (the flow stops), or ``max_stages``."""
    if res.vessel_mass[-1] <= cfg.stop_mass_fraction * m0:
        return (f"vessel mass down to {res.vessel_mass[-1] / m0:.4f} of the initial "
                f"(stop_mass_fraction {cfg.stop_mass_fraction:g})")
    if stage > 0 and res.rates[-1] < cfg.stop_rate_fraction * res.steady_rate():
        return (f"discharge rate {res.rates[-1]:.4g} kg/s below {cfg.stop_rate_fraction:g} of "
                f"the steady rate {res.steady_rate():.4g} kg/s (flow stopped)")
    if stage == cfg.max_stages:
        return f"max_stages={cfg.max_stages} reached"
    return ""


def starting_mesh_record(cfg: HopperConfig) -> dict:
    """What the starting mesh of :func:`run_discharge` (the flat initial fill) is built from:
    a stored mesh's record must equal it."""
    keys = ("half_angle_deg", "fill_height", "outlet_diameter", "cylinder_height", "mesh_size",
            "outlet_refine", "surface_points")
    return {k: getattr(cfg, k) for k in keys}


def starting_mesh(cfg: HopperConfig):
    """The mesh :func:`run_discharge` starts from: the flat initial fill meshed at
    ``mesh_size`` (``mesh.boundaries`` names the facets)."""
    return hopper_mesh(cfg.geometry, cfg.mesh_size,
                       surface=flat_surface(cfg.geometry, n=cfg.surface_points),
                       outlet_refine=cfg.outlet_refine)


def run_discharge(cfg: HopperConfig, *, keep_snapshots: bool = True, log=None,
                  surface=None, stop_on_failure: bool = False,
                  progress=None, opening_share: float = 0.05, mesh=None) -> DischargeResult:
    """Settle, open the outlet and discharge until ``stop_mass_fraction`` of the mass remains
    (or the flow stops, see :func:`_end_reason`).

    Once the free surface reaches the orifice plane (a crater on the axis in funnel flow, the
    central dip in mass flow) the region is cut there and the discharge goes on: the surface
    meets the outlet at r_c, the outlet is r_c ≤ r ≤ D0/2 (traction-free, as the surface), and
    the remaining material slides down the crater flanks into the orifice.

    Parameters
    ----------
    cfg : HopperConfig
    keep_snapshots : bool
        Keep the FEM snapshot of every stage (for export).
    log : callable, optional
        ``log(str)`` for the run's events (settling, the cut at the orifice plane, its end) and,
        without ``progress``, a line per stage.
    surface : ndarray, shape (n, 2), optional
        Initial free surface (r, z) in m, from the axis to the wall (default: flat at the fill
        height); used to start a run late in a discharge.
    stop_on_failure : bool
        End the run at the last converged stage when a later stage fails to mesh or converge
        (recorded in ``end_reason``) instead of raising; without it only stages after the cut
        at the orifice plane may end the run so. The opening solve always raises.
    progress : granseg.progress.Progress, optional
        Hears the settling and the opening solve (their continuation levels) as the first
        ``opening_share`` of the work, then each stage: the fraction of the load discharged
        towards ``stop_mass_fraction``.
    opening_share : float
        Share of the work spent settling and opening the outlet: small for a full discharge
        of hundreds of stages, most of a short run (the Beverloo study).
    mesh : skfem.MeshTri, optional
        The starting mesh (:func:`starting_mesh`, or the file the mesh step wrote,
        :func:`granseg.fem.hopper.read_mesh`); without it the run builds it. Only with the
        default flat ``surface``.

    Returns
    -------
    DischargeResult
    """
    t_start = time.perf_counter()
    say = log or (lambda s: None)
    res = DischargeResult(cfg)
    g = cfg.geometry
    surf = flat_surface(g, n=cfg.surface_points) if surface is None else np.asarray(surface,
                                                                                    float)
    step_h = cfg.step_height if cfg.step_height is not None else 0.06 * cfg.fill_height
    if mesh is None:
        mesh = hopper_mesh(g, cfg.mesh_size, surface=surf, outlet_refine=cfg.outlet_refine)
    elif surface is not None:
        raise ParameterError("a starting mesh is the flat fill's: pass mesh or surface, not both")
    settling, opening, progress = members(
        progress, [0.1 * opening_share, 0.9 * opening_share, 1.0 - opening_share],
        ["settling", "outlet open", ""])
    # settle: outlet closed
    flow_c, x, _ = solve_stage(cfg, mesh, closed=True, progress=settling)
    u, _ = flow_c.split(x)
    res.settle_velocity = float(np.max(np.abs(u)))
    say(f"settled: max |u| = {res.settle_velocity:.3e} m/s, {mesh.nelements} elements")
    # open the outlet
    flow = _flow(cfg, mesh)
    flow, x, its = solve_stage(cfg, mesh, flow.project(x), progress=opening)
    t = 0.0
    discharged = 0.0
    m0 = cfg.density * axisym_volume(mesh)
    for stage in range(cfg.max_stages + 1):
        W = cfg.density * flow.flux(x, "outlet")
        mv = cfg.density * axisym_volume(mesh)
        res.times.append(t)
        res.rates.append(W)
        res.vessel_mass.append(mv)
        res.discharged_mass.append(discharged)
        res.surfaces.append(surf.copy())
        res.elements.append(mesh.nelements)
        res.iterations.append(its)
        zmid = 0.5 * cfg.fill_height
        res.index.append(flow_mode_index(cfg, flow, x) if surf[:, 1].min() > zmid + step_h
                         else float("nan"))
        res.outlet_speed.append(outlet_profile(cfg, flow, x)[1])
        if stage == 0:
            res.first_state = (flow, x)
        if keep_snapshots:
            u, p = flow.split(x)
            res.snapshots.append(export.snapshot_from_p2(flow.ub, u,
                                                         scalars={"pressure": (flow.pb, p)}))
        line = (f"stage {stage}: t={t:.3f} s W={W:.4f} kg/s M={mv:.4f} kg "
                f"discharged={discharged:.4f} kg elements={mesh.nelements} newton={its}"
                + (f" cut r_c={surf[0, 0] * 1e3:.2f} mm" if surface_is_cut(surf) else ""))
        reason = _end_reason(cfg, res, stage, m0)
        if progress is None:
            say(line)
        elif reason:
            progress.done(line)
        else:
            progress((1.0 - mv / m0) / max(1.0 - cfg.stop_mass_fraction, 1e-12), line)
        if reason:
            res.end_reason = reason
            say(f"{reason}: discharge ends")
            break
        # surface velocity (points nudged just inside the material)
        pts = surf.T.copy()
        pts[1] -= 1e-7
        pts[0, -1] -= 1e-7
        vel = velocity_at(flow, x, pts)
        vmax = max(float(np.max(np.abs(surface_rate(surf, vel, cfg.surface_scheme)))), 1e-12)
        dt = step_h / vmax
        dr = surf[1, 0] - surf[0, 0]
        dt = min(dt, 0.9 * dr / max(float(np.max(np.abs(vel[0]))), 1e-12))
        # do not overshoot the stopping mass by much
        if W > 0:
            dt = min(dt, cfg.step_mass_fraction * m0 / W,
                     max(mv - cfg.stop_mass_fraction * m0, 0.02 * m0) / W)
        dt = _limit_outlet_approach(cfg, surf, vel, dt)
        try:
            new = _advance_surface(cfg, surf, vel, dt)
        except ParameterError as exc:
            res.end_reason = f"free surface no longer meets the outlet ({exc})"
            say(f"{res.end_reason}: discharge ends")
            report(progress, 1.0, "end", force=True)
            break
        if surface_is_cut(new) and not surface_is_cut(surf):
            say(f"free surface reached the orifice plane at t={t + dt:.3f} s: region cut at "
                f"r_c={new[0, 0] * 1e3:.2f} mm")
        try:
            mesh_new = hopper_mesh(g, cfg.mesh_size, surface=new,
                                   outlet_refine=cfg.outlet_refine)
            flow_new = _flow(cfg, mesh_new)
            x0 = transfer(flow, x, flow_new)
            flow_new, x_new, its = solve_stage(cfg, mesh_new, x0)
        except (ConvergenceError, ParameterError) as exc:
            if not (surface_is_cut(new) or stop_on_failure):
                raise
            # the last residue on the cone (or, with stop_on_failure, any stage after the
            # opening): a stage that cannot be meshed or solved ends the run at the previous
            # (recorded, converged) stage
            res.end_reason = f"stage at t={t + dt:.3f} s failed ({exc})"
            say(f"{res.end_reason}: discharge ends")
            report(progress, 1.0, "end", force=True)
            break
        discharged += W * dt
        t += dt
        surf, mesh, flow, x = new, mesh_new, flow_new, x_new
    res.wall_time_s = time.perf_counter() - t_start
    return res
