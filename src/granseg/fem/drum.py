"""The rotating-drum scene: steady plane granular flow with a computed free surface.

Physics. A drum of radius ``R`` filled to ``fill_fraction`` rotates counter-clockwise at ``omega``
about its axis; gravity is ``-g e_y``. In the lab frame the flow is steady: the bed is lifted by
the wall and flows down a thin surface layer. Unknowns are velocity and pressure of an
incompressible regularised viscoplastic continuum (:mod:`granseg.fem.rheology`: Drucker–Prager
matched to the Mohr–Coulomb angle, or μ(I)) with inertia, solved with Taylor–Hood P2/P1 elements
and Newton's method (:mod:`granseg.fem.forms`), after continuation in the regularisation rate
lambda and in the viscosity floor eta_min. The drum wall has no penetration and regularised Coulomb
friction ``mu_w`` against the rotating wall. The pressure that sets the yield stress and the wall's
normal stress is, by default, the lithostatic estimate ``rho g cos(theta) d`` (d the distance below
the current computed surface, theta its chord angle; exact for a uniform inclined layer): with the
solved pressure in the yield stress Newton's method did not converge on this problem
(``yield_pressure="solved"`` keeps that option). The momentum balance uses the solved pressure. The
free surface is traction-free and **computed**: it must be a streamline of the steady flow
(kinematic condition ``u . n = 0``). It is found by quasi-steady pseudo-time steps of the surface
polyline with its normal velocity, ``dX/dtau = (u . n) n``, a steady Newton solve after each step
on the moved mesh (harmonic mesh motion with the wall vertices sliding on the circle; gmsh
remeshing if an element would invert), with the contact points sliding on the wall and a uniform
normal shift restoring the material area after each step. Steady state is declared when ``max |u .
n| / max |u|`` on the surface falls below ``kinematic_tol``.

Elastic constants and dilation. E, nu and the dilation angle psi of the paper's Mohr–Coulomb model
do not enter: the flow is isochoric and rigid-plastic. Their effect is measured, not argued, by
``check_elastic_constants`` (:mod:`granseg.fem.elastic`, :mod:`granseg.fem.evp_layer`;
``results/drum/flow/elastic_check.json``), which re-solves the stored state on its own mesh and
free surface with ``div u = sin(psi) gamma_dot - u . grad(p) / K``. On the 3 mm mesh (1389
triangles) E = 3.65 MPa and nu = 0.065 alone changed the velocity field by 1.3e-4 (L2, relative)
and delta0 by 5e-5 (E / 100: 1.3e-2, so the measurement resolves an elastic effect); psi =
0.1 deg changed the velocity by 1.9e-2 and delta0 by -0.5 % (psi = 1 deg: 0.16 and -4 %), and a
sustained psi = 0.1 deg would swell the section by 0.65 % per second (net source 6.5e-3 s-1),
which an isochoric critical-state flow does not do and a constant psi cannot stop. Shear
elasticity, in a 1-D flowing layer of depth delta0 at the repose angle, has a Deborah number
``tau / G = 5e-5``; its steady velocity equals the rigid one to round-off (1.6e-16) and its
start-up differs by at most 1.1e-3 of the steady surface speed (elastic waves).

Definitions of the reported figures:

- ``delta0_m``: flowing-layer thickness, the depth below the free surface, along the surface normal,
  at which the lab-frame streamwise velocity changes sign (the layer base of the thin-layer
  kinematics); maximum over stations along the surface. ``delta_centre_m`` is its value at the
  surface midpoint.
- ``repose_angle_deg``: dynamic angle of repose, the slope of a least-squares line through the
  surface points in the central half of the surface (``|s| < L / 2``); the chord angle is also
  given.
- ``kinematic_residual``: ``max |u . n| / max |u|`` over the surface vertices, the contact points
  excluded (the contact lines are velocity singularities of a rotating wall).

Public API: :class:`DrumParameters`, :func:`solve_drum` -> :class:`DrumSolution`,
:func:`summary`, :func:`write_outputs`, :func:`surface_profile`, :func:`figure4_data`,
:func:`mesh_study`.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from .. import io as gio
from ..errors import ConvergenceError, ParameterError
from ..progress import report
from . import export
from .forms import PlanarFlow, circle_wall, vector_dofs
from .mesh import DrumMesh, drum_section
from .rheology import DruckerPrager, MuI


@dataclass(frozen=True)
class DrumParameters:
    """All parameters of a drum flow run (SI units; defaults from the paper, Table 2).

    Parameters
    ----------
    radius : float
        R (m).
    fill_fraction : float
        Filled share of the disk area (1).
    omega : float
        Rotation rate (rad s-1), counter-clockwise.
    gravity : float
        g (m s-2) along -y.
    density, friction_angle, cohesion : float
        Bulk density (kg m-3), Mohr–Coulomb angle (deg), cohesion (Pa).
    wall_friction : float
        Coulomb wall friction coefficient mu_w (1).
    rheology : str
        ``drucker_prager`` or ``mu_i``.
    matching : str
        Mohr–Coulomb to Drucker–Prager matching (``plane_strain``: mu = sin phi; ``tan``).
    particle_diameter, particle_density : float
        d (m) and grain density rho_p (kg m-3) of μ(I) (rho_p [assumed]).
    regularisation : float
        Final lambda (s-1); continuation starts at ``regularisation_start``.
    viscosity_min : float
        Final eta_min (Pa s). A numerical floor needed for convergence (the near-surface skin
        has p -> 0 and, with inertia, cell Reynolds numbers >> 1 without it); it also acts as
        a Newtonian "collisional" viscosity and thickens the layer, so it is a model choice:
        Drucker–Prager runs at 3 mm gave delta0 ~ 13.0 mm at 0.05 Pa s and ~ 14.4 mm at
        0.1 Pa s (the default), and did not converge at 0.03 Pa s.
    viscosity_min_start : float
        eta_min during the lambda continuation, then lowered to ``viscosity_min``.
    pressure_smoothing : float
        Width (Pa) of the smooth positive part of p in the rheology and the wall law.
    size_surface : float
        Element size (m) in the flowing layer and spacing of the surface points.
    size_wall : float or None
        Element size deep in the bed (default 2.5 size_surface).
    refine_depth : float or None
        Depth (m) refined at size_surface (default 0.3 R).
    slip_regularisation : float
        Final eps (m s-1) of the wall friction law.
    slip_regularisation_start : float
        eps at the start of the continuation, lowered with lambda (log-linearly).
    wall_penalty : float
        No-penetration penalty (Pa s m-1).
    initial_angle : float
        Initial surface tilt (deg).
    kinematic_tol : float
        Steady-state threshold of ``max|u.n| / max|u|`` on the surface (1).
    cfl : float
        Time step as a fraction of ``size_surface / max|u_surface|``.
    dt_max : float
        Largest time step (s).
    min_steps : int
        Fewest time steps before steady state may be declared.
    max_surface_steps : int
        Limit of surface updates; reaching it without steady state raises ConvergenceError.
    newton_tol, newton_max_iter : float, int
        Newton tolerance (scaled residual) and iteration limit per solve.
    warm_start_size : float or None
        If coarser than ``size_surface``: first solve on that element size and start from its
        steady surface (the wall time includes the coarse run).
    inertia : bool
        Include rho (u . grad) u.
    yield_pressure : str
        Pressure in the yield stress and the wall friction: ``lithostatic`` (``rho g cos(theta)
        d``, d the distance below the current free surface, theta its chord angle) or ``solved``
        (the mixed formulation's pressure; Newton converges poorly with it, see the report).
    """

    radius: float = 0.075
    fill_fraction: float = 0.5
    omega: float = 0.75
    gravity: float = 9.8
    density: float = 1500.0
    friction_angle: float = 23.6
    cohesion: float = 0.0
    wall_friction: float = 0.324
    rheology: str = "drucker_prager"
    matching: str = "plane_strain"
    particle_diameter: float = 1e-3
    particle_density: float = 2500.0
    regularisation: float = 0.03
    regularisation_start: float = 10.0
    viscosity_min: float = 0.1
    viscosity_min_start: float = 1.0
    pressure_smoothing: float = 5.0
    size_surface: float = 0.003
    size_wall: float | None = None
    refine_depth: float | None = None
    slip_regularisation: float = 1e-3
    slip_regularisation_start: float = 1e-2
    wall_penalty: float = 1e7
    initial_angle: float = 25.0
    kinematic_tol: float = 0.01
    cfl: float = 0.5
    dt_max: float = 0.02
    min_steps: int = 5
    max_surface_steps: int = 400
    newton_tol: float = 1e-8
    newton_max_iter: int = 60
    line_search: int = 8
    warm_start_size: float | None = 0.006
    inertia: bool = True
    yield_pressure: str = "lithostatic"

    def __post_init__(self):
        for k in ("radius", "omega", "gravity", "density", "regularisation", "size_surface",
                  "slip_regularisation", "wall_penalty", "cfl", "kinematic_tol"):
            v = getattr(self, k)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(f"{k} must be > 0, got {v!r}")
        if not 0.05 <= self.fill_fraction <= 0.95:
            raise ParameterError(
                f"fill_fraction must be in [0.05, 0.95], got {self.fill_fraction!r}")
        if not self.wall_friction >= 0:
            raise ParameterError(f"wall_friction must be >= 0, got {self.wall_friction!r}")
        if self.yield_pressure not in ("lithostatic", "solved"):
            raise ParameterError(f"yield_pressure must be lithostatic or solved, got "
                                 f"{self.yield_pressure!r}")
        if self.rheology not in ("drucker_prager", "mu_i"):
            raise ParameterError(f"rheology must be drucker_prager or mu_i, got {self.rheology!r}")
        if self.size_surface > 0.2 * self.radius:
            raise ParameterError(f"size_surface={self.size_surface!r} m is too coarse for R")

    def make_rheology(self, lam: float | None = None):
        """The rheology object at regularisation ``lam`` (s-1; default the final value)."""
        lam = self.regularisation if lam is None else lam
        common = dict(friction_angle=self.friction_angle, density=self.density,
                      regularisation=lam, matching=self.matching,
                      viscosity_min=self.viscosity_min,
                      pressure_smoothing=self.pressure_smoothing)
        if self.rheology == "drucker_prager":
            return DruckerPrager(cohesion=self.cohesion, **common)
        return MuI(particle_diameter=self.particle_diameter,
                   particle_density=self.particle_density, **common)


@dataclass
class DrumSolution:
    """A converged drum flow state and its run record."""

    params: DrumParameters
    drum: DrumMesh
    problem: PlanarFlow
    u: np.ndarray
    p: np.ndarray
    history: dict
    wall_time_s: float

    @property
    def surface(self) -> np.ndarray:
        """Free-surface points (n, 2), m, left to right."""
        return self.drum.mesh.p[:, self.drum.surface_vertices].T

    def velocity_at_vertices(self, vertices) -> np.ndarray:
        b = self.problem.ubasis
        return np.column_stack([self.u[b.nodal_dofs[0, vertices]],
                                self.u[b.nodal_dofs[1, vertices]]])

    def snapshot(self) -> export.Snapshot:
        """Refined linear snapshot with pressure, viscosity and shear rate as point data."""
        snap = export.snapshot_from_p2(self.problem.ubasis, self.u,
                                       scalars={"pressure": (self.problem.pbasis, self.p)})
        g2, eta = _nodal_g2_eta(self)
        snap.point_data["shear_rate"] = np.sqrt(np.maximum(g2, 0.0))
        snap.point_data["viscosity"] = eta
        return snap


# ----------------------------------------------------------------------------------------------
# geometry of the surface polyline
# ----------------------------------------------------------------------------------------------


def _chord_offset(R, fill):
    """Signed distance c of a chord above the centre leaving ``fill`` of the disk below it."""
    target = fill * np.pi * R**2
    lo, hi = -R, R
    for _ in range(80):
        c = 0.5 * (lo + hi)
        area = 0.5 * np.pi * R**2 + R**2 * np.arcsin(c / R) + c * np.sqrt(R**2 - c**2)
        lo, hi = (c, hi) if area < target else (lo, c)
    return 0.5 * (lo + hi)


def initial_surface(params: DrumParameters) -> np.ndarray:
    """Straight surface at ``initial_angle`` holding ``fill_fraction`` of the disk: (n, 2) m."""
    R = params.radius
    c = _chord_offset(R, params.fill_fraction)
    a = np.radians(params.initial_angle)
    t = np.array([np.cos(a), np.sin(a)])
    m = np.array([-np.sin(a), np.cos(a)])
    half = np.sqrt(R**2 - c**2)
    n = max(8, int(np.ceil(2 * half / params.size_surface))) + 1
    s = np.linspace(-half, half, n)
    return c * m + s[:, None] * t


def _normals(X):
    """Outward unit normals at polyline vertices (material below / to the right of travel)."""
    d = np.diff(X, axis=0)
    seg = np.column_stack([-d[:, 1], d[:, 0]])
    seg /= np.linalg.norm(seg, axis=1)[:, None]
    n = np.zeros_like(X)
    n[:-1] += seg
    n[1:] += seg
    return n / np.linalg.norm(n, axis=1)[:, None]


def section_area(X, R) -> float:
    """Area (m2) below the surface polyline ``X`` (ends on the circle) inside the circle."""
    x, y = X[:, 0], X[:, 1]
    poly = 0.5 * np.sum(x[:-1] * y[1:] - x[1:] * y[:-1])
    th_r = np.arctan2(y[-1], x[-1])
    th_l = np.arctan2(y[0], x[0])
    span = (th_r - th_l) % (2 * np.pi)
    return float(abs(poly - 0.5 * R**2 * span))


def _redistribute(X, n, R):
    """n points equally spaced in arc length along polyline X, ends projected on the circle."""
    seg = np.linalg.norm(np.diff(X, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    si = np.linspace(0.0, s[-1], n)
    Y = np.column_stack([np.interp(si, s, X[:, 0]), np.interp(si, s, X[:, 1])])
    for k in (0, -1):
        Y[k] *= R / np.hypot(*Y[k])
    return Y


def _shift(X, delta, R):
    """Move the surface by ``delta`` (m) along its normals; the ends slide on the circle."""
    n = _normals(X)
    Y = X + delta * n
    for k in (0, -1):
        tc = np.array([-X[k, 1], X[k, 0]]) / R
        c = float(tc @ n[k])
        c = np.sign(c) * max(abs(c), 0.2) if c != 0 else 0.2
        Y[k] = X[k] + delta / c * tc
        Y[k] *= R / np.hypot(*Y[k])
    return Y


def _restore_area(X, target, R):
    """Uniform normal shift restoring the section area to ``target`` (two secant steps)."""
    L = float(np.sum(np.linalg.norm(np.diff(X, axis=0), axis=1)))
    d = (target - section_area(X, R)) / L
    Y = _shift(X, d, R)
    for _ in range(3):
        err = target - section_area(Y, R)
        if abs(err) < 1e-10 * target:
            break
        Y = _shift(Y, err / L, R)
    return Y


# ----------------------------------------------------------------------------------------------
# solver
# ----------------------------------------------------------------------------------------------


def lithostatic_pressure(surface: np.ndarray, density: float, gravity: float):
    """``x -> rho g cos(theta) d(x)`` (Pa): d the distance (m) to the surface polyline, theta
    its chord angle; the pressure of a uniform layer inclined at theta."""
    A = surface[:-1]
    B = surface[1:]
    AB = B - A
    L2 = np.sum(AB**2, axis=1)
    chord = surface[-1] - surface[0]
    cos_t = abs(chord[0]) / np.hypot(*chord)

    def p(x):
        P = np.stack([x[0].ravel(), x[1].ravel()], axis=1)
        best = np.full(P.shape[0], np.inf)
        for k in range(0, A.shape[0], 64):
            a, ab, l2 = A[k:k + 64], AB[k:k + 64], L2[k:k + 64]
            ap = P[:, None, :] - a[None]
            tt = np.clip(np.sum(ap * ab[None], axis=2) / l2[None], 0.0, 1.0)
            d = np.linalg.norm(ap - tt[..., None] * ab[None], axis=2)
            best = np.minimum(best, d.min(axis=1))
        return (density * gravity * cos_t * best).reshape(x[0].shape)

    return p


def _build(params: DrumParameters, surface: np.ndarray, lam: float):
    drum = drum_section(params.radius, surface, params.size_surface, params.size_wall,
                        params.refine_depth)
    return drum, _problem(params, drum, lam)


def _problem(params: DrumParameters, drum: DrumMesh, lam: float):
    wall = circle_wall(drum.boundaries["wall"], radius=params.radius, omega=params.omega,
                       friction=params.wall_friction,
                       slip_regularisation=params.slip_regularisation,
                       penalty=params.wall_penalty,
                       pressure_smoothing=params.pressure_smoothing)
    yp = None
    if params.yield_pressure == "lithostatic":
        yp = lithostatic_pressure(drum.mesh.p[:, drum.surface_vertices].T, params.density,
                                  params.gravity)
    return PlanarFlow(drum.mesh, params.make_rheology(lam), gravity=(0.0, -params.gravity),
                      inertia=params.inertia, walls=[wall], yield_pressure=yp)


def _initial_state(params, drum, problem):
    """Solid-body rotation and a lithostatic pressure under the surface."""
    u = _rigid(problem, params.omega)
    S = drum.mesh.p[:, drum.surface_vertices]
    xp, yp = problem.pbasis.doflocs
    ys = np.interp(xp, S[0], S[1])
    p = params.density * params.gravity * np.maximum(ys - yp, 0.0)
    return u, p


def _rigid(problem, omega):
    """Solid-body rotation ``omega (-y, x)`` at the velocity DOFs of ``problem``."""
    return vector_dofs(problem.ubasis, lambda X: omega * np.array([-X[1], X[0]]))


def _project_wall(drum, problem, u):
    """Remove the wall-normal velocity at the wall DOFs (the wall is impermeable)."""
    b = problem.ubasis
    d = b.get_dofs(drum.boundaries["wall"])
    ix = np.concatenate([d.nodal["u^1"], d.facet["u^1"]])
    iy = np.concatenate([d.nodal["u^2"], d.facet["u^2"]])
    X = b.doflocs[:, ix]
    n = X / np.hypot(X[0], X[1])
    un = u[ix] * n[0] + u[iy] * n[1]
    u = u.copy()
    u[ix] -= un * n[0]
    u[iy] -= un * n[1]
    return u


def _transfer(old_problem, u, p, new_problem, omega=0.0):
    """Linear transfer of (u, p) between meshes; points outside take the nearest value.

    The departure from solid-body rotation at ``omega`` is transferred, so the rigid bed stays
    exactly rigid on the new mesh (interpolating the full velocity would create strain rates
    far above the regularisation rate there).
    """
    from scipy.spatial import cKDTree

    u = u - _rigid(old_problem, omega)

    snap = export.snapshot_from_p2(old_problem.ubasis, u,
                                   scalars={"p": (old_problem.pbasis, p)})
    tri, finder = export._interpolators(snap)
    tree = cKDTree(snap.points)

    def at(values, pts):
        v = export._linear(tri, finder, values, pts[0], pts[1])
        bad = np.isnan(v)
        if np.any(bad):
            _, idx = tree.query(pts[:, bad].T)
            v[bad] = values[idx]
        return v

    un = vector_dofs(new_problem.ubasis,
                     lambda X: np.array([at(snap.velocity[:, 0], X), at(snap.velocity[:, 1], X)]))
    un = un + _rigid(new_problem, omega)
    pn = at(snap.point_data["p"], new_problem.pbasis.doflocs)
    return un, pn


def _move_mesh(drum: DrumMesh, Y: np.ndarray) -> DrumMesh | None:
    """Move the mesh so its surface vertices go to ``Y`` (same topology, so the FEM DOFs carry
    over unchanged): wall vertices slide on the circle, interior vertices follow a harmonic
    extension of the boundary displacement. ``None`` if an element would invert."""
    from scipy.sparse.linalg import spsolve
    from skfem import Basis, BilinearForm, ElementTriP1, asm, condense
    from skfem.helpers import dot, grad

    mesh = drum.mesh
    R = drum.radius
    sv = drum.surface_vertices
    P = mesh.p.copy()
    X = P[:, sv].T
    disp = np.zeros_like(P)
    disp[:, sv] = (Y - X).T
    wall = np.unique(mesh.facets[:, drum.boundaries["wall"]])
    wall = np.setdiff1d(wall, sv[[0, -1]])
    th_r, th_l = np.arctan2(X[-1, 1], X[-1, 0]), np.arctan2(X[0, 1], X[0, 0])
    nr, nl = np.arctan2(Y[-1, 1], Y[-1, 0]), np.arctan2(Y[0, 1], Y[0, 0])
    span = (th_r - th_l) % (2 * np.pi)
    span_new = (nr - nl) % (2 * np.pi)
    th = np.arctan2(P[1, wall], P[0, wall])
    phi = (th_r - th) % (2 * np.pi)
    th_new = nr - phi * span_new / span
    disp[0, wall] = R * np.cos(th_new) - P[0, wall]
    disp[1, wall] = R * np.sin(th_new) - P[1, wall]
    basis = Basis(mesh, ElementTriP1())
    A = asm(BilinearForm(lambda u, v, w: dot(grad(u), grad(v))), basis)
    fixed = np.union1d(wall, sv)
    for c in range(2):
        x = disp[c].copy()
        Ac, bc, xc, I = condense(A, np.zeros(A.shape[0]), x=x, D=fixed)
        x[I] = spsolve(Ac.tocsc(), bc)
        disp[c] = x
    Pn = P + disp

    def signed(Q):
        a = Q[:, mesh.t[1]] - Q[:, mesh.t[0]]
        b = Q[:, mesh.t[2]] - Q[:, mesh.t[0]]
        return a[0] * b[1] - a[1] * b[0]

    a0, a1 = signed(P), signed(Pn)
    if np.any(a0 * a1 <= 0) or np.any(np.abs(a1) < 0.2 * np.abs(a0)):
        return None
    from skfem import MeshTri

    new = MeshTri(Pn, mesh.t.copy())
    return DrumMesh(new, drum.boundaries, sv, R)


def _surface_kinematics(drum, problem, u):
    sv = drum.surface_vertices
    b = problem.ubasis
    X = drum.mesh.p[:, sv].T
    V = np.column_stack([u[b.nodal_dofs[0, sv]], u[b.nodal_dofs[1, sv]]])
    n = _normals(X)
    vn = np.sum(V * n, axis=1)
    speed = np.linalg.norm(V, axis=1)
    return X, V, n, vn, speed


def kinematic_residual(drum, problem, u) -> float:
    """``max |u . n| / max |u|`` over surface vertices, contact points excluded (1)."""
    _, _, _, vn, speed = _surface_kinematics(drum, problem, u)
    return float(np.max(np.abs(vn[1:-1])) / np.max(speed))


def _eps_for(params, lam):
    """Wall slip regularisation lowered with lambda, log-linearly, to its final value."""
    l0, l1 = params.regularisation_start, params.regularisation
    e0, e1 = params.slip_regularisation_start, params.slip_regularisation
    if l0 <= l1:
        return e1
    f = np.clip(np.log(l0 / lam) / np.log(l0 / l1), 0.0, 1.0)
    return float(e0 * (e1 / e0) ** f)


def solve_drum(params: DrumParameters = DrumParameters(), verbose: bool = False,
               progress=None, warm_start: DrumSolution | None = None) -> DrumSolution:
    """Steady drum flow with a computed free surface.

    The state is marched in time from solid-body rotation under a straight surface (implicit Euler
    for the velocity, Newton per step; the surface moved with its normal velocity after each
    step, then remeshed) until the surface is a streamline to ``kinematic_tol``. A final steady
    Newton solve on the last surface gives the exported state.

    With ``warm_start_size`` coarser than ``size_surface`` the run starts from the surface of
    a solve on the coarser mesh; ``warm_start`` passes that solve in when it exists already
    (a mesh study's coarse level), so it is not repeated.

    ``progress`` (a :class:`granseg.progress.Progress`) hears the coarse warm start as the
    first 40 % of the work (its measured share of the wall time on the default drum), then the
    continuation levels (60 % of a warm-started solve, 30 % of a cold one: a warm-started surface
    is nearly steady, so its few surface steps cost less than the continuation) and the surface
    steps by the kinematic residual's way, on a log scale, from its first value down to
    ``kinematic_tol``.

    Raises
    ------
    ConvergenceError
        If a Newton solve fails or the surface does not reach ``kinematic_tol`` within
        ``max_surface_steps`` (the message carries the residual histories).
    """
    t0 = time.perf_counter()
    R = params.radius
    surface = initial_surface(params)
    coarse = None
    if params.warm_start_size is not None and params.warm_start_size > params.size_surface:
        coarse_params = replace(params, size_surface=params.warm_start_size, warm_start_size=None)
        if (warm_start is not None
                and replace(warm_start.params, warm_start_size=None) == coarse_params):
            coarse = warm_start
        else:
            coarse = solve_drum(coarse_params, verbose=verbose,
                                progress=None if progress is None else progress.span(
                                    0.0, 0.4, f"warm start, h = {params.warm_start_size:g} m"))
            progress = None if progress is None else progress.span(0.4, 1.0)
        surface = _restore_area(_redistribute(coarse.surface, surface.shape[0], R),
                                params.fill_fraction * np.pi * R**2, R)
    area_target = params.fill_fraction * np.pi * R**2
    npts = surface.shape[0]
    u_scale = params.omega * R
    history = {"lambda": [], "viscosity_min": [], "newton_iterations": [],
               "kinematic_residual": [], "area_error": [], "time_s": [], "dt_s": []}
    newton_total = 0

    def newton(problem, u, p):
        nonlocal newton_total
        r = problem.newton(u, p, tol=params.newton_tol, max_iter=params.newton_max_iter,
                           u_scale=u_scale, line_search=params.line_search,
                           verbose=verbose > 1)
        newton_total += r.iterations
        history["newton_iterations"].append(r.iterations)
        return r

    # continuation on the initial surface: lambda down with a large eta_min, then eta_min down
    lams = [params.regularisation_start]
    while lams[-1] > params.regularisation * 1.0001:
        lams.append(max(lams[-1] / np.sqrt(10.0), params.regularisation))
    etas = [params.viscosity_min_start]
    while etas[-1] > params.viscosity_min * 1.0001:
        etas.append(max(etas[-1] / np.sqrt(10.0), params.viscosity_min))
    drum, problem = _build(params, surface, lams[0])
    u, p = _initial_state(params, drum, problem)
    schedule = [(lam, etas[0]) for lam in lams] + [(lams[-1], e) for e in etas[1:]]
    share = 0.6 if coarse is not None else 0.3  # the continuation's share of this solve's work
    for i, (lam, eta_min) in enumerate(schedule):
        problem.rheology = replace(params, viscosity_min=eta_min).make_rheology(lam)
        problem.walls[0].slip_regularisation = _eps_for(params, lam)
        r = newton(problem, u, p)
        u, p = r.u, r.p
        history["lambda"].append(lam)
        history["viscosity_min"].append(eta_min)
        line = (f"continuation lambda={lam:.3g} 1/s, eta_min={eta_min:.3g} Pa s: "
                f"{r.iterations} Newton iterations")
        if verbose:
            print(line)
        report(progress, share * (i + 1) / len(schedule), line)
    t = 0.0
    steps = 0
    remeshes = 0
    problem.set_time_step(None)
    while True:
        X, V, n, vn, speed = _surface_kinematics(drum, problem, u)
        res_k = float(np.max(np.abs(vn[1:-1])) / np.max(speed))
        history["kinematic_residual"].append(res_k)
        history["time_s"].append(t)
        history["area_error"].append(drum.area() / area_target - 1.0)
        line = (f"surface step {steps} tau={t:.3f} s: kinematic residual {res_k:.3e}, "
                f"peak surface speed {np.max(speed):.3f} m/s, elements {drum.elements}")
        if verbose:
            print(f"{line}, {time.perf_counter() - t0:.1f} s")
        res_first = history["kinematic_residual"][0]
        way = np.log(res_first / params.kinematic_tol) if res_first > params.kinematic_tol else 1.0
        report(progress, share + (1.0 - share) * np.clip(np.log(res_first / res_k) / way, 0.0, 1.0),
               line)
        if res_k < params.kinematic_tol and steps >= params.min_steps:
            break
        if steps >= params.max_surface_steps:
            err = ConvergenceError(
                f"free surface not steady after {steps} steps (tau = {t:.3f} s): kinematic "
                f"residual {res_k:.3e} > {params.kinematic_tol:.1e}; last residuals "
                + "[" + ", ".join(f"{h:.2e}" for h in history["kinematic_residual"][-8:]) + "]")
            err.history = history
            raise err
        dt = min(params.cfl * params.size_surface / float(np.max(speed)), params.dt_max)
        Y = X + dt * vn[:, None] * n
        for k in (0, -1):
            tc = np.array([-X[k, 1], X[k, 0]]) / R
            c = float(tc @ n[k])
            c = np.sign(c) * max(abs(c), 0.2) if c != 0 else 0.2
            Y[k] = X[k] + dt * vn[k] / c * tc
            Y[k] *= R / np.hypot(*Y[k])
        Y = _redistribute(Y, npts, R)
        Y = _restore_area(Y, area_target, R)
        moved = _move_mesh(drum, Y)
        if moved is None:  # an element would invert: remesh and transfer the state
            remeshes += 1
            new_drum, new_problem = _build(params, Y, params.regularisation)
            u, p = _transfer(problem, u, p, new_problem, params.omega)
        else:
            new_drum = moved
            new_problem = _problem(params, new_drum, params.regularisation)
            u = u - _rigid(problem, params.omega) + _rigid(new_problem, params.omega)
        u = _project_wall(new_drum, new_problem, u)
        drum, problem = new_drum, new_problem
        try:
            r = newton(problem, u, p)
        except ConvergenceError:
            # restart from the moved state with a short continuation (large eta_min first)
            history["fallbacks"] = history.get("fallbacks", 0) + 1
            for eta_min in etas:
                problem.rheology = replace(params, viscosity_min=eta_min).make_rheology()
                r = newton(problem, u, p)
                u, p = r.u, r.p
        u, p = r.u, r.p
        t += dt
        steps += 1
        history["dt_s"].append(dt)
    history["remeshes"] = remeshes
    if coarse is not None:
        history["warm_start"] = {"size_surface": params.warm_start_size,
                                 "elements": coarse.drum.elements,
                                 "surface_steps": coarse.history["surface_steps"],
                                 "wall_time_s": coarse.wall_time_s}
    history["kinematic_residual_final"] = kinematic_residual(drum, problem, u)
    report(progress, 1.0, f"steady surface after {steps} steps", force=True)
    history["surface_steps"] = steps
    history["simulated_time_s"] = t
    history["newton_total"] = newton_total
    return DrumSolution(params, drum, problem, u, p, history, time.perf_counter() - t0)


# ----------------------------------------------------------------------------------------------
# post-processing
# ----------------------------------------------------------------------------------------------


def _nodal_g2_eta(sol: DrumSolution):
    """Shear rate squared and viscosity at the refined linear points (projected, P1 averaged)."""
    from skfem import Basis, ElementTriP2, LinearForm, asm
    from skfem.helpers import ddot, sym_grad

    pr = sol.problem
    f = pr.fields(sol.u, sol.p)
    sb = Basis(pr.mesh, ElementTriP2(), intorder=pr.ubasis.intorder if hasattr(
        pr.ubasis, "intorder") else 4)
    lumped = asm(LinearForm(lambda v, w: v), sb)
    out = []
    for val in (f["g2"], f["eta"]):
        rhs = asm(LinearForm(lambda v, w: w.q * v), sb, q=val)
        nod = rhs / np.where(np.abs(lumped) > 0, lumped, 1.0)
        nv = pr.mesh.p.shape[1]
        vals = np.zeros(nv + pr.mesh.facets.shape[1])
        vals[:nv] = nod[sb.nodal_dofs[0]]
        vals[nv:] = nod[sb.facet_dofs[0]]
        out.append(vals)
    del ddot, sym_grad
    return out[0], out[1]


def _line_velocity(sol, points):
    snap = export.snapshot_from_p2(sol.problem.ubasis, sol.u)
    tri, finder = export._interpolators(snap)
    vx = export._linear(tri, finder, snap.velocity[:, 0], points[:, 0], points[:, 1])
    vy = export._linear(tri, finder, snap.velocity[:, 1], points[:, 0], points[:, 1])
    return np.column_stack([vx, vy])


def surface_frame(sol: DrumSolution):
    """Streamwise unit vector (downhill along the fitted surface), normal, midpoint, half-length."""
    X = sol.surface
    seg = np.linalg.norm(np.diff(X, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    L = 0.5 * s[-1]
    mid = np.array([np.interp(L, s, X[:, 0]), np.interp(L, s, X[:, 1])])
    central = np.abs(s - L) < 0.5 * L
    slope = np.polyfit(X[central, 0], X[central, 1], 1)[0]
    t_up = np.array([1.0, slope]) / np.hypot(1.0, slope)
    # downhill direction is the sense of the surface flow
    V = sol.velocity_at_vertices(sol.drum.surface_vertices)
    t = t_up if np.sum(V[central] @ t_up) > 0 else -t_up
    n = np.array([-t_up[1], t_up[0]])  # upward normal
    return t, n, mid, L, s, float(np.degrees(np.arctan(abs(slope))))


def layer_depth(sol: DrumSolution, station: np.ndarray, t: np.ndarray, n: np.ndarray,
                n_samples: int = 400) -> float:
    """Depth (m) below ``station`` along ``-n`` where the streamwise velocity changes sign."""
    R = sol.params.radius
    depth = np.linspace(0.0, 0.6 * R, n_samples)
    pts = station[None, :] - depth[:, None] * n[None, :]
    v = _line_velocity(sol, pts)
    us = v @ t
    ok = np.isfinite(us)
    depth, us = depth[ok], us[ok]
    neg = np.nonzero(us <= 0)[0]
    if neg.size == 0 or neg[0] == 0:
        return float("nan")
    i = neg[0]
    return float(depth[i - 1] + (depth[i] - depth[i - 1]) * us[i - 1] / (us[i - 1] - us[i]))


def surface_profile(sol: DrumSolution, n_stations: int = 41) -> dict:
    """Streamwise position x (m, 0 at the surface midpoint, positive downstream), surface
    streamwise velocity u_s (m s-1) and layer depth delta (m) at ``n_stations`` stations."""
    t, n, mid, L, s, angle = surface_frame(sol)
    X = sol.surface
    # streamwise coordinate of each surface point, measured from the midpoint downstream
    xs = np.linspace(-0.95 * L, 0.95 * L, n_stations)
    arc_mid = L
    sign = 1.0 if (X[-1] - X[0]) @ t > 0 else -1.0
    pts = np.column_stack([np.interp(arc_mid + sign * xs, s, X[:, 0]),
                           np.interp(arc_mid + sign * xs, s, X[:, 1])])
    # sample just inside the material so the point lies in the mesh
    inside = pts - 1e-6 * n
    us = _line_velocity(sol, inside) @ t
    delta = np.array([layer_depth(sol, q, t, n) for q in pts])
    return {"x": xs, "u_s": us, "delta": delta, "half_length": L, "repose_angle_deg": angle,
            "points": pts}


def lens_surface_velocity(x, delta0, half_length, omega):
    """Thin-layer ("lens") model surface speed u_s = gamma_dot delta(x) (m s-1).

    ``delta(x) = delta0 sqrt(1 - x^2 / L^2)``, ``gamma_dot = omega L^2 / delta0^2``.
    """
    x = np.asarray(x, float)
    d = delta0 * np.sqrt(np.clip(1.0 - (x / half_length) ** 2, 0.0, None))
    return omega * half_length**2 / delta0**2 * d


def figure4_data(sol: DrumSolution, n_stations: int = 41, delta0_reference: float = 14.8e-3):
    """Fig. 4 data: FEM surface streamwise velocity vs x, with lens-model curves for the FEM's
    own delta0 and for ``delta0_reference`` (m, the DEM value by default)."""
    prof = surface_profile(sol, n_stations)
    L = prof["half_length"]
    d0 = float(np.nanmax(prof["delta"]))
    return {
        "x_m": prof["x"].tolist(),
        "u_s_fem_m_s": prof["u_s"].tolist(),
        "u_s_lens_fem_delta0_m_s": lens_surface_velocity(prof["x"], d0, L,
                                                         sol.params.omega).tolist(),
        "u_s_lens_reference_m_s": lens_surface_velocity(prof["x"], delta0_reference, L,
                                                         sol.params.omega).tolist(),
        "delta0_fem_m": d0,
        "delta0_reference_m": delta0_reference,
        "half_length_m": L,
    }


def summary(sol: DrumSolution) -> dict:
    """Figures of the run, SI units (the ``summary.json`` content)."""
    prof = surface_profile(sol)
    t, n, mid, L, s, angle = surface_frame(sol)
    X = sol.surface
    chord = X[-1] - X[0]
    _, V, _, vn, speed = _surface_kinematics(sol.drum, sol.problem, sol.u)
    delta = prof["delta"]
    area_target = sol.params.fill_fraction * np.pi * sol.params.radius**2
    return {
        "scene": "drum",
        "delta0_m": float(np.nanmax(delta)),
        "delta_centre_m": float(layer_depth(sol, mid, t, n)),
        "repose_angle_deg": angle,
        "chord_angle_deg": float(np.degrees(np.arctan2(abs(chord[1]), abs(chord[0])))),
        "kinematic_residual": float(np.max(np.abs(vn[1:-1])) / np.max(speed)),
        "kinematic_residual_with_contact_points": float(np.max(np.abs(vn)) / np.max(speed)),
        "peak_surface_speed_m_s": float(np.max(speed)),
        "centre_surface_speed_m_s": float(np.interp(0.0, prof["x"], prof["u_s"])),
        "area_m2": sol.drum.area(),
        "area_error": sol.drum.area() / area_target - 1.0,
        "elements": sol.drum.elements,
        "wall_time_s": sol.wall_time_s,
        "newton_iterations_total": int(sol.history["newton_total"]),
        "surface_steps": int(sol.history["surface_steps"]),
        "regularisation_s-1": sol.params.regularisation,
        "regularisation_steps_s-1": sol.history["lambda"],
        "kinematic_residual_history": sol.history["kinematic_residual"],
        "parameters": asdict(sol.params),
        "rheology": sol.params.make_rheology().describe(),
        "elastic_constants_used": False,
        "dilation_angle_used": False,
    }


def write_outputs(sol: DrumSolution, fields_path=None, native_path=None, summary_path=None,
                  grid_spacing: float = 0.625e-3, n_sub: int = 4) -> dict:
    """Write the contract file, the native ``.vtu`` and ``summary.json`` (any may be None).

    The contract grid covers the drum's bounding box ``[-R, R]^2`` (lab frame, gravity -y) with
    square cells of ``grid_spacing`` (m).
    """
    summ = summary(sol)
    R = sol.params.radius
    if fields_path is not None:
        x, y = export.contract_grid(-R, R, -R, R, grid_spacing)
        attrs = {k: v for k, v in asdict(sol.params).items()}
        attrs.update(sol.params.make_rheology().describe())
        attrs.update(scene="drum", frame="lab", rotation="counter-clockwise",
                     delta0_m=summ["delta0_m"], repose_angle_deg=summ["repose_angle_deg"],
                     kinematic_residual=summ["kinematic_residual"], elements=summ["elements"])
        export.export_flow(fields_path, sol.snapshot(), x, y, geometry="planar", n_sub=n_sub,
                           title="granseg FEM flow: rotating drum (steady)",
                           what="steady drum flow, Taylor-Hood P2/P1, regularised viscoplastic",
                           **attrs)
    if native_path is not None:
        export.write_native(native_path, sol.snapshot())
    if summary_path is not None:
        gio.write_text(json.dumps(_finite(summ), indent=2, default=_json, allow_nan=False)
                       + "\n", summary_path)
    return summ


def _finite(v):
    """Non-finite floats as strings, so the JSON is strict."""
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_finite(x) for x in v]
    if isinstance(v, float | np.floating) and not np.isfinite(v):
        return str(float(v))
    return v


def _json(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if v == np.inf:
        return "inf"
    return str(v)


def mesh_study(params: DrumParameters, sizes, n_points: int = 10, verbose: bool = False,
               progress=None) -> dict:
    """Table 1: surface velocity at ``n_points`` stations for each element size in ``sizes`` (m).

    Returns per level the element count, wall time, delta0 and the averaged velocity difference
    to the next finer level, ``mean_i |u_c(x_i) - u_f(x_i)| / mean_i |u_f(x_i)|`` at
    ``n_points`` equally spaced streamwise stations in ``|x| <= 0.9 L``.
    """
    sizes = sorted((float(h) for h in sizes), reverse=True)
    # each level's share of the work: its element count, ~ 1/h^2
    ends = np.cumsum([h**-2 for h in sizes]) / np.sum([h**-2 for h in sizes])
    rows = []
    solved = {}  # a level that is another level's warm start is solved once
    for i, h in enumerate(sizes):
        part = None if progress is None else progress.span(
            ends[i - 1] if i else 0.0, ends[i], f"level {i + 1} of {len(sizes)}, h = {h:g} m")
        level = replace(params, size_surface=h)
        warm = None if level.warm_start_size is None else solved.get(level.warm_start_size)
        sol = solve_drum(level, verbose=verbose, progress=part, warm_start=warm)
        solved[h] = sol
        t, n, mid, L, s, _ = surface_frame(sol)
        prof = surface_profile(sol, n_stations=n_points)
        xs = np.linspace(-0.9 * L, 0.9 * L, n_points)
        u = np.interp(xs, prof["x"], prof["u_s"])
        rows.append({"size_surface_m": h, "elements": sol.drum.elements,
                     "wall_time_s": sol.wall_time_s, "delta0_m": float(np.nanmax(prof["delta"])),
                     "u_s_m_s": u.tolist()})
    for a, b in zip(rows[:-1], rows[1:], strict=True):
        ua, ub = np.asarray(a["u_s_m_s"]), np.asarray(b["u_s_m_s"])
        a["difference_to_finer"] = float(np.mean(np.abs(ua - ub)) / np.mean(np.abs(ub)))
    rows[-1]["difference_to_finer"] = None
    return {"levels": rows, "metric": "mean |u_coarse - u_fine| / mean |u_fine| at "
            f"{n_points} surface stations"}


def params_from_config(scene: dict, **overrides) -> DrumParameters:
    """Drum parameters from the ``scenes.drum`` block of the pipeline config (SI units).

    Reads ``geometry.radius``, ``geometry.fill_fraction``, ``rotation_rate``, ``gravity``,
    ``material.{density, friction_angle, cohesion, wall_friction}`` and, if present,
    ``flow.fem.regularisation``; keyword ``overrides`` set any :class:`DrumParameters` field.
    E, nu and the dilation angle are accepted in the config but do not enter (their measured
    effect: module notes and :mod:`granseg.fem.elastic`).
    """
    g = scene.get("geometry", {})
    m = scene.get("material", {})
    fem = scene.get("flow", {}).get("fem", {}) or {}
    kw = {}
    for key, src in (("radius", g.get("radius")), ("fill_fraction", g.get("fill_fraction")),
                     ("omega", scene.get("rotation_rate")), ("gravity", scene.get("gravity")),
                     ("density", m.get("density")), ("friction_angle", m.get("friction_angle")),
                     ("cohesion", m.get("cohesion")), ("wall_friction", m.get("wall_friction")),
                     ("regularisation", fem.get("regularisation"))):
        if src is not None:
            kw[key] = float(src)
    kw.update(overrides)
    return DrumParameters(**kw)


def run(params: DrumParameters, fields_path, native_path, summary_path,
        grid_spacing: float = 0.625e-3, verbose: bool = False) -> dict:
    """Solve the drum flow and write ``fields.nc``, the native ``.vtu`` and ``summary.json``."""
    sol = solve_drum(params, verbose=verbose)
    return write_outputs(sol, fields_path, native_path, summary_path, grid_spacing=grid_spacing)


def write_figure4(sol: DrumSolution, path, n_stations: int = 41,
                  delta0_reference: float = 14.8e-3) -> Path:
    """Fig. 4 data as CSV (atomic): x (m), FEM surface streamwise speed and the two lens-model
    curves (m s-1); the header records both delta0 values (m)."""
    d = figure4_data(sol, n_stations, delta0_reference)
    lines = [f"# delta0_fem_m={d['delta0_fem_m']:.6g}, delta0_reference_m="
             f"{d['delta0_reference_m']:.6g}, half_length_m={d['half_length_m']:.6g}",
             "x_m,u_s_fem_m_s,u_s_lens_fem_delta0_m_s,u_s_lens_reference_m_s"]
    for row in zip(d["x_m"], d["u_s_fem_m_s"], d["u_s_lens_fem_delta0_m_s"],
                   d["u_s_lens_reference_m_s"], strict=True):
        lines.append(",".join(f"{v:.6g}" for v in row))
    return gio.write_text("\n".join(lines) + "\n", path)


def write_initial_mesh(params: DrumParameters, path) -> dict:
    """The initial (straight-surface) drum mesh as ``.vtu``; returns its element count and area.

    The solve regenerates and moves the mesh as the free surface evolves; this file records the
    starting mesh of the ``generate_mesh`` step.
    """
    dm = drum_section(params.radius, initial_surface(params), params.size_surface,
                      params.size_wall, params.refine_depth)
    pts = dm.mesh.p.T
    export.write_native(path, export.Snapshot(pts, dm.mesh.t.T, np.zeros_like(pts)))
    return {"elements": dm.elements, "area_m2": dm.area()}


def export_fields(native_path, summary_path, fields_path, grid_spacing: float = 0.625e-3,
                  n_sub: int = 4) -> Path:
    """Contract file from a solved run's native ``.vtu`` and ``summary.json`` (the
    ``export_fields`` step when solving and exporting are separate)."""
    snap = export.read_native(native_path)
    summ = json.loads(Path(summary_path).read_text())
    R = float(summ["parameters"]["radius"])
    x, y = export.contract_grid(-R, R, -R, R, grid_spacing)
    attrs = {k: v for k, v in summ["parameters"].items() if v is not None}
    attrs.update(summ["rheology"])
    attrs.update(scene="drum", frame="lab", rotation="counter-clockwise",
                 delta0_m=summ["delta0_m"], repose_angle_deg=summ["repose_angle_deg"],
                 kinematic_residual=summ["kinematic_residual"], elements=summ["elements"])
    attrs = {k: (str(v) if isinstance(v, float) and not np.isfinite(v) else v)
             for k, v in attrs.items()}
    return export.export_flow(fields_path, snap, x, y, geometry="planar", n_sub=n_sub,
                              title="granseg FEM flow: rotating drum (steady)",
                              what="steady drum flow, Taylor-Hood P2/P1, regularised viscoplastic",
                              **attrs)
