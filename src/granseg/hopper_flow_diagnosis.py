"""Diagnosis of a transient hopper flow field: does the free surface avalanche? (issue 13, item 1)

The paper's mechanism for "large particles leave first" in mass flow is a crater whose coarse
grains roll down the free surface to the axis. On the exported FEM field (the contract NetCDF,
r = x >= 0, z = y upward, axisymmetric) this module measures, at every flow sample:

- the free surface ``h(r)``: the top face of each column's highest cell with
  ``material_fraction >= 0.5``, plus the material fraction of the cell above it (m);
- the crater depth ``h(r_w) - h(0)`` (``r_w`` the outermost material column) and the surface
  slope ``atan(dh/dr)`` of a straight fit over the middle of the surface (``fit`` shares of
  ``r_w``), against the model's angle of repose ``atan(sin phi)`` (Drucker-Prager matched to
  Mohr-Coulomb in plane strain: the steepest stable slope of a cohesionless surface layer);
- the velocity along the surface, down the slope, in the top ``band_cells`` cells of each fitted
  column, against the surface's own descent rate ``-d<h>/dt`` (``<h>`` its mean over the fitted
  columns): a surface that only descends with the bulk has a ratio of about
  ``tan(slope)``; an avalanche layer moves along the surface much faster than it descends;
- the depth (cells) at which that along-surface speed drops to half of its top-cell value;
- the two shear-rate components ``dv_r/dz`` and ``dv_z/dr`` (mean magnitudes, 1/s;
  differences between material cells, one-sided at the material's edges) in the surface band,
  the wall layer (material cells next to an empty cell on their outer side, below the surface
  band) and the orifice region (material cells within one outlet diameter of the outlet).

``M / M_total`` of a sample is ``1 - V(t) / V(0)``, ``V`` the r-weighted material volume.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from granseg import io as gio
from granseg.errors import ContractError, ParameterError

COLUMNS = ("scene", "time_s", "m_discharged", "crater_depth_m", "surface_slope_deg",
           "repose_angle_deg", "surface_speed_along_m_s", "surface_descent_m_s",
           "along_to_descent", "half_speed_depth_cells", "dvr_dz_surface", "dvz_dr_surface",
           "dvr_dz_wall", "dvz_dr_wall", "dvr_dz_orifice", "dvz_dr_orifice")


def repose_angle(friction_angle_deg: float) -> float:
    """The model's angle of repose ``atan(sin phi)`` (deg) of a friction angle ``phi`` (deg)."""
    return float(np.degrees(np.arctan(np.sin(np.radians(friction_angle_deg)))))


def surface_height(phi: np.ndarray, y: np.ndarray, threshold: float = 0.5) -> np.ndarray:
    """Free-surface height ``h`` (m) of every column of ``phi`` (ny, nx) (NaN: no material)."""
    dy = float(y[1] - y[0])
    full = phi >= threshold
    has = full.any(axis=0)
    top = full.shape[0] - 1 - np.argmax(full[::-1], axis=0)
    h = y[top] + dy / 2
    above = np.where(top + 1 < full.shape[0], phi[np.minimum(top + 1, full.shape[0] - 1),
                                                   np.arange(full.shape[1])], 0.0)
    h = h + np.clip(np.where(top + 1 < full.shape[0], above, 0.0), 0.0, threshold) * dy
    return np.where(has, h, np.nan)


def _gradients(v: np.ndarray, mat: np.ndarray, d: float, axis: int) -> np.ndarray:
    """Difference of ``v`` along ``axis`` between material cells: central where both
    neighbours are material, one-sided where only one is (wall and surface cells), else NaN."""
    vm = np.moveaxis(np.where(mat, v, np.nan), axis, 0)
    m = np.moveaxis(mat, axis, 0)
    fwd = np.full(vm.shape, np.nan)
    bwd = np.full(vm.shape, np.nan)
    fwd[:-1] = (vm[1:] - vm[:-1]) / d
    bwd[1:] = (vm[1:] - vm[:-1]) / d
    g = np.where(np.isfinite(fwd) & np.isfinite(bwd), 0.5 * (fwd + bwd),
                 np.where(np.isfinite(fwd), fwd, bwd))
    return np.moveaxis(np.where(m, g, np.nan), 0, axis)


def _mean_abs(a: np.ndarray, sel: np.ndarray) -> float:
    v = np.abs(a[sel])
    v = v[np.isfinite(v)]
    return float(v.mean()) if v.size else float("nan")


def diagnose(flow: xr.Dataset, *, friction_angle: float, outlet_diameter: float,
             scene: str = "", band_cells: int = 3, fit=(0.15, 0.85),
             threshold: float = 0.5, max_depth_cells: int = 15) -> list[dict]:
    """One row of :data:`COLUMNS` per flow sample (the first, the settled fill, has no descent
    rate). ``flow`` is a transient contract dataset with ``time`` in seconds
    (:func:`granseg.hopper_ads.open_flow`)."""
    if band_cells < 1 or not 0 <= fit[0] < fit[1] <= 1:
        raise ParameterError(f"band_cells >= 1 and 0 <= fit[0] < fit[1] <= 1, got "
                             f"{band_cells!r}, {fit!r}")
    if "time" not in flow.dims or flow.sizes["time"] < 2:
        raise ContractError("the flow diagnosis needs a transient flow (>= 2 samples)")
    x, y = flow.x.values, flow.y.values
    dx, dy = float(x[1] - x[0]), float(y[1] - y[0])
    t = np.asarray(flow.time.values, float)
    phi = flow["material_fraction"].values
    vr, vz = flow["velocity_x"].values, flow["velocity_y"].values
    r_w = np.abs(x)[None, :] * np.ones((y.size, 1))
    V = (np.clip(phi, 0, 1) * r_w[None]).sum(axis=(1, 2))
    outlet = flow["outlet"].values.astype(bool) if "outlet" in flow else np.zeros(phi.shape[1:],
                                                                                     bool)
    if outlet.any():
        oy, ox = np.nonzero(outlet)
        yy, xx = np.meshgrid(y, x, indexing="ij")
        dist = np.min(np.hypot(yy[..., None] - y[oy], xx[..., None] - x[ox]), axis=-1)
        orifice = dist <= outlet_diameter
    else:
        orifice = np.zeros(phi.shape[1:], bool)
    theta_r = repose_angle(friction_angle)
    heights = [surface_height(phi[k], y, threshold) for k in range(t.size)]
    rows = []
    for k in range(t.size):
        mat = phi[k] >= threshold
        h = heights[k]
        cols = np.nonzero(np.isfinite(h))[0]
        if cols.size < 3:
            break
        rw = x[cols[-1]]
        fitc = cols[(x[cols] >= fit[0] * rw) & (x[cols] <= fit[1] * rw)]
        slope = np.polyfit(x[fitc], h[fitc], 1)[0] if fitc.size >= 2 else np.nan
        crater = float(h[cols[-1]] - h[cols[0]])
        # unit vector along the surface, down the fitted slope (toward the axis in a crater)
        s = float(slope) if np.isfinite(slope) else 0.0
        tr, tz = -1.0 / np.hypot(1, s), -s / np.hypot(1, s)
        if s < 0:  # a heap: down the slope is outward
            tr, tz = -tr, -tz
        along = vr[k] * tr + vz[k] * tz
        top = np.array([np.searchsorted(y, h[j] - 1e-12) - 1 for j in range(x.size)
                        if np.isfinite(h[j])])
        prof = np.full(max_depth_cells, np.nan)
        for d in range(max_depth_cells):
            vals = [along[top[np.searchsorted(cols, j)] - d, j] for j in fitc
                    if top[np.searchsorted(cols, j)] - d >= 0
                    and mat[top[np.searchsorted(cols, j)] - d, j]]
            prof[d] = np.mean(vals) if vals else np.nan
        u_top = float(np.nanmean(prof[:band_cells]))
        half = np.nonzero(prof < 0.5 * prof[0])[0] if np.isfinite(prof[0]) and prof[0] > 0 \
            else np.array([])
        descent = np.nan
        if k > 0:
            common = fitc[np.isfinite(heights[k - 1][fitc])]
            if common.size:
                descent = float(-(np.mean(h[common]) - np.mean(heights[k - 1][common]))
                                / (t[k] - t[k - 1]))
        band = np.zeros_like(mat)
        for j, i in zip(cols, top, strict=True):
            band[max(i - band_cells + 1, 0):i + 1, j] = True
        band &= mat
        outer = np.zeros_like(mat)
        outer[:, :-1] = ~mat[:, 1:]
        outer[:, -1] = True
        wall = mat & outer & ~band & ~orifice
        wall |= mat & np.roll(wall, 1, axis=1) & ~band & ~orifice  # two cells thick
        dvr_dz = _gradients(vr[k], mat, dy, 0)
        dvz_dr = _gradients(vz[k], mat, dx, 1)
        rows.append({
            "scene": scene, "time_s": float(t[k]), "m_discharged": float(1 - V[k] / V[0]),
            "crater_depth_m": crater,
            "surface_slope_deg": float(np.degrees(np.arctan(slope))),
            "repose_angle_deg": theta_r, "surface_speed_along_m_s": u_top,
            "surface_descent_m_s": descent,
            "along_to_descent": (u_top / descent if np.isfinite(descent) and descent > 0
                                 else float("nan")),
            "half_speed_depth_cells": float(half[0]) if half.size else float("nan"),
            "dvr_dz_surface": _mean_abs(dvr_dz, band), "dvz_dr_surface": _mean_abs(dvz_dr, band),
            "dvr_dz_wall": _mean_abs(dvr_dz, wall), "dvz_dr_wall": _mean_abs(dvz_dr, wall),
            "dvr_dz_orifice": _mean_abs(dvr_dz, mat & orifice),
            "dvz_dr_orifice": _mean_abs(dvz_dr, mat & orifice),
        })
    return rows


def summary(rows: list[dict]) -> dict:
    """Whole-discharge figures of one hopper's rows: the largest surface slope, the first
    ``M / M_total`` at which the slope reaches the angle of repose (NaN: never), the median
    along-to-descent ratio and the median shear components per region."""
    m = np.array([r["m_discharged"] for r in rows])
    sl = np.array([r["surface_slope_deg"] for r in rows])
    rep = rows[0]["repose_angle_deg"]
    hit = np.nonzero(sl >= rep)[0]
    out = {"max_surface_slope_deg": float(np.nanmax(sl)), "repose_angle_deg": rep,
           "m_slope_reaches_repose": float(m[hit[0]]) if hit.size else float("nan"),
           "median_along_to_descent": float(np.nanmedian([r["along_to_descent"]
                                                          for r in rows])),
           "median_half_speed_depth_cells": float(np.nanmedian(
               [r["half_speed_depth_cells"] for r in rows])) if any(
               np.isfinite(r["half_speed_depth_cells"]) for r in rows) else float("nan")}
    for reg in ("surface", "wall", "orifice"):
        for c in ("dvr_dz", "dvz_dr"):
            out[f"median_{c}_{reg}"] = float(np.nanmedian([r[f"{c}_{reg}"] for r in rows]))
    return out


def write_table(rows, path):
    """The per-sample diagnosis rows of every hopper as CSV, atomically."""
    return gio.write_csv(rows, path, columns=list(COLUMNS))
