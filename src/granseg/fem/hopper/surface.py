"""The free surface of a discharging hopper: its kinematic update z = h(r, t), its contact with
the wall and its approach to the orifice plane."""

from __future__ import annotations

import numpy as np

from ...errors import ConvergenceError
from ..hopper_mesh import (
    cut_at_outlet,
    surface_is_cut,
)
from .config import HopperConfig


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
