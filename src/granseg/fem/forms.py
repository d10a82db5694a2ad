"""Planar Taylor–Hood weak forms for steady dense granular flow, with a Newton solver.

PDE (plane flow, lab frame, steady), unknowns velocity ``u`` (m s-1) and pressure ``p`` (Pa):

.. math::

    \\rho (u \\cdot \\nabla) u = -\\nabla p + \\nabla \\cdot (2 \\eta(\\dot\\gamma, p) D(u))
    + \\rho g, \\qquad \\nabla \\cdot u = 0,

with ``eta`` from :mod:`granseg.fem.rheology`, ``gamma_dot^2 = 2 D:D``. Boundaries: traction-free
(natural; the free surface), Dirichlet velocity (condensed DOFs), and **walls**: no penetration by a
penalty ``kappa (u.n)(v.n)`` with the exact wall normal (no locking on a polygonal circle) and
regularised Coulomb friction, tangential traction ``-mu_w p_n s / sqrt(s^2 + eps^2)`` on the
material, ``s = (u - u_wall).t`` the slip and ``p_n`` the wall pressure (the solved ``p``, clipped
at 0, or a given value).

Discretisation: Taylor–Hood P2/P1 on triangles (inf-sup stable; velocity error O(h^3) in L2 and
pressure O(h^2) for smooth solutions). Weak form for test ``(v, q)`` (each term a form defined
once at module level, its coefficients passed at assembly, as in :mod:`granseg.fem.axisym`):

.. math::

    R_u = \\int 2\\eta D(u):D(v) - p \\nabla\\cdot v + \\rho (\\nabla u\\, u)\\cdot v
    - \\rho g\\cdot v
    + \\int_{wall} \\kappa (u\\cdot n)(v\\cdot n) + T(s, p)(v\\cdot t), \\quad
    R_p = -\\int q \\nabla\\cdot u .

Newton's method linearises every term exactly, including ``d eta / d gamma_dot^2`` and
``d eta / d p`` (the pressure dependence of the yield stress; without it the iteration stalls);
the iteration is :func:`granseg.fem.newton.newton` with its ``"least_bad"`` line search on a
scaled residual norm. Non-convergence raises :class:`granseg.errors.ConvergenceError` carrying the
residual history.

Optional volumetric source (off by default; results are then bit-identical to the plain
isochoric problem). :meth:`PlanarFlow.set_volume_source` prescribes ``div u = s(x)`` (s-1) by
adding ``int q s`` to the continuity residual, ``R_p = -int q (div u - s)``; ``s`` is a given field
(not differentiated by Newton's method; a caller iterates it, e.g. by Picard updates). With
``deviatoric=True`` the viscous stress and the shear rate use the in-plane deviator
``D' = D - (div u / 2) I``, so ``tau = 2 eta D'``, ``gamma_dot^2 = 2 D':D'`` and ``p`` stays the
in-plane mean pressure when ``div u != 0`` (for ``div u = 0`` the two forms coincide).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from skfem import (
    Basis,
    ElementTriP1,
    ElementTriP2,
    ElementVector,
    FacetBasis,
    asm,
)
from skfem.helpers import ddot, div, dot, sym_grad

from ..errors import ParameterError
from .assembly import BilinearForm, LinearForm
from .newton import LineSearch, NewtonReport, newton, solve_sparse
from .rheology import check_positive


def vector_dofs(basis, func: Callable) -> np.ndarray:
    """Values of a vector field at the DOFs of a vector Taylor–Hood velocity basis.

    ``func(X)`` takes the DOF locations ``X`` (2, N) and returns the two components (2, N); the
    result holds, at each DOF, the component that DOF carries.
    """
    comp = np.zeros(basis.N, int)
    comp[basis.nodal_dofs[1]] = 1
    comp[basis.facet_dofs[1]] = 1
    v = func(basis.doflocs)
    return np.where(comp == 0, v[0], v[1])


def _dev(A):
    """In-plane deviator ``A - (tr A / 2) I`` of a (2, 2, ...) tensor field."""
    half_tr = 0.5 * (A[0, 0] + A[1, 1])
    out = np.array(A, copy=True)
    out[0, 0] = A[0, 0] - half_tr
    out[1, 1] = A[1, 1] - half_tr
    return out


def _ugrad_u(gu, u):
    """(u . grad) u with ``gu[i, j] = d u_i / d x_j``."""
    return np.einsum("ij...,j...->i...", gu, u)


# --------------------------------------------------------------------------------------------
# weak forms (plane measure dx dy); scalars and switches come in as form parameters
# --------------------------------------------------------------------------------------------


@BilinearForm
def divergence(u, q, w):
    """-int q div u."""
    return -div(u) * q


@LinearForm
def gravity_load(v, w):
    """int rho g . v."""
    return w.rho * (w.g0 * v[0] + w.g1 * v[1])


@BilinearForm
def pressure_mass(p, q, w):
    """int p q."""
    return p * q


@BilinearForm
def velocity_mass(u, v, w):
    """int rho u . v."""
    return w.rho * dot(u, v)


@LinearForm
def source_load(q, w):
    """int s q."""
    return w.s * q


@LinearForm
def unit_load(q, w):
    """int q."""
    return q


@LinearForm
def momentum_residual(v, w):
    """int 2 eta D(u0):D(v) - p0 div v [+ rho ((grad u0) u0) . v]."""
    out = 2.0 * w.eta * ddot(w.Du, sym_grad(v)) - w.p * div(v)
    if w.inertia:
        out = out + w.rho * dot(_ugrad_u(w.uu.grad, np.asarray(w.uu)), v)
    return out


@BilinearForm
def momentum_jacobian(du, v, w):
    """Newton part in u: viscous (with d eta / d gamma_dot^2) and convective terms."""
    Dv = sym_grad(v)
    Ddu = _dev(sym_grad(du)) if w.deviatoric else sym_grad(du)
    out = 2.0 * w.eta * ddot(Ddu, Dv) + 8.0 * w.eg2 * ddot(w.Du, Ddu) * ddot(w.Du, Dv)
    if w.inertia:
        out = out + w.rho * dot(_ugrad_u(w.uu.grad, np.asarray(du))
                                + _ugrad_u(du.grad, np.asarray(w.uu)), v)
    return out


@BilinearForm
def viscosity_pressure_jacobian(dp, v, w):
    """Newton part in p: int 2 (d eta / d p) dp D(u0):D(v)."""
    return 2.0 * w.ep * dp * ddot(w.Du, sym_grad(v))


@LinearForm
def wall_residual(v, w):
    """int_wall kappa (u.n)(v.n) + T (v.t)."""
    return w.kappa * w.un * dot(v, w.n) + w.T * dot(v, w.t)


@BilinearForm
def wall_jacobian(du, v, w):
    """int_wall kappa (du.n)(v.n) + dT/ds (du.t)(v.t)."""
    return w.kappa * dot(du, w.n) * dot(v, w.n) + w.Ts * dot(du, w.t) * dot(v, w.t)


@BilinearForm
def wall_pressure_jacobian(dp, v, w):
    """int_wall dT/dp dp (v.t)."""
    return w.Tp * dp * dot(v, w.t)


@dataclass
class Wall:
    """A wall boundary: no penetration (penalty) and Coulomb friction.

    Parameters
    ----------
    facets : array
        Facet indices of the wall.
    normal : callable
        ``x -> n`` outward unit normal of the exact wall at points ``x`` (2, ...).
    velocity : callable
        ``x -> u_wall`` (2, ...) in m s-1.
    friction : float
        mu_w (1); ``inf`` makes the tangential condition a stiff no-slip penalty.
    slip_regularisation : float
        eps (m s-1) of the friction law.
    penalty : float
        kappa (Pa s m-1) of the no-penetration penalty.
    normal_stress : float or None
        p_n (Pa) for friction; ``None`` uses the solved pressure.
    pressure_smoothing : float
        Width (Pa) of the smooth positive part of p_n.
    """

    facets: np.ndarray
    normal: Callable
    velocity: Callable
    friction: float = 0.3
    slip_regularisation: float = 1e-3
    penalty: float = 1e8
    normal_stress: float | None = None
    pressure_smoothing: float = 0.0


def circle_wall(facets, centre=(0.0, 0.0), radius=1.0, omega=0.0, inside=True, **kw) -> Wall:
    """Wall on a circle of ``radius`` (m) about ``centre`` rotating at ``omega`` (rad s-1, CCW).

    ``inside=True``: material inside the circle (outward normal points away from the centre).
    """
    c = np.asarray(centre, float)
    sign = 1.0 if inside else -1.0

    def normal(x):
        dx = x[0] - c[0]
        dy = x[1] - c[1]
        r = np.sqrt(dx**2 + dy**2)
        return sign * np.array([dx / r, dy / r])

    def velocity(x):
        return omega * np.array([-(x[1] - c[1]), x[0] - c[0]])

    return Wall(np.asarray(facets), normal, velocity, **kw)


class PlanarFlow:
    """Steady planar Taylor–Hood flow problem with a (possibly nonlinear) rheology.

    Parameters
    ----------
    mesh : skfem.MeshTri
        Mesh (m).
    rheology : object
        Has ``viscosity(gamma_dot_sq, p) -> (eta, deta_dg2, deta_dp)`` and ``density``.
    gravity : tuple
        g (m s-2).
    inertia : bool
        Include ``rho (u . grad) u``.
    walls : list of Wall
    dirichlet : tuple (dofs, values) or None
        Velocity DOFs of ``self.ubasis`` held at ``values``.
    pressure_gauge : bool
        Add ``1e-10 * int p q`` to fix the pressure level when no traction boundary does.
    body_force : callable or None
        Extra ``x -> f`` (N m-3), e.g. for manufactured solutions.
    intorder : int
        Quadrature order.
    yield_pressure : callable or None
        ``x -> p`` (Pa): a given pressure field for the yield stress and the wall friction (e.g. a
        lithostatic estimate) instead of the solved pressure; ``None`` uses the solved ``p``.
    deviatoric : bool
        Viscous stress and shear rate from the in-plane deviator of ``D(u)`` (needed when a
        volume source makes ``div u != 0``); ``False`` (default) uses ``D(u)`` itself.
    """

    def __init__(self, mesh, rheology, gravity=(0.0, -9.8), inertia=True, walls=(),
                 dirichlet=None, pressure_gauge=False, body_force=None, intorder=4,
                 yield_pressure=None, deviatoric=False):
        self.mesh = mesh
        self.rheology = rheology
        self.rho = float(rheology.density)
        self.g = np.asarray(gravity, float)
        self.inertia = bool(inertia)
        self.walls = list(walls)
        self.yield_pressure = yield_pressure
        self.deviatoric = bool(deviatoric)
        self.S = None
        self.ubasis = Basis(mesh, ElementVector(ElementTriP2()), intorder=intorder)
        self.pbasis = Basis(mesh, ElementTriP1(), intorder=intorder)
        self.nu = self.ubasis.N
        self.np_ = self.pbasis.N
        self._wb = [(FacetBasis(mesh, self.ubasis.elem, facets=w.facets, intorder=intorder),
                     FacetBasis(mesh, self.pbasis.elem, facets=w.facets, intorder=intorder))
                    for w in self.walls]
        self.B = asm(divergence, self.ubasis, self.pbasis)
        rho, g = self.rho, self.g
        fb = body_force
        self.F = asm(gravity_load, self.ubasis, rho=rho, g0=g[0], g1=g[1])
        if fb is not None:
            self.F = self.F + asm(LinearForm(lambda v, w: dot(fb(w.x), v)), self.ubasis)
        self.M_p = None
        if pressure_gauge:
            self.M_p = 1e-10 * asm(pressure_mass, self.pbasis)
        n = self.nu + self.np_
        self.free = np.ones(n, bool)
        self.u_dirichlet = np.zeros(self.nu)
        if dirichlet is not None:
            dofs, values = dirichlet
            dofs = np.asarray(dofs)
            self.free[dofs] = False
            self.u_dirichlet[dofs] = values
        # residual scale: the body-force load; problems without one scale by their first residual
        self.F_scale = float(np.linalg.norm(self.F[self.free[: self.nu]]))
        self.dt = None
        self.u_old = None
        self._M = None

    def set_time_step(self, dt: float | None, u_old=None):
        """Turn the problem into an implicit Euler step ``rho (u - u_old) / dt + ...`` (or back
        to steady with ``dt=None``)."""
        self.dt = None if dt is None else check_positive("dt", dt)
        self.u_old = None if u_old is None else np.asarray(u_old, float)
        if self.dt is not None and self._M is None:
            self._M = asm(velocity_mass, self.ubasis, rho=self.rho)

    def set_volume_source(self, s):
        """Prescribe ``div u = s`` (s-1) in the continuity equation; ``None`` removes it.

        Parameters
        ----------
        s : callable, array or None
            ``x -> s`` on quadrature points ``x`` (2, nelems, nqp), or an array of the
            quadrature values (nelems, nqp) of ``self.pbasis``.

        Returns
        -------
        float
            The net source ``int s dA`` (m2 s-1 per metre of depth).
        """
        if s is None:
            self.S = None
            return 0.0
        x = np.asarray(self.pbasis.global_coordinates())
        if callable(s):
            s = s(x)
        s = np.asarray(s, float)
        if s.shape != x.shape[1:]:
            raise ParameterError(f"volume source must have the quadrature shape {x.shape[1:]}, "
                                 f"got {s.shape}")
        if not np.all(np.isfinite(s)):
            raise ParameterError("volume source must be finite")
        self.S = asm(source_load, self.pbasis, s=s)
        return float(np.sum(self.S))

    # ------------------------------------------------------------------ fields
    def fields(self, u, p):
        """Quadrature fields: u, grad u, p, gamma_dot^2, eta and its derivatives."""
        uu = self.ubasis.interpolate(u)
        pp = self.pbasis.interpolate(p)
        Du = sym_grad(uu)
        if self.deviatoric:
            Du = _dev(Du)
        g2 = 2.0 * ddot(Du, Du)
        if self.yield_pressure is None:
            eta, eg2, ep = self.rheology.viscosity(g2, np.asarray(pp))
        else:
            if not hasattr(self, "_py"):
                self._py = self.yield_pressure(np.asarray(self.ubasis.global_coordinates()))
            eta, eg2, ep = self.rheology.viscosity(g2, self._py)
            ep = np.zeros_like(ep)
        return {"uu": uu, "Du": Du, "p": np.asarray(pp), "g2": g2, "eta": eta, "eg2": eg2, "ep": ep}

    def residual_and_jacobian(self, u, p, jacobian=True):
        """Residual vector ``R`` (momentum then continuity) and Newton Jacobian ``J``."""
        f = self.fields(u, p)
        rho, inertia = self.rho, self.inertia
        ru = asm(momentum_residual, self.ubasis, uu=f["uu"], Du=f["Du"], p=f["p"],
                 eta=f["eta"], rho=rho, inertia=inertia) - self.F
        if self.dt is not None:
            ru = ru + self._M @ (u - self.u_old) / self.dt
        rp = self.B @ u
        if self.S is not None:
            rp = rp + self.S
        if self.M_p is not None:
            rp = rp + self.M_p @ p
        J = None
        if jacobian:
            Auu = asm(momentum_jacobian, self.ubasis, uu=f["uu"], Du=f["Du"], eta=f["eta"],
                      eg2=f["eg2"], rho=rho, inertia=inertia, deviatoric=self.deviatoric)
            if self.dt is not None:
                Auu = Auu + self._M / self.dt
            Aup = asm(viscosity_pressure_jacobian, self.pbasis, self.ubasis, Du=f["Du"],
                      ep=f["ep"]) + self.B.T
        for wall, (fu, fp) in zip(self.walls, self._wb, strict=True):
            wr, wj = self._wall_terms(wall, fu, fp, u, p, jacobian)
            ru = ru + wr
            if jacobian:
                Auu = Auu + wj[0]
                Aup = Aup + wj[1]
        R = np.concatenate([ru, rp])
        if jacobian:
            App = self.M_p if self.M_p is not None else sp.csr_matrix((self.np_, self.np_))
            J = sp.bmat([[Auu, Aup], [self.B, App]], format="csr")
        return R, J

    def _wall_terms(self, wall, fu, fp, u, p, jacobian):
        from .rheology import coulomb_wall

        uu = fu.interpolate(u)
        x = np.asarray(fu.global_coordinates())
        n = wall.normal(x)
        t = np.array([-n[1], n[0]])
        uw = wall.velocity(x)
        slip = dot(np.asarray(uu) - uw, t)
        if wall.normal_stress is None and self.yield_pressure is not None:
            pn = self.yield_pressure(x)
            from_p = False
        elif wall.normal_stress is None:
            pn = np.asarray(fp.interpolate(p))
            from_p = True
        else:
            pn = np.full_like(slip, float(wall.normal_stress))
            from_p = False
        kappa = wall.penalty
        if np.isinf(wall.friction):
            T, Ts, Tp = kappa * slip, np.full_like(slip, kappa), np.zeros_like(slip)
        else:
            T, Ts, Tp = coulomb_wall(slip, pn, wall.friction, wall.slip_regularisation,
                                      wall.pressure_smoothing)
        un = dot(np.asarray(uu) - uw, n)

        res = asm(wall_residual, fu, un=un, n=n, t=t, T=T, kappa=kappa)
        if not jacobian:
            return res, None

        Juu = asm(wall_jacobian, fu, n=n, t=t, Ts=Ts, kappa=kappa)
        if from_p and wall.normal_stress is None:
            Jup = asm(wall_pressure_jacobian, fp, fu, t=t, Tp=Tp)
        else:
            Jup = sp.csr_matrix((self.nu, self.np_))
        return res, (Juu, Jup)

    # ------------------------------------------------------------------ solver
    def _norm(self, R, u_scale):
        ru = R[: self.nu][self.free[: self.nu]]
        rp = R[self.nu:]
        return float(np.hypot(np.linalg.norm(ru) / self.F_scale,
                              np.linalg.norm(rp) / (u_scale * self._p_scale())))

    def _p_scale(self):
        if not hasattr(self, "_ps"):
            ones = asm(unit_load, self.pbasis)
            self._ps = max(float(np.linalg.norm(ones)), 1e-300)
        return self._ps

    def newton(self, u0=None, p0=None, tol=1e-8, max_iter=30, u_scale=1.0, line_search=8,
               raise_on_failure=True, verbose=False) -> NewtonReport:
        """Newton's method (:func:`granseg.fem.newton.newton`) with the ``"least_bad"`` line
        search of ``line_search`` halvings: each iterate takes the first halving step that
        lowers the residual, or the least bad trial step.

        Parameters
        ----------
        tol : float
            Target of the scaled residual norm (momentum / gravity load, continuity / u_scale).
        u_scale : float
            Velocity scale (m s-1) of the continuity residual.
        raise_on_failure : bool
            Raise :class:`ConvergenceError` when ``max_iter`` is reached above ``tol``.

        Returns
        -------
        NewtonReport
            With the final velocity ``.u`` and pressure ``.p``.
        """
        u = self.u_dirichlet.copy() if u0 is None else np.asarray(u0, float).copy()
        u[~self.free[: self.nu]] = self.u_dirichlet[~self.free[: self.nu]]
        p = np.zeros(self.np_) if p0 is None else np.asarray(p0, float).copy()
        self._u_scale = u_scale
        _, rep = newton(self, np.concatenate([u, p]), tol=tol, max_iter=max_iter,
                        line_search=LineSearch("least_bad", max_halvings=line_search),
                        raise_on_failure=raise_on_failure, verbose=verbose)
        return rep

    # -- the problem as :func:`granseg.fem.newton.newton` sees it -----------------------------
    def residual_jacobian(self, x, jacobian=True):
        return self.residual_and_jacobian(x[: self.nu], x[self.nu:], jacobian)

    def residual_norm(self, R) -> float:
        """Scaled residual norm; a problem without a body-force load is scaled by its first
        residual."""
        if not self.F_scale > 0:
            self.F_scale = max(float(np.linalg.norm(R[: self.nu][self.free[: self.nu]])), 1e-300)
        return self._norm(R, self._u_scale)

    def newton_step(self, R, J, shift=None):
        """Correction on the free DOFs (zero on the Dirichlet ones)."""
        A = J if shift is None else J + shift
        free = self.free
        dx = np.zeros(self.nu + self.np_)
        dx[free] = -solve_sparse(A[free][:, free], R[free])
        return dx

    def pseudo_mass(self):
        """Pseudo-time mass matrix: rho times the velocity mass, zero for p."""
        M = asm(velocity_mass, self.ubasis, rho=self.rho)
        return sp.block_diag([M, sp.csr_matrix((self.np_, self.np_))]).tocsr()
