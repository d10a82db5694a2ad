"""Axisymmetric (r–z, no swirl) incompressible flow with Taylor–Hood P2/P1 elements.

Strong form, for velocity u = (u_r, u_z), pressure p and density ρ in the meridian half-plane,

    ρ (u·∇)u = ∇·(2η D(u)) − ∇p + ρ g,     ∇·u = ∂_r u_r + u_r / r + ∂_z u_z = 0,

with the strain rate D(u) holding the hoop component D_θθ = u_r / r, g = (0, −g) and a viscosity
η(γ̇, p) that may depend on the shear-rate magnitude γ̇ = √(2 D:D) and on the pressure (regularised
Drucker–Prager plasticity: |τ| = μ p once yielded). Weak form: every integrand is weighted by r (the
2π factor cancels), the viscous term carries the hoop product 2η (u_r/r)(v_r/r), the divergence
carries u_r/r. The convective term has no extra term without swirl.

Boundary conditions: u_r = 0 on the symmetry axis; on a wall no penetration u·n = 0 (eliminated
exactly by a nodal rotation to the wall tangent) and a regularised Coulomb friction traction
τ_t = −μ_w p u_t / √(u_t² + ε²); traction free elsewhere (free surface, open outlet).

The nonlinear system is solved by Newton's method (:func:`granseg.fem.newton.newton`, Armijo line
search and a pseudo-transient fallback); the Jacobian is exact (viscosity derivatives with
respect to both γ̇² and p, convective and friction terms). Failure to converge raises
:class:`granseg.errors.ConvergenceError` with the residual history.
"""

from __future__ import annotations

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

from ..errors import ParameterError
from .assembly import BilinearForm, LinearForm
from .newton import LineSearch, newton, solve_sparse
from .rheology import coulomb_wall, positive_part

INTORDER = 4


# --------------------------------------------------------------------------------------------
# kinematics (DiscreteField helpers, x[0] = r, x[1] = z)
# --------------------------------------------------------------------------------------------


def _a(f):
    """``f`` as a plain array view: skfem's ``DiscreteField`` copies its whole array on every
    index (``u[0]``) and after every ufunc, which was a tenth of the hopper run; the values
    are the same, so the forms compute the same numbers."""
    return f.view(np.ndarray) if isinstance(f, np.ndarray) else f


def strain(u, r):
    """Components (D_rr, D_zz, D_rz, D_θθ) of the axisymmetric strain rate of ``u`` (1/s)."""
    g = u.grad
    return g[0][0], g[1][1], 0.5 * (g[0][1] + g[1][0]), _a(u)[0] / r


def ddot(a, b):
    """D(a):D(b) for strain tuples from :func:`strain`."""
    return a[0] * b[0] + a[1] * b[1] + 2.0 * a[2] * b[2] + a[3] * b[3]


def div_r(u, r):
    """Axisymmetric divergence ∂_r u_r + u_r/r + ∂_z u_z (1/s)."""
    return u.grad[0][0] + _a(u)[0] / r + u.grad[1][1]


# --------------------------------------------------------------------------------------------
# weak forms (r-weighted)
# --------------------------------------------------------------------------------------------


@BilinearForm
def viscous(u, v, w):
    """∫ 2η D(u):D(v) r + ∫ 8 η' (D(u⁰):D(δu)) (D(u⁰):D(v)) r (Newton part in γ̇²)."""
    r = _a(w.x)[0]
    Du, Dv = strain(u, r), strain(v, r)
    out = 2.0 * _a(w["eta"]) * ddot(Du, Dv)
    if "deta" in w:
        D0 = strain(w["u0"], r)
        out = out + 8.0 * _a(w["deta"]) * ddot(D0, Du) * ddot(D0, Dv)
    return out * r


@BilinearForm
def viscous_dp(q, v, w):
    """∫ 2 (∂η/∂p) δp D(u⁰):D(v) r (Newton coupling of viscosity to pressure)."""
    r = _a(w.x)[0]
    return 2.0 * _a(w["detadp"]) * _a(q) * ddot(strain(w["u0"], r), strain(v, r)) * r


@BilinearForm
def divergence(u, q, w):
    """−∫ q ∇·u r."""
    r = _a(w.x)[0]
    return -_a(q) * div_r(u, r) * r


@BilinearForm
def convection_jac(u, v, w):
    """ρ ∫ [(δu·∇)u⁰ + (u⁰·∇)δu]·v r."""
    u0 = w["u0"]
    r = _a(w.x)[0]
    ua, va, u0a = _a(u), _a(v), _a(u0)
    out = 0.0
    for i in range(2):
        ci = 0.0
        for j in range(2):
            ci = ci + ua[j] * u0.grad[i][j] + u0a[j] * u.grad[i][j]
        out = out + ci * va[i]
    return _a(w["rho"]) * out * r


@LinearForm
def residual_u(v, w):
    """∫ [2η D(u⁰):D(v) − p⁰ ∇·v + ρ (u⁰·∇)u⁰·v − f·v] r (gravity is added separately)."""
    r = _a(w.x)[0]
    u0 = w["u0"]
    u0a, va = _a(u0), _a(v)
    out = 2.0 * _a(w["eta"]) * ddot(strain(u0, r), strain(v, r)) - _a(w["p0"]) * div_r(v, r)
    for i in range(2):
        ci = 0.0
        for j in range(2):
            ci = ci + u0a[j] * u0.grad[i][j]
        out = out + _a(w["rho"]) * ci * va[i]
    out = out - (_a(w["fr"]) * va[0] + _a(w["fz"]) * va[1])
    return out * r


@LinearForm
def residual_p(q, w):
    """−∫ q ∇·u⁰ r."""
    r = _a(w.x)[0]
    return -_a(q) * div_r(w["u0"], r) * r


def _tangent(w):
    n = _a(w.n)
    return -n[1], n[0]


@BilinearForm
def friction_uu(u, v, w):
    """Coulomb friction, Newton part in u: ∫ μ_w p₊ ε²/(u_t²+ε²)^{3/2} δu_t v_t r ds."""
    tr, tz = _tangent(w)
    ua, va = _a(u), _a(v)
    ut = ua[0] * tr + ua[1] * tz
    vt = va[0] * tr + va[1] * tz
    return _a(w["kt"]) * ut * vt * _a(w.x)[0]


@BilinearForm
def friction_up(q, v, w):
    """Coulomb friction, Newton part in p: ∫ μ_w H(p) δp u_t/√(u_t²+ε²) v_t r ds."""
    tr, tz = _tangent(w)
    va = _a(v)
    vt = va[0] * tr + va[1] * tz
    return _a(w["kp"]) * _a(q) * vt * _a(w.x)[0]


@LinearForm
def friction_res(v, w):
    """Coulomb friction traction: ∫ μ_w p₊ u_t/√(u_t²+ε²) v_t r ds."""
    tr, tz = _tangent(w)
    va = _a(v)
    vt = va[0] * tr + va[1] * tz
    return _a(w["tau"]) * vt * _a(w.x)[0]


@BilinearForm
def _mass_r(u, v, w):
    """ρ ∫ u·v r (pseudo-time mass matrix)."""
    ua, va = _a(u), _a(v)
    return _a(w["rho"]) * (ua[0] * va[0] + ua[1] * va[1]) * _a(w.x)[0]


@LinearForm
def facet_flux(q, w):
    """∫ u⁰·n q r ds (volumetric flux per radian, weighted by the test function)."""
    u0, n = _a(w["u0"]), _a(w.n)
    return (u0[0] * n[0] + u0[1] * n[1]) * _a(q) * _a(w.x)[0]


# --------------------------------------------------------------------------------------------
# the problem
# --------------------------------------------------------------------------------------------


class AxisymFlow:
    """Axisymmetric Taylor–Hood flow problem on a mesh with named boundaries.

    Parameters
    ----------
    mesh : skfem.MeshTri
        Meridian section, r = mesh.p[0] ≥ 0, z = mesh.p[1]; ``mesh.boundaries`` names facets.
    rheology : object
        A rheology of :mod:`granseg.fem.rheology`: ``.viscosity(gamma2, p) -> (eta,
        d eta/d gamma2, d eta/d p)`` in Pa s (e.g. ``Newtonian`` for verification).
    rho : float
        Density (kg/m³); multiplies gravity and, if ``inertia``, the convective term.
    gravity : float
        g (m/s²) acting along −z.
    axis : str or None
        Name of the symmetry-axis boundary (u_r = 0 there).
    walls : sequence of str
        Boundaries with no penetration u·n = 0.
    friction : dict, optional
        ``{boundary: mu_w}``: Coulomb friction coefficient on (some of) the walls.
    friction_eps : float
        Slip-velocity regularisation ε (m/s) of the Coulomb law.
    inertia : bool
        Include ρ (u·∇)u.
    dirichlet : dict, optional
        ``{boundary: callable(x) -> (u_r, u_z)}``: prescribed velocity (used for verification).
    body_force : callable, optional
        ``f(x) -> (f_r, f_z)`` (N/m³) added to the momentum equation (manufactured solutions).
    pin_pressure : (float, float), optional
        Point (r, z) whose nearest pressure node is held at p = 0 (for fully enclosed flows).
    pressure_smoothing : float
        Scale s (Pa) of the softplus that replaces p by a smooth positive pressure in the
        viscosity and the wall friction (see :meth:`smooth_pressure`); 0 passes p unchanged.
    """

    def __init__(self, mesh, rheology, rho=1.0, gravity=0.0, *, axis="axis", walls=(),
                 friction=None, friction_eps=1e-4, inertia=True, dirichlet=None,
                 body_force=None, pin_pressure=None, pressure_smoothing=0.0):
        if rho <= 0:
            raise ParameterError(f"rho={rho!r} kg/m3 must be positive")
        if np.min(mesh.p[0]) < -1e-14:
            raise ParameterError(f"mesh has r < 0 (min r={np.min(mesh.p[0])!r} m)")
        self.mesh = mesh
        self.rheology = rheology
        self.rho = float(rho)
        self.gravity = float(gravity)
        self.inertia = bool(inertia)
        self.friction = dict(friction or {})
        self.friction_eps = float(friction_eps)
        self.pressure_smoothing = float(pressure_smoothing)
        self.ue = ElementVector(ElementTriP2())
        self.ub = Basis(mesh, self.ue, intorder=INTORDER)
        self.pb = Basis(mesh, ElementTriP1(), intorder=INTORDER)
        self.nu, self.np_ = self.ub.N, self.pb.N
        self.fbu = {}
        self.fbp = {}
        for name in self.friction:
            self.fbu[name] = FacetBasis(mesh, self.ue, facets=mesh.boundaries[name],
                                        intorder=INTORDER)
            self.fbp[name] = FacetBasis(mesh, ElementTriP1(), facets=mesh.boundaries[name],
                                        intorder=INTORDER)
        self._force = body_force
        self._pin = None
        if pin_pressure is not None:
            d2 = np.sum((mesh.p - np.asarray(pin_pressure, float)[:, None]) ** 2, axis=0)
            self._pin = int(np.argmin(d2))
        self._T, self._u_fixed = self._constraints(axis, walls, dirichlet or {})
        self._D = asm(divergence, self.ub, self.pb)  # (np, nu), reused every iteration

    # -- constraints -----------------------------------------------------------------------
    def _constraints(self, axis, walls, dirichlet):
        """Sparse T (full -> reduced velocity-pressure map) and the fixed velocity values."""
        mesh, ub = self.mesh, self.ub
        normals: dict[int, list[np.ndarray]] = {}
        fixed = np.zeros(self.nu)
        is_fixed = np.zeros(self.nu, bool)
        for name in walls:
            facets = mesh.boundaries[name]
            n_f = self._facet_normals(facets)
            nodes_f = mesh.facets[:, facets]  # (2, nf)
            node_n: dict[int, np.ndarray] = {}
            for k in range(facets.size):
                for a in nodes_f[:, k]:
                    node_n[int(a)] = node_n.get(int(a), 0.0) + n_f[:, k]
            for a, nv in node_n.items():
                normals.setdefault(2 * a, []).append(nv / np.linalg.norm(nv))
            # P2 facet (mid-edge) dofs, in the order of ``facets``
            nv0 = mesh.p.shape[1]
            for k, fct in enumerate(facets):
                normals.setdefault(2 * (nv0 + int(fct)), []).append(n_f[:, k])
        if axis is not None:
            dofs = ub.get_dofs(facets=mesh.boundaries[axis])
            for d in np.concatenate([dofs.nodal["u^1"], dofs.facet["u^1"]]):
                normals.setdefault(int(d), []).append(np.array([1.0, 0.0]))
        for name, fun in dirichlet.items():
            dofs = ub.get_dofs(facets=mesh.boundaries[name])
            for comp in (0, 1):
                key = f"u^{comp + 1}"
                d = np.concatenate([dofs.nodal[key], dofs.facet[key]])
                vals = np.asarray(fun(ub.doflocs[:, d]))[comp]
                fixed[d] = vals
                is_fixed[d] = True
        rows, cols, vals = [], [], []

        def unit_columns(dofs, col):
            """Append one unit column per dof of ``dofs`` (free components), numbered from
            ``col``; the next column number."""
            for d in dofs:
                rows.append(d)
                cols.append(col)
                vals.append(1.0)
                col += 1
            return col

        col = 0
        for d0 in range(0, self.nu, 2):
            pair = (d0, d0 + 1)
            if is_fixed[d0] or is_fixed[d0 + 1]:
                col = unit_columns([d for d in pair if not is_fixed[d]], col)
                continue
            ns = normals.get(d0)
            if not ns:
                col = unit_columns(pair, col)
                continue
            nmat = np.array(ns)
            rank = np.linalg.matrix_rank(nmat, tol=1e-3)
            if rank >= 2:
                continue  # both components constrained: the velocity vanishes here
            nv = nmat[0] / np.linalg.norm(nmat[0])
            t = np.array([-nv[1], nv[0]])
            rows += [d0, d0 + 1]
            cols += [col, col]
            vals += [t[0], t[1]]
            col += 1
        nvel = col
        ncol = nvel
        for k in range(self.np_):
            if k == self._pin:
                continue
            rows.append(self.nu + k)
            cols.append(ncol)
            vals.append(1.0)
            ncol += 1
        T = sp.csr_matrix((vals, (rows, cols)), shape=(self.nu + self.np_, ncol))
        return T, fixed

    def _facet_normals(self, facets):
        """Outward unit normals (2, nf) of boundary ``facets``."""
        mesh = self.mesh
        a, b = mesh.p[:, mesh.facets[0, facets]], mesh.p[:, mesh.facets[1, facets]]
        t = b - a
        n = np.array([t[1], -t[0]]) / np.linalg.norm(t, axis=0)
        # orient outward: compare with the vector from the element centroid to the facet midpoint
        el = mesh.f2t[0, facets]
        c = mesh.p[:, mesh.t[:, el]].mean(axis=1)
        mid = 0.5 * (a + b)
        sgn = np.sign(np.sum(n * (mid - c), axis=0))
        return n * sgn

    # -- state helpers ---------------------------------------------------------------------
    def zero_state(self) -> np.ndarray:
        """Velocity–pressure vector with the prescribed velocity values and zero pressure."""
        x = np.zeros(self.nu + self.np_)
        x[: self.nu] = self._u_fixed
        return x

    def project(self, x):
        """Make ``x`` satisfy the constraints (rotate onto wall tangents, zero on the axis)."""
        y = self.zero_state()
        T = self._T
        # least-squares projection onto the columns of T (orthonormal columns)
        y += T @ (T.T @ (x - self.zero_state()))
        return y

    def split(self, x):
        return x[: self.nu], x[self.nu:]

    def _body_force(self):
        if self._force is None:
            z = np.zeros(np.asarray(self.ub.global_coordinates()).shape[1:])
            return z, z
        X = np.asarray(self.ub.global_coordinates())
        fr, fz = self._force(X)
        return np.asarray(fr, float), np.asarray(fz, float)

    # -- assembly --------------------------------------------------------------------------
    def smooth_pressure(self, p):
        """Softplus p_s = s ln(1 + e^{p/s}) of the pressure and its derivative (s =
        ``pressure_smoothing`` Pa; identity when s = 0). Friction needs p₊; the kink of max(p, 0)
        where the pressure crosses zero (free surface, orifice) stalls Newton, the softplus does
        not, and differs from p₊ by at most s ln 2."""
        s = self.pressure_smoothing
        if s <= 0:
            return p, np.ones_like(p)
        return positive_part(p, 0.0, s, form="softplus")

    def fields(self, x):
        """Quadrature-point fields of state ``x``: (u field, p values, γ̇², η, dη/dγ̇², dη/dp)."""
        u, p = self.split(x)
        uf = self.ub.interpolate(u)
        pq = np.asarray(self.pb.interpolate(p))
        r = self.ub.global_coordinates()[0]
        Du = strain(uf, r)
        g2 = 2.0 * ddot(Du, Du)
        ps, dps = self.smooth_pressure(pq)
        eta, de, dp = self.rheology.viscosity(g2, ps)
        return uf, pq, g2, eta, de, dp * dps

    def residual(self, x, want_jacobian=True):
        """Full residual vector and (optionally) the exact Jacobian (full, unreduced)."""
        u, p = self.split(x)
        uf, pq, _, eta, de, dp = self.fields(x)
        fr, fz = self._fr_fz
        rho_c = self.rho if self.inertia else 0.0
        Ru = asm(residual_u, self.ub, u0=uf, p0=pq, eta=eta, rho=rho_c, fr=fr, fz=fz)
        Ru = Ru + self._gload
        Rp = asm(residual_p, self.pb, u0=self.ub.interpolate(u))
        fric = {}
        for name, mu_w in self.friction.items():
            fu = self.fbu[name].interpolate(u)
            fp = np.asarray(self.fbp[name].interpolate(p))
            n = np.asarray(self.fbu[name].normals)
            ut = -fu[0] * n[1] + fu[1] * n[0]
            ps, dps = self.smooth_pressure(fp)
            tau, dt_ds, dt_dp = coulomb_wall(ut, ps, mu_w, self.friction_eps)
            Ru = Ru + asm(friction_res, self.fbu[name], tau=tau)
            fric[name] = (dt_ds, dt_dp * dps)
        R = np.concatenate([Ru, Rp])
        if not want_jacobian:
            return R, None
        A = asm(viscous, self.ub, eta=eta, deta=de, u0=uf)
        if self.inertia:
            A = A + asm(convection_jac, self.ub, u0=uf, rho=self.rho)
        B = asm(viscous_dp, self.pb, self.ub, detadp=dp, u0=uf)  # (nu, np)
        for name, (kt, kp) in fric.items():
            A = A + asm(friction_uu, self.fbu[name], kt=kt)
            B = B + asm(friction_up, self.fbp[name], self.fbu[name], kp=kp)
        D = self._D
        J = sp.bmat([[A, B + D.T], [D, None]], format="csr")
        return R, J

    # -- Newton ----------------------------------------------------------------------------
    def solve(self, x0=None, *, tol=1e-8, maxiter=40, min_step=1e-4, report=None,
              pseudo_time=1e-2, step_tol=1e-6, loose_tol=1e-3):
        """Newton's method (:func:`granseg.fem.newton.newton`) with the ``"armijo"`` line search
        (smallest step ``min_step``), falling back on pseudo-transient continuation from
        ``pseudo_time`` (s; ``None``: no fallback), with the increment criterion of
        ``step_tol`` and ``loose_tol``.

        ``x0`` (default zero) is projected onto the constraints; ``tol`` applies to the reduced
        residual norm over the norm of the gravity/body-force load (or 1 if there is none).

        Returns
        -------
        x : ndarray
            Converged velocity–pressure vector.
        report : granseg.fem.newton.NewtonReport
        """
        x = self.zero_state() if x0 is None else self.project(np.asarray(x0, float))
        self._fr_fz = self._body_force()
        self._gload = asm(LinearForm(lambda v, w: self.rho * self.gravity * v[1]
                                     * w.x[0]), self.ub)
        T = self._T
        scale = np.linalg.norm(T.T[:, : self.nu] @ self._gload)
        self._scale = max(scale,
                          np.linalg.norm(T.T @ self.residual(self.zero_state(), False)[0]),
                          1e-300)
        return newton(self, x, tol=tol, max_iter=maxiter,
                      line_search=LineSearch("armijo", min_step=min_step),
                      pseudo_time=pseudo_time, step_tol=step_tol, loose_tol=loose_tol,
                      report=report)

    # -- the problem as :func:`granseg.fem.newton.newton` sees it -----------------------------
    def residual_jacobian(self, x, jacobian=True):
        return self.residual(x, want_jacobian=jacobian)

    def residual_norm(self, R) -> float:
        """Norm of the reduced residual over the load scale of :meth:`solve`."""
        return float(np.linalg.norm(self._T.T @ R) / self._scale)

    def newton_step(self, R, J, shift=None):
        """Correction in the constrained (rotated, reduced) space, mapped back to full DOFs."""
        T = self._T
        A = J if shift is None else J + shift
        return T @ solve_sparse((T.T @ A @ T).tocsr(), -(T.T @ R))

    def pseudo_mass(self):
        """Pseudo-time mass matrix: rho times the r-weighted velocity mass, zero for p."""
        mass = asm(_mass_r, self.ub, rho=self.rho)
        return sp.block_diag([mass, sp.csr_matrix((self.np_, self.np_))]).tocsr()

    # -- diagnostics -----------------------------------------------------------------------
    def flux(self, x, boundary) -> float:
        """Volumetric flux ∫ u·n 2π r ds (m³/s) out of boundary ``boundary``."""
        u, _ = self.split(x)
        fb = FacetBasis(self.mesh, self.ue, facets=self.mesh.boundaries[boundary],
                        intorder=INTORDER)
        fq = FacetBasis(self.mesh, ElementTriP1(), facets=self.mesh.boundaries[boundary],
                        intorder=INTORDER)
        vals = asm(facet_flux, fq, u0=fb.interpolate(u))
        return float(2.0 * np.pi * vals.sum())

