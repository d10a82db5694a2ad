"""Measures of a solved drum flow: the surface frame, the flowing-layer depth, the surface
velocity profile, the lens-model comparison of Fig. 4 and the run summary."""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from .. import export
from .solve import DrumSolution, _surface_kinematics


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
