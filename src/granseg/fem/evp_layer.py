"""Shear elasticity in the flowing layer: a 1-D elasto-viscoplastic layer against the rigid one.

Physics. The drum's flowing layer is approximated by an infinite layer of depth ``H`` (m, the
FEM's delta0) on a plane inclined at ``theta`` (the FEM's dynamic angle of repose), ``y`` normal
to the plane (``y = 0`` the base, at rest: the bed; ``y = H`` the traction-free surface), with
the lithostatic pressure ``p = rho g cos(theta) (H - y)`` and the same regularised Drucker–Prager
strength as the drum (:class:`granseg.fem.rheology.DruckerPrager`). Its flow curve in simple shear
is ``tau = F(gamma_dot, p) = eta(gamma_dot^2, p) gamma_dot``, monotone in ``gamma_dot``.
Momentum, started from rest with gravity switched on at ``t = 0``:

.. math::

    \\rho \\partial_t u = \\partial_y \\tau + \\rho g \\sin\\theta, \\qquad u(0) = 0,
    \\quad \\tau(H) = 0 .

*Rigid viscoplastic* (the drum model): ``tau = F(du/dy, p)``.
*Elasto-viscoplastic* (Maxwell type, the scalar simple-shear form of Saramito, J. Non-Newtonian
Fluid Mech. 145, 2007): the shear rate is split into an elastic and a plastic part,

.. math::

    \\partial_t \\tau = G (\\partial_y u - \\dot\\gamma_p), \\qquad \\tau = F(\\dot\\gamma_p, p),

``G = E / (2 (1 + nu))``, i.e. the plastic rate is the rigid model's rate at the current stress.
In steady state ``gamma_dot_p = du/dy`` and the two models have the same equations, so the same
solution. The relaxation time is ``t_r = eta_s / G`` with ``eta_s = tau / gamma_dot`` the secant
viscosity, and the Deborah number ``De = t_r gamma_dot = tau / G`` (the elastic shear strain).
Limits: plane simple shear only (no normal-stress differences: in an upper-convected Maxwell
model in simple shear ``tau_yy = 0`` and this shear equation is exact, while ``tau_xx = 2 De tau``
is left out of the yield function, an O(De) effect); the pressure is lithostatic and fixed (no
elastic compressibility, measured in :mod:`granseg.fem.elastic`); no bed below ``y = 0`` and no
feeding of the layer by the drum's rotation, so the layer's speed is set by the excess of
``tan(theta)`` over ``mu`` and by eta_min, not by the drum's mass balance.

Discretisation. ``N`` cells of size ``h = H / N``; ``u`` at the nodes ``y_j = j h`` (``u_0 = 0``),
``tau`` and ``gamma_dot_p`` at the cell midpoints, lumped nodal masses (half a cell at the
surface). The steady discrete stress is exactly ``rho g sin(theta) (H - y)`` at the midpoints, so
the steady velocity is the midpoint quadrature of ``int F^{-1}`` (second order). Both models use
the same grid, the same implicit Euler steps (Newton's method per step, exact Jacobian) on the same
time grid: ``dt`` grows geometrically from ``dt_initial`` by ``dt_growth`` up to ``dt_max``, to
``t_end``. Implicit Euler because the EVP system is stiff: ``G / eta`` reaches ``G / eta_min``
(measured and reported as ``stiffness_rate_s-1``), far beyond an explicit step's reach. A final
steady Newton solve (the time derivatives dropped) of each model gives the steady states compared.

Public API: :class:`Layer` (a drum run's layer: :func:`granseg.fem.elastic.layer_from_drum`),
:func:`simulate`, :func:`steady`, :func:`exact_steady`, :func:`compare`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from ..errors import ConvergenceError, ParameterError
from ..progress import members, report
from .rheology import DruckerPrager


@dataclass(frozen=True)
class Layer:
    """A uniform layer on an incline (SI units).

    Parameters
    ----------
    depth : float
        H (m).
    angle_deg : float
        Inclination theta (deg).
    density, gravity : float
        rho (kg m-3), g (m s-2).
    rheology : DruckerPrager
        Regularised strength (friction, lambda, eta_min).
    shear_modulus : float
        G (Pa) of the elasto-viscoplastic model.
    cells : int
        N.
    """

    depth: float
    angle_deg: float
    density: float
    gravity: float
    rheology: DruckerPrager
    shear_modulus: float
    cells: int = 100

    def __post_init__(self):
        for k in ("depth", "density", "gravity", "shear_modulus"):
            v = getattr(self, k)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(f"{k} must be > 0, got {v!r}")
        if not 0.0 < self.angle_deg < 90.0:
            raise ParameterError(f"angle_deg must be in (0, 90), got {self.angle_deg!r}")
        if int(self.cells) != self.cells or self.cells < 4:
            raise ParameterError(f"cells must be an integer >= 4, got {self.cells!r}")

    @property
    def h(self) -> float:
        return self.depth / self.cells

    @property
    def y_nodes(self) -> np.ndarray:
        return np.linspace(0.0, self.depth, self.cells + 1)

    @property
    def y_mid(self) -> np.ndarray:
        return (np.arange(self.cells) + 0.5) * self.h

    @property
    def pressure(self) -> np.ndarray:
        """Lithostatic p (Pa) at the midpoints."""
        th = np.radians(self.angle_deg)
        return self.density * self.gravity * np.cos(th) * (self.depth - self.y_mid)

    @property
    def mass(self) -> np.ndarray:
        """Lumped masses (kg m-2) of the unknown nodes 1..N."""
        m = np.full(self.cells, self.density * self.h)
        m[-1] *= 0.5
        return m

    @property
    def drive(self) -> float:
        """rho g sin(theta) (N m-3)."""
        return self.density * self.gravity * np.sin(np.radians(self.angle_deg))

    @property
    def acceleration(self) -> float:
        """g sin(theta) (m s-2)."""
        return self.gravity * np.sin(np.radians(self.angle_deg))

    def flow_curve(self, rate):
        """``tau = F(rate, p)`` (Pa) at the midpoints and ``dF/drate`` (Pa s)."""
        rate = np.asarray(rate, float)
        eta, eg2, _ = self.rheology.viscosity(rate**2, self.pressure)
        return eta * rate, eta + 2.0 * rate**2 * eg2


def _grad_matrix(n: int, h: float):
    """``gamma = Dg u``: midpoint rates from nodes 1..N (u_0 = 0), shape (N, N)."""
    return sp.diags([np.ones(n), -np.ones(n - 1)], [0, -1], shape=(n, n), format="csr") / h


def _residual(layer: Layer, model: str, x, x_old, dt):
    """Residual and Jacobian of one implicit Euler step (``dt = None``: steady)."""
    n = layer.cells
    Dg = _grad_matrix(n, layer.h)
    Div = (Dg * layer.h).T.tocsr()  # nodal force = tau_{j-1/2} - tau_{j+1/2} -> -Div tau
    m = layer.mass
    u = x[:n]
    rate = Dg @ u
    if model == "rigid":
        tau, dtau = layer.flow_curve(rate)
        R = -(Div @ tau) + m * layer.acceleration
        J = -(Div @ sp.diags(dtau) @ Dg)
        if dt is not None:
            R = R - m * (u - x_old[:n]) / dt
            J = J - sp.diags(m / dt)
        return R, J.tocsc()
    gp = x[n:]
    tau, dtau = layer.flow_curve(gp)
    G = layer.shear_modulus
    # the stress equation divided by G (rates, s-1), which keeps the Jacobian well scaled
    Ru = -(Div @ tau) + m * layer.acceleration
    Rg = rate - gp
    Juu = sp.csr_matrix((n, n))
    Jug = -(Div @ sp.diags(dtau))
    Jgu = Dg
    Jgg = sp.diags(np.full(n, -1.0))
    if dt is not None:
        Ru = Ru - m * (u - x_old[:n]) / dt
        Juu = sp.diags(-m / dt)
        tau_old, _ = layer.flow_curve(x_old[n:])
        Rg = Rg - (tau - tau_old) / (G * dt)
        Jgg = Jgg - sp.diags(dtau / (G * dt))
    J = sp.bmat([[Juu, Jug], [Jgu, Jgg]], format="csc")
    return np.concatenate([Ru, Rg]), J


def _newton(layer, model, x, x_old, dt, tol=1e-11, max_iter=50):
    scale = float(np.sum(layer.mass) * layer.acceleration)
    rate_scale = _rate_scale(layer)
    for it in range(max_iter + 1):
        R, J = _residual(layer, model, x, x_old, dt)
        res = float(np.max(np.abs(R[:layer.cells]))) / scale
        if model == "evp":
            res = max(res, float(np.max(np.abs(R[layer.cells:]))) / rate_scale)
        if res < tol:
            return x, it
        dx = spsolve(J, -R)
        step = 1.0
        for _ in range(30):
            xt = x + step * dx
            Rt, _ = _residual(layer, model, xt, x_old, dt)
            if np.linalg.norm(Rt) < np.linalg.norm(R) or step < 1e-6:
                break
            step *= 0.5
        x = xt
    raise ConvergenceError(f"layer Newton ({model}) did not reach {tol:.0e} in {max_iter} "
                           f"iterations (residual {res:.2e}, dt = {dt!r})")


def _rate_scale(layer: Layer) -> float:
    """Base shear rate (s-1) of the exact steady state: the residual scale of the EVP rates."""
    th = np.radians(layer.angle_deg)
    p0 = layer.density * layer.gravity * np.cos(th) * layer.depth
    tau0 = layer.drive * layer.depth
    eta_min = max(layer.rheology.viscosity_min, 1e-12)
    return max(abs(tau0 - layer.rheology.mu * p0) / eta_min, layer.rheology.regularisation)


def time_grid(dt_initial: float, dt_growth: float, dt_max: float, t_end: float) -> np.ndarray:
    """Times (s) from 0 to ``t_end``: steps growing by ``dt_growth`` up to ``dt_max``."""
    for k, v in (("dt_initial", dt_initial), ("dt_max", dt_max), ("t_end", t_end)):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(f"{k} must be > 0, got {v!r}")
    if not dt_growth >= 1.0:
        raise ParameterError(f"dt_growth must be >= 1, got {dt_growth!r}")
    t = [0.0]
    dt = float(dt_initial)
    while t[-1] < t_end * (1 - 1e-12):
        t.append(min(t[-1] + dt, t_end))
        dt = min(dt * dt_growth, dt_max)
    return np.asarray(t)


def simulate(layer: Layer, model: str, times: np.ndarray, progress=None):
    """Start-up from rest: nodal velocities (len(times), N + 1) (m s-1) and Newton iterations
    (``progress``, a :class:`granseg.progress.Progress`, hears the share of steps done)."""
    if model not in ("rigid", "evp"):
        raise ParameterError(f"model must be rigid or evp, got {model!r}")
    n = layer.cells
    x = np.zeros(n if model == "rigid" else 2 * n)
    out = np.zeros((len(times), n + 1))
    its = 0
    for k in range(1, len(times)):
        x, it = _newton(layer, model, x.copy(), x, times[k] - times[k - 1])
        its += it
        out[k, 1:] = x[:n]
        report(progress, k / (len(times) - 1), f"{model} step {k} of {len(times) - 1}, "
               f"t = {times[k]:.3g} s")
    return out, its, x


def steady(layer: Layer, model: str, x0=None):
    """Steady state (time derivatives dropped) by Newton's method from ``x0``; returns the nodal
    velocity (N + 1,) (m s-1) and, for ``evp``, the plastic rates."""
    n = layer.cells
    if x0 is None:
        ex = exact_steady(layer)
        x0 = ex[1:] if model == "rigid" else np.concatenate([ex[1:], np.diff(ex) / layer.h])
    x, _ = _newton(layer, model, np.asarray(x0, float).copy(), None, None)
    return np.concatenate([[0.0], x[:n]]), (x[n:] if model == "evp" else None)


def exact_steady(layer: Layer, samples: int = 4001) -> np.ndarray:
    """The exact steady velocity at the nodes: ``u(y) = int_0^y F^{-1}(tau(s), p(s)) ds`` with
    ``tau = rho g sin(theta) (H - y)``, the flow curve inverted by bisection and integrated by
    Simpson's rule on ``samples`` points over the depth (m s-1)."""
    th = np.radians(layer.angle_deg)
    y = np.linspace(0.0, layer.depth, samples)
    tau = layer.drive * (layer.depth - y)
    p = layer.density * layer.gravity * np.cos(th) * (layer.depth - y)
    lo, hi = np.zeros_like(y), np.full_like(y, 1.0)
    eta_min = max(layer.rheology.viscosity_min, 1e-12)
    hi = np.maximum(hi, 2 * tau / eta_min + 1.0)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        eta, _, _ = layer.rheology.viscosity(mid**2, p)
        big = eta * mid > tau
        hi = np.where(big, mid, hi)
        lo = np.where(big, lo, mid)
    rate = 0.5 * (lo + hi)
    from scipy.integrate import cumulative_simpson

    u = cumulative_simpson(rate, x=y, initial=0.0)
    return np.interp(layer.y_nodes, y, u)


def compare(layer: Layer, times: np.ndarray, progress=None) -> dict:
    """Both models on the same grid and time grid; the figures of the comparison (SI units).
    ``progress`` (a :class:`granseg.progress.Progress`) hears the rigid run as a third of the
    work and the elasto-viscoplastic one (twice the unknowns) as the rest."""
    t0 = time.perf_counter()
    rigid, evp = members(progress, [1, 2], ["rigid", "elasto-viscoplastic"])
    u_r, its_r, x_r = simulate(layer, "rigid", times, progress=rigid)
    u_e, its_e, x_e = simulate(layer, "evp", times, progress=evp)
    s_r, _ = steady(layer, "rigid", x_r)
    s_e, gp = steady(layer, "evp", x_e)
    ex = exact_steady(layer)
    n = layer.cells
    tau, _ = layer.flow_curve(np.diff(s_r) / layer.h)
    rate = np.diff(s_r) / layer.h
    eta_s = tau / np.where(rate != 0, rate, np.inf)
    flowing = rate > layer.rheology.regularisation
    eta_all, _, _ = layer.rheology.viscosity(rate**2, layer.pressure)
    stiff = float(np.max(layer.shear_modulus / eta_all))
    u_s = float(s_r[-1])
    diff = u_e - u_r
    norm_r = np.linalg.norm(u_r, axis=1)
    rel = np.linalg.norm(diff, axis=1) / np.where(norm_r > 0, norm_r, np.inf)
    absmax = np.max(np.abs(diff), axis=1) / u_s
    dt = np.diff(times)
    c_shear = np.sqrt(layer.shear_modulus / layer.density)
    return {
        "depth_m": layer.depth, "angle_deg": layer.angle_deg, "cells": n,
        "shear_modulus_Pa": layer.shear_modulus,
        "friction_coefficient": layer.rheology.mu,
        "regularisation_s-1": layer.rheology.regularisation,
        "viscosity_min_Pa_s": layer.rheology.viscosity_min,
        "steps": int(len(times) - 1), "t_end_s": float(times[-1]),
        "dt_min_s": float(dt.min()), "dt_max_s": float(dt.max()),
        "newton_iterations_rigid": its_r, "newton_iterations_evp": its_e,
        "surface_speed_m_s": u_s,
        "mean_shear_rate_s-1": float(np.mean(rate)),
        "deborah_max": float(np.max(tau[flowing]) / layer.shear_modulus),
        "deborah_mean": float(np.mean(tau[flowing]) / layer.shear_modulus),
        "relaxation_time_max_s": float(np.max(eta_s[flowing]) / layer.shear_modulus),
        "relaxation_time_min_s": float(np.min(eta_s[flowing]) / layer.shear_modulus),
        "stiffness_rate_s-1": stiff,
        "stiffness_times_dt_max": stiff * float(dt.max()),
        "shear_wave_crossing_time_s": layer.depth / c_shear,
        # velocity amplitude of the elastic waves a sudden load of tau_max excites
        "elastic_wave_velocity_amplitude_m_s": float(np.max(tau) / np.sqrt(
            layer.density * layer.shear_modulus)),
        "steady_difference_max_rel": float(np.max(np.abs(s_e - s_r)) / u_s),
        "steady_plastic_vs_total_rate_max_rel": float(np.max(np.abs(gp - rate)) / np.max(rate)),
        "steady_vs_exact_max_rel": float(np.max(np.abs(s_r - ex)) / np.max(np.abs(ex))),
        "end_of_run_vs_steady_max_rel": float(np.max(np.abs(u_r[-1] - s_r)) / u_s),
        "end_of_run_difference_max_rel": float(np.max(np.abs(u_e[-1] - u_r[-1])) / u_s),
        "transient_difference_max_rel_to_steady_speed": float(np.max(absmax)),
        "transient_difference_max_rel_to_steady_speed_at_s": float(times[np.argmax(absmax)]),
        "transient_difference_l2_rel_after_1ms": float(np.max(rel[times >= 1e-3])),
        # ||u_evp - u_rigid|| / ||u_rigid|| at the first step at or after each instant
        "difference_l2_rel_at_s": {f"{tt:g}": float(rel[np.searchsorted(times, tt)])
                                   for tt in (1e-4, 1e-3, 1e-2, 1e-1, 1.0)
                                   if tt <= times[-1]},
        "wall_time_s": time.perf_counter() - t0,
        "y_m": layer.y_nodes.tolist(),
        "u_steady_rigid_m_s": s_r.tolist(), "u_steady_evp_m_s": s_e.tolist(),
        "u_exact_m_s": ex.tolist(),
        "times_s": times.tolist(),
        "surface_speed_rigid_m_s": u_r[:, -1].tolist(),
        "surface_speed_evp_m_s": u_e[:, -1].tolist(),
        "difference_max_rel_to_steady_speed": absmax.tolist(),
    }
