"""One quasi-static stage of a hopper discharge: the steady flow on the current material region
(with its regularisation continuation), the settled and opened vessel, the transfer between
meshes and the measures of a stage (flow-mode index, outlet speed profile)."""

from __future__ import annotations

import numpy as np

from ...errors import ConvergenceError
from ...progress import members, report
from .. import export
from ..axisym import AxisymFlow
from ..hopper_mesh import (
    hopper_mesh,
)
from ..newton import NewtonReport, continuation_levels
from .config import HopperConfig


def _flow(cfg: HopperConfig, mesh, lam=None, closed=False) -> AxisymFlow:
    walls = ("wall", "outlet") if closed else ("wall",)
    # the wall slip regularisation follows the bulk one during continuation (both are creep
    # scales: λ times a length of the order of the slip-velocity scale ε / λ_final)
    eps = cfg.friction_eps
    if lam is not None and cfg.friction_eps_continuation:
        eps = max(cfg.friction_eps, cfg.friction_eps * lam / cfg.regularisation)
    return AxisymFlow(mesh, cfg.material(lam), cfg.density, cfg.gravity, axis="axis",
                      walls=walls, friction={"wall": cfg.wall_friction},
                      friction_eps=eps, inertia=True,
                      pressure_smoothing=cfg.pressure_smoothing)


def solve_stage(cfg: HopperConfig, mesh, x0=None, *, closed=False, history=None,
                progress=None):
    """Steady flow on ``mesh`` at the configured regularisation.

    Tries Newton from ``x0`` directly; if that fails, continues in λ from 1 1/s down.
    ``progress`` (a :class:`granseg.progress.Progress`) hears the direct attempt's iterates,
    then each continuation level as a share of the levels done and still to come.

    Returns
    -------
    flow : AxisymFlow
    x : ndarray
        Velocity–pressure state.
    iterations : int
        Newton iterations spent.
    """
    if x0 is None:
        flow = _flow(cfg, mesh, closed=closed)
        x0 = flow.zero_state()
        x0[flow.nu:] = cfg.density * cfg.gravity * np.maximum(mesh.p[1].max() - mesh.p[1], 0.0)
    its = 0
    failures = []
    try:
        flow = _flow(cfg, mesh, closed=closed)
        x, rep = flow.solve(x0, tol=cfg.newton_tol, maxiter=min(25, cfg.newton_maxiter),
                            report=NewtonReport(progress=progress))
        report(progress, 1.0, f"converged in {rep.iterations} Newton iterations")
        return flow, x, rep.iterations
    except ConvergenceError as exc:
        failures.append(str(exc))
    x = x0
    levels = continuation_levels(1.0, cfg.regularisation, 2.0)
    lam_ok = None
    refinements = done = 0
    while levels:
        lam = levels[0]
        flow = _flow(cfg, mesh, lam, closed=closed)
        rep = NewtonReport()
        try:
            xn, rep = flow.solve(x, tol=cfg.newton_tol, maxiter=cfg.newton_maxiter, report=rep)
        except ConvergenceError as exc:
            final = len(levels) == 1
            if (not final and rep.state is not None and rep.residuals
                    and min(rep.residuals) < 1e-3):
                # an intermediate continuation level only guides the path: go on from its
                # best iterate; the final level must converge
                x = rep.state
                levels.pop(0)
                its += rep.iterations
                continue
            if lam_ok is None or refinements >= 6:
                raise ConvergenceError(
                    f"hopper stage did not converge at regularisation {lam:.3g} 1/s "
                    f"({mesh.nelements} elements): {exc}; direct attempt: {failures[0]}"
                ) from None
            # a smaller continuation step from the last converged level
            levels.insert(0, float(np.sqrt(lam_ok * lam)))
            refinements += 1
            continue
        x, lam_ok = xn, lam
        levels.pop(0)
        its += rep.iterations
        done += 1
        report(progress, done / (done + len(levels)), f"continuation at regularisation "
               f"{lam:.3g} 1/s converged in {rep.iterations} Newton iterations")
    if history is not None:
        history.append(failures[0])
    return flow, x, its


def open_outlet_state(cfg: HopperConfig, mesh=None, progress=None):
    """Settle with the outlet closed, then open it: the flow of the full vessel (``progress``:
    a :class:`granseg.progress.Progress` hearing the settling as a tenth of the work and the
    opening as the rest).

    Returns
    -------
    flow : AxisymFlow
    x : ndarray
    settle_speed : float
        Largest speed (m/s) of the settled state.
    """
    if mesh is None:
        mesh = hopper_mesh(cfg.geometry, cfg.mesh_size, outlet_refine=cfg.outlet_refine)
    # settling converges in a few iterates from the hydrostatic guess; opening is the work
    settling, opening = members(progress, [1, 9], ["settling", "outlet open"])
    flow_c, x, _ = solve_stage(cfg, mesh, closed=True, progress=settling)
    settle = float(np.max(np.abs(flow_c.split(x)[0])))
    flow = _flow(cfg, mesh)
    flow, x, _ = solve_stage(cfg, mesh, flow.project(x), progress=opening)
    return flow, x, settle


def transfer(flow_old: AxisymFlow, x_old, flow_new: AxisymFlow):
    """Interpolate a state onto a new mesh (:func:`granseg.fem.export.sampler`: linear on the
    P2-split triangles, nearest value for points just outside the old region). Used as the
    Newton warm start."""
    u, p = flow_old.split(x_old)
    snap = export.snapshot_from_p2(flow_old.ub, u, scalars={"p": (flow_old.pb, p)})
    at = export.sampler(snap)
    x = flow_new.zero_state()
    loc = flow_new.ub.doflocs
    x[0:flow_new.nu:2] = at(snap.velocity[:, 0], loc[:, 0::2])
    x[1:flow_new.nu:2] = at(snap.velocity[:, 1], loc[:, 1::2])
    x[flow_new.nu:] = at(snap.point_data["p"], flow_new.mesh.p)
    return flow_new.project(x)


def velocity_at(flow: AxisymFlow, x, pts) -> np.ndarray:
    """Velocity (2, n) (m/s) at points ``pts`` (2, n) inside the mesh (exact P2 evaluation)."""
    u, _ = flow.split(x)
    pts = np.array(pts, float)
    mesh = flow.mesh
    finder = mesh.element_finder()
    centroids = mesh.p[:, mesh.t].mean(axis=1)
    for i in range(pts.shape[1]):
        try:
            finder(pts[0, i:i + 1], pts[1, i:i + 1])
        except ValueError:
            # a point on (or round-off outside) the boundary: pull it a little towards the
            # centroid of the nearest triangle, which lies inside that triangle
            k = int(np.argmin(np.sum((centroids - pts[:, i:i + 1]) ** 2, axis=0)))
            pts[:, i] += 1e-3 * (centroids[:, k] - pts[:, i])
    vals = flow.ub.probes(pts) @ u
    n = pts.shape[1]
    return np.vstack([vals[:n], vals[n:]])


def flow_mode_index(cfg: HopperConfig, flow: AxisymFlow, x, height: float | None = None,
                    inset: float | None = None) -> float:
    """Speed next to the wall over speed on the axis at ``height`` (m; default mid-height of the
    initial fill), the wall point ``inset`` (m; default D0/10) inside the wall along r."""
    g = cfg.geometry
    z = 0.5 * cfg.fill_height if height is None else height
    d = 0.1 * cfg.outlet_diameter if inset is None else inset
    rw = float(g.wall_radius(z))
    v = velocity_at(flow, x, np.array([[0.0, rw - d], [z, z]]))
    speed = np.hypot(v[0], v[1])
    return float(speed[1] / speed[0]) if speed[0] > 0 else float("nan")


def outlet_profile(cfg: HopperConfig, flow: AxisymFlow, x, n: int = 10) -> tuple:
    """Radii (m) and downward speeds (m/s) at ``n`` points evenly spread across the outlet
    segment of the mesh (the orifice, or r_c..D0/2 once the region is cut at the outlet plane)."""
    R0 = cfg.geometry.outlet_radius
    mesh = flow.mesh
    r_lo = float(np.min(mesh.p[0, mesh.facets[:, mesh.boundaries["outlet"]]]))
    r = r_lo + (R0 - r_lo) * (np.arange(n) + 0.5) / n
    v = velocity_at(flow, x, np.vstack([r, np.zeros(n)]))
    return r, -v[1]
