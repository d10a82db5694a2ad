"""The steady drum flow with a computed free surface (:func:`solve_drum` -> :class:`DrumSolution`):
continuation, then quasi-steady surface steps with mesh motion or remeshing."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ...errors import ConvergenceError, ParameterError
from ...progress import report
from .. import export
from ..forms import PlanarFlow, circle_wall, vector_dofs
from ..mesh import DrumMesh, drum_section
from ..newton import continuation_levels
from .params import DrumParameters
from .surface import _normals, _redistribute, _restore_area, initial_surface, lithostatic_pressure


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


def _build(params: DrumParameters, surface: np.ndarray, lam: float):
    drum = drum_section(params.radius, surface, params.size_surface, params.size_wall,
                        params.refine_depth)
    return drum, flow_problem(params, drum, lam)


def first_solve_params(params: DrumParameters) -> DrumParameters:
    """Parameters of the first solve :func:`solve_drum` runs: the coarse warm start's when
    ``warm_start_size`` is coarser than ``size_surface``, else ``params``."""
    if params.warm_start_size is not None and params.warm_start_size > params.size_surface:
        return replace(params, size_surface=params.warm_start_size, warm_start_size=None)
    return params


def starting_mesh_record(params: DrumParameters) -> dict:
    """What the starting mesh of :func:`solve_drum` is built from (radius, element sizes and a
    SHA-256 of the initial surface's float64 points): a stored mesh's record must equal it."""
    import hashlib

    first = first_solve_params(params)
    surface = np.ascontiguousarray(initial_surface(first), np.float64)
    return {"radius": first.radius, "size_surface": first.size_surface,
            "size_wall": first.size_wall, "refine_depth": first.refine_depth,
            "surface_sha256": hashlib.sha256(surface.tobytes()).hexdigest()}


def starting_mesh(params: DrumParameters) -> DrumMesh:
    """The mesh :func:`solve_drum` starts from: the straight initial surface meshed at the
    first solve's size (the warm start's when there is one); its record is
    :func:`starting_mesh_record`."""
    first = first_solve_params(params)
    drum = drum_section(first.radius, initial_surface(first), first.size_surface,
                        first.size_wall, first.refine_depth)
    return replace(drum, record=starting_mesh_record(params))


def flow_problem(params: DrumParameters, drum: DrumMesh, lam: float):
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
    u = u - _rigid(old_problem, omega)
    snap = export.snapshot_from_p2(old_problem.ubasis, u,
                                   scalars={"p": (old_problem.pbasis, p)})
    at = export.sampler(snap)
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


def solve_drum(params: DrumParameters | None = None, verbose: bool = False,
               progress=None, warm_start: DrumSolution | None = None,
               initial_mesh: DrumMesh | None = None) -> DrumSolution:
    """Steady drum flow with a computed free surface.

    The state is marched in time from solid-body rotation under a straight surface (implicit Euler
    for the velocity, Newton per step; the surface moved with its normal velocity after each
    step, then remeshed) until the surface is a streamline to ``kinematic_tol``. A final steady
    Newton solve on the last surface gives the exported state.

    With ``warm_start_size`` coarser than ``size_surface`` the run starts from the surface of
    a solve on the coarser mesh; ``warm_start`` passes that solve in when it exists already
    (a mesh study's coarse level), so it is not repeated.

    ``initial_mesh`` is the mesh the first solve starts from (:func:`starting_mesh`, or the
    file the mesh step wrote, :func:`granseg.fem.drum.read_initial_mesh`); without it the solve
    builds that mesh itself. A passed ``warm_start`` solve already holds its mesh.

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
    ParameterError
        If ``initial_mesh`` carries a record that is not :func:`starting_mesh_record` of
        ``params`` (a mesh of another scene or size).
    """
    t0 = time.perf_counter()
    params = DrumParameters() if params is None else params
    if (initial_mesh is not None and initial_mesh.record is not None
            and initial_mesh.record != starting_mesh_record(params)):
        raise ParameterError(
            f"initial_mesh was built from {initial_mesh.record}, the solve starts from "
            f"{starting_mesh_record(params)}")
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
                                    0.0, 0.4, f"warm start, h = {params.warm_start_size:g} m"),
                                initial_mesh=initial_mesh)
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
    lams = continuation_levels(params.regularisation_start, params.regularisation, np.sqrt(10.0))
    etas = continuation_levels(params.viscosity_min_start, params.viscosity_min, np.sqrt(10.0))
    if coarse is None and initial_mesh is not None:
        drum = initial_mesh
        problem = flow_problem(params, drum, lams[0])
    else:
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
            new_problem = flow_problem(params, new_drum, params.regularisation)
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
