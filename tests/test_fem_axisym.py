"""Verification of the axisymmetric Taylor–Hood forms (granseg.fem.axisym)."""

import numpy as np
import pytest
from skfem import MeshTri

from granseg.errors import ConvergenceError
from granseg.fem.axisym import AxisymFlow
from granseg.fem.rheology import DruckerPrager, Newtonian


def _box(n, R=1.0, L=1.0):
    m = MeshTri.init_tensor(np.linspace(0, R, n + 1), np.linspace(0, L, n + 1))
    return m.with_boundaries({
        "axis": lambda x: np.isclose(x[0], 0.0),
        "wall": lambda x: np.isclose(x[0], R),
        "bottom": lambda x: np.isclose(x[1], 0.0),
        "top": lambda x: np.isclose(x[1], L),
    })


def _l2(flow, x, exact):
    """r-weighted L2 norm of the velocity error, (∫ |u - u_ex|² r dr dz)^½."""
    u, _ = flow.split(x)
    uf = np.asarray(flow.ub.interpolate(u))
    X = np.asarray(flow.ub.global_coordinates())
    ur, uz = exact(X)
    dx = flow.ub.dx
    return float(np.sqrt(np.sum(((uf[0] - ur) ** 2 + (uf[1] - uz) ** 2) * X[0] * dx)))


def test_hagen_poiseuille_exact():
    """Gravity-driven pipe flow u_z = -(ρ g / 4η)(R² − r²), p = 0 is in P2 × P1: reproduced to
    round-off, with the axis carrying only u_r = 0 (u_z free there)."""
    rho, g, eta, R = 1500.0, 9.8, 3.0, 0.02

    def exact(x):
        return 0.0 * x[0], -(rho * g / (4 * eta)) * (R**2 - x[0] ** 2)

    m = _box(4, R=R, L=0.05)
    flow = AxisymFlow(m, Newtonian(eta), rho, g, inertia=True,
                      dirichlet={"wall": exact, "bottom": exact, "top": exact},
                      pin_pressure=(0.0, 0.0))
    x, rep = flow.solve(tol=1e-12)
    u, p = flow.split(x)
    ur, uz = exact(flow.ub.doflocs)
    umax = rho * g * R**2 / (4 * eta)
    assert np.max(np.abs(u[1::2] - uz[1::2])) < 1e-10 * umax
    assert np.max(np.abs(u[0::2])) < 1e-10 * umax
    assert np.max(np.abs(p)) < 1e-8 * rho * g * R
    # mass conservation: the flux in equals the flux out (and the analytic value)
    q_exact = -np.pi * rho * g * R**4 / (8 * eta)
    assert flow.flux(x, "top") == pytest.approx(q_exact, rel=1e-10)
    assert flow.flux(x, "bottom") == pytest.approx(-q_exact, rel=1e-10)


def _manufactured():
    """Solenoidal field from the Stokes stream function ψ = r²(1 − r²)² sin(πz):
    u_r = −ψ_z / r, u_z = ψ_r / r, with p = cos(πr) sin(πz); body force f = −ηΔu + ∇p, using the
    vector Laplacian in cylindrical coordinates (Δu)_r = Δu_r − u_r/r²."""
    pi = np.pi

    def ur(r, z):
        return -pi * r * (1 - r**2) ** 2 * np.cos(pi * z)

    def uz(r, z):
        return (2 * (1 - r**2) ** 2 - 4 * r**2 * (1 - r**2)) * np.sin(pi * z)

    def exact(x):
        return ur(x[0], x[1]), uz(x[0], x[1])

    def lap(f, r, z, h=1e-3):
        frr = (f(r + h, z) - 2 * f(r, z) + f(r - h, z)) / h**2
        fzz = (f(r, z + h) - 2 * f(r, z) + f(r, z - h)) / h**2
        fr = (f(r + h, z) - f(r - h, z)) / (2 * h)
        return frr + fr / r + fzz

    def force(x, eta=1.0):
        r, z = x[0], x[1]
        dpdr = -pi * np.sin(pi * r) * np.sin(pi * z)
        dpdz = pi * np.cos(pi * r) * np.cos(pi * z)
        fr = -eta * (lap(ur, r, z) - ur(r, z) / r**2) + dpdr
        fz = -eta * lap(uz, r, z) + dpdz
        return fr, fz

    return exact, force


def test_manufactured_observed_order():
    """P2 velocity converges at order 3 in the r-weighted L2 norm (log-log fit over 3 meshes)."""
    exact, force = _manufactured()
    hs, errs = [], []
    for n in (4, 8, 16):
        m = _box(n)
        flow = AxisymFlow(m, Newtonian(1.0), 1.0, 0.0, inertia=False, body_force=force,
                          dirichlet={"wall": exact, "bottom": exact, "top": exact},
                          pin_pressure=(0.0, 0.0))
        x, _ = flow.solve(tol=1e-11)
        hs.append(1.0 / n)
        errs.append(_l2(flow, x, exact))
    order = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 2.7 < order < 3.5, (order, errs)


def test_nonconvergence_raises_with_history():
    """A Drucker–Prager solve given one Newton iteration must raise, carrying its residuals."""
    m = _box(4, R=0.02, L=0.05)
    flow = AxisymFlow(m, DruckerPrager(18.4, regularisation=0.01), 1500.0, 9.8, walls=("wall",),
                      friction={"wall": 0.31})
    with pytest.raises(ConvergenceError, match="residual history"):
        flow.solve(maxiter=1)
