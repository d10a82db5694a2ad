"""Discharge of a conical hopper: quasi-static axisymmetric flow with a descending free surface.

Physics. Dense granular material (bulk density ρ) as an incompressible regularised viscoplastic
fluid, Drucker–Prager yield |τ| = μ p matched to the Mohr–Coulomb friction angle φ (μ = sin φ,
cohesion c = 0; :mod:`granseg.fem.rheology`), Coulomb friction μ_w on the cone wall, gravity g
along −z and inertia ρ (u·∇)u, which sets the flow near the orifice where the pressure (and with
it the plastic strength) falls to zero. The elastic constants and the dilation angle of the
paper's elasto-plastic model do not enter a rigid-plastic, isochoric flow model (measured on the
drum by :mod:`granseg.fem.elastic`: E and nu change its velocity by ~1e-4, psi = 0.1 deg by ~2e-2).

Method. Hopper discharge is slow everywhere but in the orifice region, where the material
adjusts within ~D0 / √(g D0) ≈ 0.05 s, much faster than the surface descends. Each stage of the
discharge therefore solves the *steady* momentum balance (inertia included) on the current
material region (:class:`granseg.fem.axisym.AxisymFlow`, Taylor–Hood P2/P1, exact Newton),
warm-started from the previous stage; the free surface z = h(r, t) then moves by the kinematic
condition ∂h/∂t = u_z − u_r ∂h/∂r (explicit step limited by a height increment), its contact with
the wall sliding along the wall, and the vessel is remeshed (gmsh). The discharge rate is the
outlet mass flux W = ρ ∫ u·n 2π r ds; the discharged mass is W integrated with the same steps, so
the mass balance (vessel + discharged vs initial) measures the flow's discrete incompressibility
and the surface update.

Sequence: *settle* (outlet closed; the regularised rigid-plastic model's state at rest is
hydrostatic with zero velocity), *open the outlet* (traction-free orifice; Newton with
continuation in the regularisation λ), then the discharge stages. Funnel or mass flow is not
imposed; it is measured by the flow-mode index (speed next to the wall over speed on the axis at
mid-height of the cone) and compared with Jenike's conical mass-flow bound.

Numerical parameters (config values, recorded in every output): regularisation λ = 0.01 1/s
(reached by continuation from 1 1/s), floor viscosity η_min = 0.2 Pa s (of the order of the
collisional viscosity ρ d² γ̇ at the orifice; the rate falls by ~8 % from η_min = 0.05 to 0.2),
wall-slip scale ε = 1 mm/s, softplus pressure scale 5 Pa, Newton tolerance 1e-6 of the gravity
load.

Assumed dimensions (not in any source available): outlet 25 mm, no cylinder, conical fill to the
stated fill height; every output records them as ``assumed``.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import discharge
from .. import io as gio
from ..discharge import orifice_froude
from ..errors import ConvergenceError, ParameterError
from ..progress import members, report
from . import export
from .axisym import AxisymFlow, NewtonReport
from .hopper_mesh import (
    HopperGeometry,
    axisym_volume,
    cut_at_outlet,
    flat_surface,
    hopper_mesh,
    surface_is_cut,
)
from .rheology import DruckerPrager, MuI

SCENES = {"hopper55": (55.0, 0.105), "hopper15": (15.0, 0.210)}
#: Flow-mode index (wall speed over axis speed, :func:`flow_mode_index`) above which a hopper is
#: said to discharge in mass flow.
MASS_FLOW_INDEX = 0.3
ASSUMED = "outlet_diameter=0.025 m, no cylindrical section, conical fill to the stated fill height"


@dataclass(frozen=True)
class HopperConfig:
    """Parameters of a hopper discharge run (SI units; angles in degrees).

    Geometry defaults follow the paper (half-angle, fill height) and, where it is silent, the
    assumed values recorded in :data:`ASSUMED`. Material: Table 4 of the paper.
    """

    half_angle_deg: float = 55.0
    fill_height: float = 0.105
    outlet_diameter: float = 0.025
    cylinder_height: float | None = None
    density: float = 1500.0
    friction_angle: float = 18.4
    cohesion: float = 0.0
    wall_friction: float = 0.31
    gravity: float = 9.8
    rheology: str = "drucker_prager"
    matching: str = "plane_strain"
    particle_diameter: float = 2.24e-3
    particle_density: float = 2520.0
    regularisation: float = 0.01
    viscosity_min: float = 0.2
    friction_eps: float = 1e-3
    pressure_smoothing: float = 5.0
    friction_eps_continuation: bool = True
    mesh_size: float = 0.005
    outlet_refine: float = 0.4
    surface_points: int = 33
    surface_scheme: str = "upwind"
    step_height: float | None = None
    step_mass_fraction: float = 0.03
    stop_mass_fraction: float = 0.003
    stop_rate_fraction: float = 0.02
    max_stages: int = 1200
    steady_window: tuple[float, float] = (0.1, 0.5)
    grid_dx: float = 1e-3
    export_samples: int = 60
    newton_tol: float = 1e-6
    newton_maxiter: int = 40
    assumed: str = ASSUMED

    def __post_init__(self):
        for name in ("density", "gravity", "regularisation", "friction_eps", "mesh_size",
                     "grid_dx", "particle_diameter", "particle_density"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(f"{name}={v!r} must be positive")
        if self.wall_friction < 0:
            raise ParameterError(f"wall_friction={self.wall_friction!r} must be >= 0")
        if not 0.0 <= self.stop_mass_fraction < 1.0:
            raise ParameterError(f"stop_mass_fraction={self.stop_mass_fraction!r} not in [0, 1)")
        if not 0.0 <= self.stop_rate_fraction < 1.0:
            raise ParameterError(f"stop_rate_fraction={self.stop_rate_fraction!r} not in [0, 1)")
        if self.surface_points < 4:
            raise ParameterError(f"surface_points={self.surface_points!r} must be >= 4")
        if self.surface_scheme not in ("upwind", "central"):
            raise ParameterError(f"surface_scheme={self.surface_scheme!r}; expected upwind or "
                                 "central")
        if self.rheology not in ("drucker_prager", "mu_i"):
            raise ParameterError(f"rheology={self.rheology!r}; expected drucker_prager or mu_i")
        _ = self.geometry  # validates the geometry

    @property
    def geometry(self) -> HopperGeometry:
        return HopperGeometry(self.half_angle_deg, self.outlet_diameter, self.fill_height,
                              self.cylinder_height)

    def material(self, lam: float | None = None):
        """The rheology object at regularisation ``lam`` (1/s; default the configured one)."""
        lam = self.regularisation if lam is None else lam
        if self.rheology == "mu_i":
            return MuI(friction_angle=self.friction_angle, particle_diameter=self.particle_diameter,
                       particle_density=self.particle_density, density=self.density,
                       regularisation=lam, matching=self.matching,
                       viscosity_min=self.viscosity_min)
        return DruckerPrager(friction_angle=self.friction_angle, cohesion=self.cohesion,
                             density=self.density, regularisation=lam, matching=self.matching,
                             viscosity_min=self.viscosity_min)

    def attrs(self) -> dict:
        """Flat run parameters for file attributes (``assumed`` included)."""
        out = {}
        for k, v in asdict(self).items():
            out[f"hopper_{k}"] = "none" if v is None else (list(v) if isinstance(v, tuple) else v)
        out["assumed"] = self.assumed
        return out


def scene_config(scene: str, **overrides) -> HopperConfig:
    """Default configuration of scene ``hopper55`` or ``hopper15``, with keyword overrides."""
    if scene not in SCENES:
        raise ParameterError(f"scene={scene!r}; expected one of {tuple(SCENES)}")
    angle, height = SCENES[scene]
    return HopperConfig(half_angle_deg=angle, fill_height=height, **overrides)


def jenike_critical_angle(wall_friction: float, effective_angle_deg: float) -> float:
    """Jenike's conical mass-flow bound θ_c (deg) (approximation used by Leung et al. 2019).

    β = ½[φ_w + asin(sin φ_w / sin δ)], θ_c = 90° − ½ acos[(1 − sin δ)/(2 sin δ)] − β, with
    φ_w = atan μ_w. Returns NaN where the formula has no solution (δ too small).
    """
    phi_w = np.arctan(wall_friction)
    sd = np.sin(np.radians(effective_angle_deg))
    with np.errstate(invalid="ignore"):
        beta = 0.5 * (phi_w + np.arcsin(np.sin(phi_w) / sd))
        theta = np.pi / 2 - 0.5 * np.arccos((1 - sd) / (2 * sd)) - beta
    return float(np.degrees(theta))


# --------------------------------------------------------------------------------------------
# one quasi-static stage
# --------------------------------------------------------------------------------------------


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


def _continuation_levels(lam_final: float) -> list[float]:
    levels = [1.0]
    while levels[-1] / 2.0 > lam_final * 1.0001:
        levels.append(levels[-1] / 2.0)
    levels.append(lam_final)
    return [lv for lv in levels if lv >= lam_final]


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
    levels = _continuation_levels(cfg.regularisation)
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
    """Interpolate a state onto a new mesh (linear on the P2-split triangles; nearest value for
    points just outside the old region). Used as the Newton warm start."""
    import matplotlib.tri as mtri

    u, p = flow_old.split(x_old)
    snap = export.snapshot_from_p2(flow_old.ub, u, scalars={"p": (flow_old.pb, p)})
    tri = mtri.Triangulation(snap.points[:, 0], snap.points[:, 1], snap.triangles)
    finder = tri.get_trifinder()

    def at(values, pts):
        v = mtri.LinearTriInterpolator(tri, values, trifinder=finder)(pts[0], pts[1])
        v = np.ma.filled(v.astype(float), np.nan)
        bad = np.isnan(v)
        if np.any(bad):
            d2 = ((pts[0][bad, None] - snap.points[None, :, 0]) ** 2
                  + (pts[1][bad, None] - snap.points[None, :, 1]) ** 2)
            v[bad] = values[np.argmin(d2, axis=1)]
        return v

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


# --------------------------------------------------------------------------------------------
# free surface
# --------------------------------------------------------------------------------------------


def surface_rate(surf: np.ndarray, vel: np.ndarray, scheme: str = "upwind") -> np.ndarray:
    """∂h/∂t = u_z − u_r ∂h/∂r (m/s) at the surface points; ∂h/∂r upwinded along u_r (first
    order) or central (second order); zero on the axis by symmetry, one-sided at the inner end
    of a surface cut at the outlet plane."""
    r, h = surf[:, 0], surf[:, 1]
    if scheme == "central":
        dh = np.gradient(h, r)
    else:
        slope = np.diff(h) / np.diff(r)
        back = np.concatenate([[0.0], slope])  # (h_i - h_{i-1}) / dr, zero slope at the axis
        fwd = np.concatenate([slope, [slope[-1]]])
        if r[0] > 0.0:
            back[0] = slope[0]
        dh = np.where(vel[0] > 0, back, fwd)
    if r[0] <= 0.0:
        dh[0] = 0.0
    return vel[1] - vel[0] * dh


def _surface_heights(cfg: HopperConfig, surf: np.ndarray, vel: np.ndarray, dt: float):
    """Surface heights (m) at the radii of ``surf`` after a kinematic step ``dt`` (s)."""
    h_new = surf[:, 1] + dt * surface_rate(surf, vel, cfg.surface_scheme)
    if not surface_is_cut(surf):
        # the axis point has no upwind side; a symmetric surface is h ≈ a + c r² near r = 0, so
        # take it from its two neighbours (without this a one-point needle grows on the axis)
        h_new[0] = (4.0 * h_new[1] - h_new[2]) / 3.0
    return h_new


def _advance_surface(cfg: HopperConfig, surf: np.ndarray, vel: np.ndarray, dt: float):
    """Kinematic update of the surface polyline; returns the new polyline ending on the wall
    and starting on the axis or, once it has reached the orifice plane, on the outlet (cut by
    :func:`granseg.fem.hopper_mesh.cut_at_outlet`; the end point slides along z = 0)."""
    g = cfg.geometry
    r = surf[:, 0]
    h_new = _surface_heights(cfg, surf, vel, dt)
    cut = surface_is_cut(surf)
    if cut and h_new[0] > 0.0:
        # the material at the lower contact stays on the outlet plane (it cannot lift off)
        h_new[0] = 0.0
    zw = g.wall_height(r)
    f = h_new - zw
    # above the cone-cylinder junction the wall is vertical: the contact point stays at the
    # cylinder radius and slides down the wall with the surface
    on_cylinder = g.cylinder_height is not None and h_new[-1] > g.cylinder_height
    if on_cylinder:
        rc = r[-1]
    elif f[-1] <= 0:
        k = np.nonzero(f > 0)[0]
        if k.size == 0:
            raise ConvergenceError("free surface fell below the wall everywhere")
        i = k[-1]
        s = f[i] / (f[i] - f[i + 1])
        rc = r[i] + s * (r[i + 1] - r[i])
    else:
        slope = (h_new[-1] - h_new[-2]) / (r[-1] - r[-2])
        tw = 1.0 / np.tan(np.radians(cfg.half_angle_deg))
        # h_new[-1] + slope (rc - r[-1]) = (rc - R0) tw
        rc = (h_new[-1] - slope * r[-1] + g.outlet_radius * tw) / (tw - slope)
    rc = float(rc)
    z_contact = float(h_new[-1]) if on_cylinder else float(g.wall_height(rc))
    poly = np.column_stack([r, h_new])
    keep = poly[:, 0] < rc
    poly = np.vstack([poly[keep], [rc, z_contact]])
    if cut or np.any(poly[:, 1] <= 0.0):
        poly, _ = cut_at_outlet(g, poly)
    r0 = poly[0, 0]
    n = cfg.surface_points
    rn = np.linspace(r0, rc, n)
    hn = np.interp(rn, poly[:, 0], poly[:, 1])
    hn[0] = poly[0, 1]
    hn[-1] = z_contact
    return np.column_stack([rn, hn])


# --------------------------------------------------------------------------------------------
# the discharge
# --------------------------------------------------------------------------------------------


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


def _limit_outlet_approach(cfg: HopperConfig, surf, vel, dt: float) -> float:
    """Step (s) so that a surface not yet cut does not end a step just above the orifice plane.

    A surface left within z_thin = ½ × the outlet element size of z = 0 would leave a sliver of
    degenerate elements; the step is instead stretched (by at most 4×) to carry the lowest
    point to −z_thin, where the region is cut at the outlet plane. The material moved below
    z = 0 (volume ~ z_thin × the small cut area) is not counted as discharged; it shows in the
    mass balance."""
    if surface_is_cut(surf):
        return dt
    z_thin = 0.5 * cfg.mesh_size * cfg.outlet_refine

    def hmin(d):
        return float(np.min(_surface_heights(cfg, surf, vel, d)))

    if hmin(dt) >= z_thin:
        return dt
    hi = 4.0 * dt
    if hmin(hi) > -z_thin:
        return dt
    lo = 0.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if hmin(mid) > -z_thin:
            lo = mid
        else:
            hi = mid
    return hi


def run_discharge(cfg: HopperConfig, *, keep_snapshots: bool = True, log=None,
                  surface=None, stop_on_failure: bool = False,
                  progress=None, opening_share: float = 0.05) -> DischargeResult:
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
        of hundreds of stages, about half for a short run (the Beverloo study).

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
    mesh = hopper_mesh(g, cfg.mesh_size, surface=surf, outlet_refine=cfg.outlet_refine)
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


# --------------------------------------------------------------------------------------------
# outputs
# --------------------------------------------------------------------------------------------


def contract_axes(cfg: HopperConfig):
    """Cell centres (x = r, y = z) of the export grid covering the initial fill (m)."""
    g = cfg.geometry
    rmax = float(g.wall_radius(cfg.fill_height))
    return export.contract_grid(0.0, rmax, 0.0, cfg.fill_height, cfg.grid_dx,
                                geometry="axisymmetric")


def outlet_mask(cfg: HopperConfig, x, y) -> np.ndarray:
    """Outlet cells (ny, nx): the bottom row of cells inside the orifice radius."""
    mask = np.zeros((y.size, x.size), bool)
    dx = x[1] - x[0]
    mask[0, (x + 0.5 * dx) <= cfg.geometry.outlet_radius + 1e-12] = True
    return mask


def _first_cut_stage(res: DischargeResult):
    """Index of the first stage whose region is cut at the outlet plane (None if none is)."""
    cut = [i for i, sf in enumerate(res.surfaces) if surface_is_cut(np.asarray(sf))]
    return cut[0] if cut else None


def summary(res: DischargeResult, scene: str | None = None) -> dict:
    """The run's figures (SI units) for ``summary.json``."""
    cfg = res.config
    idx = np.asarray(res.index, float)
    idx = idx[np.isfinite(idx)]
    return {
        "scene": scene,
        "discharge_rate_kg_s": res.steady_rate(),
        "flow_mode_index": float(res.index[0]),
        "flow_mode_index_median": float(np.median(idx)) if idx.size else float("nan"),
        "flow_mode": "mass" if res.index[0] > MASS_FLOW_INDEX else "funnel",
        "jenike_critical_half_angle_deg": {
            str(d): jenike_critical_angle(cfg.wall_friction, d) for d in (25.0, 35.0, 50.0)
        },
        "mass_balance_error": res.mass_balance_error(),
        "initial_mass_kg": res.initial_mass,
        "final_vessel_mass_kg": res.vessel_mass[-1],
        "discharged_mass_kg": res.discharged_mass[-1],
        "discharge_time_s": res.times[-1],
        "final_mass_fraction": res.vessel_mass[-1] / res.initial_mass,
        "discharged_fraction": res.discharged_mass[-1] / res.initial_mass,
        "cut_stage": _first_cut_stage(res),
        "end_reason": res.end_reason,
        "stages": len(res.times),
        "elements": int(res.elements[0]),
        "elements_last": int(res.elements[-1]),
        "newton_iterations_total": int(np.sum(res.iterations)),
        "settled_max_speed_m_s": res.settle_velocity,
        "wall_time_s": res.wall_time_s,
        "assumed": cfg.assumed,
        "config": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(cfg).items()},
    }


def plot_speed(res: DischargeResult, path, stages=None) -> Path:
    """PNG of the velocity magnitude on the FEM mesh at selected stages, mirrored about the
    axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.tri as mtri

    cfg = res.config
    n = len(res.snapshots)
    stages = [0, n // 2, n - 1] if stages is None else stages
    stages = sorted(set(s for s in stages if 0 <= s < n))
    fig, axes = plt.subplots(1, len(stages), figsize=(3.6 * len(stages) + 1.0, 3.4),
                             squeeze=False, layout="constrained")
    vmax = max(float(np.max(np.hypot(*res.snapshots[s].velocity.T))) for s in stages)
    for ax, s in zip(axes[0], stages, strict=True):
        snap = res.snapshots[s]
        speed = np.hypot(snap.velocity[:, 0], snap.velocity[:, 1])
        norm = matplotlib.colors.LogNorm(vmin=max(vmax * 1e-4, 1e-9), vmax=vmax)
        for sign in (1, -1):
            tri = mtri.Triangulation(sign * snap.points[:, 0], snap.points[:, 1], snap.triangles)
            cs = ax.tripcolor(tri, np.maximum(speed, vmax * 1e-4), shading="gouraud", norm=norm,
                              cmap="viridis")
        ax.set_aspect("equal")
        ax.set_title(f"t = {res.times[s]:.2f} s, W = {res.rates[s]:.3f} kg/s", fontsize=9)
        ax.set_xlabel("r (m)")
    axes[0][0].set_ylabel("z (m)")
    fig.colorbar(cs, ax=axes[0].tolist(), label="|u| (m/s)", shrink=0.8)
    fig.suptitle(f"{cfg.half_angle_deg:g}° hopper, D0 = {cfg.outlet_diameter * 1e3:g} mm "
                 f"(assumed), index = {res.index[0]:.3f}", fontsize=10)
    path = Path(path)
    with gio.atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130, format="png")
    plt.close(fig)
    return path


def write_outputs(res: DischargeResult, fields_path, scene: str | None = None) -> dict:
    """Write the contract file ``fields_path`` and, beside it, native output (``native/*.vtu``
    + ``.pvd``), ``summary.json``, ``discharge.csv`` (W(t), masses) and ``speed.png``."""
    cfg = res.config
    fields_path = Path(fields_path)
    out = fields_path.parent
    x, y = contract_axes(cfg)
    mask = outlet_mask(cfg, x, y)
    summ = summary(res, scene)
    attrs = cfg.attrs()
    attrs.update({k: v for k, v in cfg.material().describe().items() if v is not None})
    attrs.update(discharge_rate_kg_s=summ["discharge_rate_kg_s"],
                 flow_mode_index=summ["flow_mode_index"],
                 mass_balance_error=summ["mass_balance_error"],
                 method="quasi-static stages (steady Navier-Stokes, regularised Drucker-Prager, "
                        "Coulomb wall) with kinematic free-surface update")
    attrs = {k: (int(v) if isinstance(v, bool) else v) for k, v in attrs.items()}
    times = np.asarray(res.times)
    # stages evenly spread in time for the contract file (the ADS interpolates linearly)
    pick = np.unique(np.searchsorted(times, np.linspace(0.0, times[-1],
                                                         max(cfg.export_samples, 1))))
    pick = np.unique(np.clip(np.append(pick, times.size - 1), 0, times.size - 1))
    attrs["stages_exported"] = int(pick.size)
    if pick.size == 1:
        export.export_flow(fields_path, res.snapshots[0], x, y, geometry="axisymmetric",
                           outlet=mask, title=f"granseg FEM hopper flow ({scene})", **attrs)
    else:
        export.export_flow(fields_path, [res.snapshots[i] for i in pick], x, y,
                           times=times[pick], geometry="axisymmetric", outlet=mask,
                           title=f"granseg FEM hopper flow ({scene})", **attrs)
    export.write_native_series(out / "native" / "flow.pvd", res.snapshots, times)
    rows = ["time_s,discharge_rate_kg_s,vessel_mass_kg,discharged_mass_kg,flow_mode_index,"
            "elements"]
    for i in range(times.size):
        rows.append(f"{times[i]:.6g},{res.rates[i]:.6g},{res.vessel_mass[i]:.6g},"
                    f"{res.discharged_mass[i]:.6g},{res.index[i]:.6g},{res.elements[i]}")
    gio.write_text("\n".join(rows) + "\n", out / "discharge.csv")
    plot_speed(res, out / "speed.png")
    gio.write_text(json.dumps(summ, indent=2, default=float) + "\n", out / "summary.json")
    return summ


def write_mesh(cfg: HopperConfig, path) -> Path:
    """Native mesh of the initial fill (``.vtu``, cell data ``boundary`` absent; facets named in
    the field data of the sibling ``.json``) for the ``generate_mesh`` rule."""
    import meshio

    path = Path(path)
    mesh = hopper_mesh(cfg.geometry, cfg.mesh_size, surface=flat_surface(
        cfg.geometry, n=cfg.surface_points), outlet_refine=cfg.outlet_refine)
    pts = np.column_stack([mesh.p.T, np.zeros(mesh.p.shape[1])])
    m = meshio.Mesh(pts, [("triangle", mesh.t.T)])
    with gio.atomic_path(path) as tmp:
        meshio.write(tmp, m, file_format="vtu")
    info = {"elements": int(mesh.nelements), "nodes": int(mesh.p.shape[1]),
            "boundaries": {k: mesh.facets[:, v].T.tolist() for k, v in mesh.boundaries.items()},
            "volume_m3": axisym_volume(mesh), "assumed": cfg.assumed,
            "config": {k: (list(v) if isinstance(v, tuple) else v)
                       for k, v in asdict(cfg).items()}}
    gio.write_text(json.dumps(info) + "\n", path.with_suffix(".json"))
    return path


def save_result(res: DischargeResult, path) -> Path:
    """Store a discharge run (series and every stage's snapshot) as ``.npz`` (solve_flow)."""
    path = Path(path)
    arrays = {
        "config": np.array(json.dumps(asdict(res.config))),
        "times": np.asarray(res.times), "rates": np.asarray(res.rates),
        "vessel_mass": np.asarray(res.vessel_mass),
        "discharged_mass": np.asarray(res.discharged_mass),
        "elements": np.asarray(res.elements), "iterations": np.asarray(res.iterations),
        "index": np.asarray(res.index), "outlet_speed": np.asarray(res.outlet_speed),
        "settle_velocity": np.asarray(res.settle_velocity),
        "wall_time_s": np.asarray(res.wall_time_s),
        "end_reason": np.array(res.end_reason),
    }
    for i, (snap, surf) in enumerate(zip(res.snapshots, res.surfaces, strict=True)):
        arrays[f"s{i}_points"] = snap.points
        arrays[f"s{i}_triangles"] = snap.triangles
        arrays[f"s{i}_velocity"] = snap.velocity
        arrays[f"s{i}_pressure"] = np.asarray(snap.point_data.get("pressure", []))
        arrays[f"s{i}_surface"] = surf
    with gio.atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
    return path


def load_result(path) -> DischargeResult:
    """Read a run written by :func:`save_result` (export_fields)."""
    with np.load(path, allow_pickle=False) as z:
        cdict = json.loads(str(z["config"]))
        cdict["steady_window"] = tuple(cdict["steady_window"])
        res = DischargeResult(HopperConfig(**cdict))
        for k in ("times", "rates", "vessel_mass", "discharged_mass", "elements", "iterations",
                  "index"):
            setattr(res, k, z[k].tolist())
        res.outlet_speed = list(z["outlet_speed"])
        res.settle_velocity = float(z["settle_velocity"])
        res.wall_time_s = float(z["wall_time_s"])
        res.end_reason = str(z["end_reason"]) if "end_reason" in z else ""
        for i in range(len(res.times)):
            pdata = {"pressure": z[f"s{i}_pressure"]} if z[f"s{i}_pressure"].size else {}
            res.snapshots.append(export.Snapshot(z[f"s{i}_points"], z[f"s{i}_triangles"],
                                                 z[f"s{i}_velocity"], pdata))
            res.surfaces.append(z[f"s{i}_surface"])
    return res


# --------------------------------------------------------------------------------------------
# studies
# --------------------------------------------------------------------------------------------


def _fit_beverloo(D0, W, density, gravity, k, d):
    """Fit W = C ρ √g (D0 − k d)^n: returns (n, C at the fitted n, C at n = 5/2)."""
    a = np.asarray(D0) - k * d
    n, lnc = np.polyfit(np.log(a), np.log(np.asarray(W) / (density * np.sqrt(gravity))), 1)
    c25 = float(np.exp(np.mean(np.log(np.asarray(W) / (density * np.sqrt(gravity) * a**2.5)))))
    return float(n), float(np.exp(lnc)), c25


def beverloo_study(cfg: HopperConfig, diameters=(0.020, 0.025, 0.030), *, k: float = 1.5,
                   discharged_fraction: float = 0.15, log=None, progress=None) -> dict:
    """Steady-phase discharge rates for several outlet diameters and the Beverloo fit.

    Each run opens the outlet and discharges ``discharged_fraction`` of its mass (the rate is
    steady from the opening on, cf. ``discharge.csv`` of a full run); W is the median over those
    stages. A stage after the opening that fails to converge ends that run at its last converged
    stage (``stages`` and ``end_reasons`` record it); a run needs one stage beyond the opening.
    Fits: W = C ρ √g (D0 − k d)^n with n free, C at n = 5/2, and the same with k = 0; the
    orifice Froude number of each run (:func:`granseg.discharge.orifice_froude`) beside the
    correlations of :func:`granseg.discharge.correlations` (Beverloo with and without k d,
    Rose & Tanaka, Brown & Richards, and Johanson where the run is in mass flow).
    ``progress`` (a :class:`granseg.progress.Progress`) hears each run as its part of the study.
    """
    rates, walls, spread, stages, reasons, modes = [], [], [], [], [], []
    for i, D0 in enumerate(diameters):
        c = replace(cfg, outlet_diameter=float(D0), stop_mass_fraction=1 - discharged_fraction,
                    steady_window=(0.0, 1.0))
        part = None if progress is None else progress.part(
            i, len(diameters), f"outlet {i + 1} of {len(diameters)}, D0 = {D0 * 1e3:.1f} mm")
        r = run_discharge(c, keep_snapshots=False, log=log, stop_on_failure=True,
                          progress=part, opening_share=0.5)
        if len(r.rates) < 2:
            raise ConvergenceError(f"Beverloo study, outlet_diameter={D0!r}: only the opening "
                                   f"converged ({r.end_reason})")
        rates.append(r.steady_rate())
        spread.append(float(np.ptp(r.rates) / np.mean(r.rates)))
        walls.append(r.wall_time_s)
        stages.append(len(r.rates))
        reasons.append(r.end_reason)
        modes.append("mass" if r.index[0] > MASS_FLOW_INDEX else "funnel")
    n, c_fit, c25 = _fit_beverloo(diameters, rates, cfg.density, cfg.gravity, k,
                                  cfg.particle_diameter)
    n0, _, c0 = _fit_beverloo(diameters, rates, cfg.density, cfg.gravity, 0.0,
                              cfg.particle_diameter)
    return {
        "outlet_diameters_m": [float(d) for d in diameters],
        "discharge_rates_kg_s": rates,
        "rate_relative_spread": spread,
        "beverloo_reference_kg_s": [
            float(0.58 * cfg.density * np.sqrt(cfg.gravity) * (d - k * cfg.particle_diameter)
                  ** 2.5) for d in diameters],
        "beverloo_k": k,
        "particle_diameter_m": cfg.particle_diameter,
        "orifice_froude": [float(f) for f in orifice_froude(rates, diameters, cfg.density,
                                                            cfg.gravity)],
        "beverloo_froude": [float(f) for f in orifice_froude(
            [0.58 * cfg.density * np.sqrt(cfg.gravity) * (d - k * cfg.particle_diameter) ** 2.5
             for d in diameters], diameters, cfg.density, cfg.gravity)],
        "fitted_exponent": n,
        "fitted_C_free_exponent": c_fit,
        "C_at_exponent_2.5": c25,
        "fitted_exponent_k0": n0,
        "C_at_exponent_2.5_k0": c0,
        "beverloo_C_reference": 0.58,
        "flow_modes": modes,
        "correlations_froude": discharge.correlations(
            cfg.half_angle_deg, diameters, cfg.particle_diameter,
            mass_flow=all(m == "mass" for m in modes)),
        "correlation_sources": discharge.SOURCES,
        "wall_time_s": walls,
        "stages": stages,
        "end_reasons": reasons,
    }


def mesh_study(cfg: HopperConfig, sizes=(0.008, 0.0057, 0.004), *, n_points: int = 10,
               progress=None) -> dict:
    """Table 1 hopper row: the open-outlet flow on successively finer meshes.

    For each level: element count, wall time of the settle + open-outlet solve, the downward speed
    at ``n_points`` points across the orifice, and the mean relative difference of those speeds to
    the next finer level (the paper's "averaged velocity difference"). ``progress`` (a
    :class:`granseg.progress.Progress`) hears each level, weighted by its element count.
    """
    levels = []
    parts = members(progress, [h**-2 for h in sizes],
                    [f"level {i + 1} of {len(sizes)}, h = {h:g} m" for i, h in enumerate(sizes)])
    for h, part in zip(sizes, parts, strict=True):
        c = replace(cfg, mesh_size=float(h))
        t0 = time.perf_counter()
        flow2, x, _ = open_outlet_state(c, progress=part)
        mesh = flow2.mesh
        wall = time.perf_counter() - t0
        r, v = outlet_profile(c, flow2, x, n_points)
        levels.append({"mesh_size_m": float(h), "elements": int(mesh.nelements),
                       "wall_time_s": wall, "outlet_speed_m_s": v.tolist(),
                       "discharge_rate_kg_s": c.density * flow2.flux(x, "outlet")})
    for a, b in zip(levels[:-1], levels[1:], strict=True):
        va, vb = np.asarray(a["outlet_speed_m_s"]), np.asarray(b["outlet_speed_m_s"])
        a["difference_to_next"] = float(np.mean(np.abs(va - vb) / np.abs(vb)))
    return {"levels": levels, "points": n_points}
