"""Profiles extracted from concentration files: the drum centre line and the grid study.

The drum centre line (the paper's Figs. 5 dashed line, 6 and 7) starts at the free surface above
the drum axis and runs normal to the free surface through the axis down to the wall. Its
coordinate is the signed depth over the drum radius, delta/R0, 0 at the free surface and about -1
at the wall. The free surface is estimated from the material cells: per column, the top face of
the highest material cell; a least-squares line through the central half of the surface
(|x| < R0/2) gives its slope angle theta (0 for the analytic thin-layer field, whose x axis runs
along the surface; the dynamic angle of repose for a lab-frame FEM field). c_s is bilinearly
interpolated at points a cell height apart along the line; points whose interpolation touches a
cell without material are dropped.

"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import xarray as xr

from .. import io
from ..errors import ContractError

#: Columns of a reference centre-line file.
REFERENCE_COLUMNS = ("delta_over_R0", "c_small")


def open_concentration(path: str | Path) -> xr.Dataset:
    """Open a concentration file (loaded into memory, file closed)."""
    path = Path(path)
    with io.open_dataset(path) as ds:
        if "concentration_small" not in ds.variables:
            raise ContractError(f"{path}: missing variable 'concentration_small'")
        return ds.load()


def field_at(ds: xr.Dataset, time: float | None = None) -> tuple[float, np.ndarray]:
    """``(t, c)``: c_s shaped ``(ny, nx)`` at the stored time nearest ``time`` (last if None)."""
    c = ds["concentration_small"]
    if "time" not in c.dims:
        return (float("nan"), np.asarray(c.transpose("y", "x").values, float))
    times = np.asarray(ds["time"].values, float)
    i = times.size - 1 if time is None else int(np.argmin(np.abs(times - time)))
    return (float(times[i]), np.asarray(c.isel(time=i).transpose("y", "x").values, float))


def _surface_points(c, x, y, radius):
    """Columns of the central half and the top face of their highest material cell, m."""
    dy = float(y[1] - y[0])
    material = np.isfinite(c)
    cols = np.flatnonzero(material.any(axis=0) & (np.abs(x) < radius / 2))
    if cols.size < 2:
        raise ContractError("no material in the central half of the drum")
    top = np.array([y[np.flatnonzero(material[:, j]).max()] for j in cols]) + dy / 2
    return x[cols], top


def surface_angle(ds: xr.Dataset, radius: float, time: float | None = None) -> float:
    """Slope angle (rad) of the free surface, from the material cells (see module docstring)."""
    _, c = field_at(ds, time)
    xs, top = _surface_points(c, np.asarray(ds["x"].values, float),
                              np.asarray(ds["y"].values, float), radius)
    return float(np.arctan(np.polyfit(xs, top, 1)[0]))


def centre_line(ds: xr.Dataset, radius: float, time: float | None = None,
                angle: float | None = None):
    """c_s along the drum centre line.

    Parameters
    ----------
    ds : xarray.Dataset
        Concentration dataset (``concentration_small`` on ``x``, ``y`` in m, drum axis at the
        origin).
    radius : float
        Drum radius R0, m.
    time : float, optional
        Time, s (nearest stored instant); default the last (steady) one.
    angle : float, optional
        Slope angle of the free surface, rad; default estimated by :func:`surface_angle`.

    Returns
    -------
    delta_over_R0 : ndarray
        Signed depth below the free surface over R0, from near 0 down to near -1.
    c : ndarray
        c_s at those depths.
    t : float
        The time used, s.
    """
    t, c = field_at(ds, time)
    x = np.asarray(ds["x"].values, float)
    y = np.asarray(ds["y"].values, float)
    normal, s_surf = _line_geometry(ds, radius, time, angle)
    h = float(y[1] - y[0])
    s = s_surf + (np.arange(int(np.ceil((radius - s_surf) / h))) + 0.5) * h
    s = s[s < radius]
    values = _bilinear(c, x, y, s * normal[0], s * normal[1])
    keep = np.isfinite(values)
    if not keep.any():
        raise ContractError("no material on the drum centre line")
    return ((s_surf - s[keep]) / radius, values[keep], t)


def _line_geometry(ds, radius, time, angle):
    """Unit normal into the bed and the signed distance of the surface from the axis along it."""
    _, c = field_at(ds, time)
    x = np.asarray(ds["x"].values, float)
    y = np.asarray(ds["y"].values, float)
    theta = surface_angle(ds, radius, time) if angle is None else float(angle)
    xs, top = _surface_points(c, x, y, radius)
    y0 = float(np.mean(top - np.tan(theta) * xs))  # surface line y = y0 + x tan(theta)
    normal = np.array([np.sin(theta), -np.cos(theta)])
    return normal, -y0 * np.cos(theta)  # the surface meets the normal through the axis there


def centre_line_path(ds: xr.Dataset, radius: float, time: float | None = None,
                     angle: float | None = None) -> np.ndarray:
    """End points ``[[x, y] at the surface, [x, y] at the wall]`` of the centre line, m."""
    normal, s_surf = _line_geometry(ds, radius, time, angle)
    return np.array([s_surf * normal, radius * normal])


def _bilinear(c, x, y, px, py):
    """Bilinear interpolation of the cell-centre field ``c`` at points; NaN next to no material.

    Fractional indices within 1e-9 of an integer are snapped to it, so a point on a row or
    column of centres uses that row or column only (its empty neighbour gets weight 0).
    """
    def index(p, axis):
        f = (p - axis[0]) / (axis[1] - axis[0])
        r = np.round(f)
        return np.where(np.abs(f - r) < 1e-9, r, f)

    fi, fj = index(px, x), index(py, y)
    i = np.clip(np.floor(fi).astype(int), 0, x.size - 2)
    j = np.clip(np.floor(fj).astype(int), 0, y.size - 2)
    wx, wy = fi - i, fj - j
    out = np.zeros(px.shape)
    for dj, di, w in ((0, 0, (1 - wx) * (1 - wy)), (0, 1, wx * (1 - wy)),
                      (1, 0, (1 - wx) * wy), (1, 1, wx * wy)):
        out += np.where(w > 0, w * c[j + dj, i + di], 0.0)
    outside = (fi < 0) | (fi > x.size - 1) | (fj < 0) | (fj > y.size - 1)
    out[outside] = np.nan
    return out


def read_reference(path: str | Path) -> tuple[np.ndarray, np.ndarray, str]:
    """Read a reference centre-line CSV with a provenance header.

    The file starts with ``#`` comment lines, one of which is ``# source: ...`` naming where the
    numbers come from; then a header row ``delta_over_R0,c_small`` and data rows.

    Returns
    -------
    delta_over_R0, c_small : ndarray
    source : str
        The provenance line.
    """
    path = Path(path)
    lines = path.read_text().splitlines()
    comments = [ln.lstrip("#").strip() for ln in lines if ln.startswith("#")]
    source = next((c.split(":", 1)[1].strip() for c in comments
                   if c.lower().startswith("source:")), "")
    if not source:
        raise ContractError(f"{path}: reference data need a '# source: ...' provenance line")
    rows = list(csv.DictReader(ln for ln in lines if ln.strip() and not ln.startswith("#")))
    missing = [c for c in REFERENCE_COLUMNS if not rows or c not in rows[0]]
    if missing:
        raise ContractError(f"{path}: missing column {missing[0]!r}")
    a = np.array([[float(r[c]) for c in REFERENCE_COLUMNS] for r in rows])
    return a[:, 0], a[:, 1], source


def run_summary(ds: xr.Dataset, radius: float) -> dict:
    """Key numbers of one drum run from its concentration dataset (last time as steady).

    Returns
    -------
    dict
        ``t_s`` (last time), ``c_max`` and ``delta_over_R0_at_max`` (centre-line maximum of c_s
        and its depth), ``c_surface`` and ``c_wall`` (centre-line c_s at the first and last
        material cell), ``fines_relative_change`` (relative change of the fines amount over the
        run, as recorded by the solver), ``wall_time_s`` (solver wall time, as recorded).
    """
    z, c, t = centre_line(ds, radius)
    i = int(np.argmax(c))
    return {
        "t_s": t, "c_max": float(c[i]), "delta_over_R0_at_max": float(z[i]),
        "c_surface": float(c[0]), "c_wall": float(c[-1]),
        "fines_relative_change": float(ds.attrs.get("fines_relative_change", np.nan)),
        "wall_time_s": float(ds.attrs.get("wall_time_s", np.nan)),
    }


def grid_dependence(datasets, grid_factors, radius: float) -> list[dict]:
    """Compare the steady centre-line profile across ADS grids, against the finest grid.

    Each coarser profile is linearly interpolated in delta/R0 onto the finest grid's points
    (within its own range), as the paper's Sec. 4.1 mesh study averages the error over the
    computed points.

    Parameters
    ----------
    datasets : sequence of xarray.Dataset
        Concentration datasets of the same case on different grids.
    grid_factors : sequence of float
        Grid factor of each dataset (only for the table).
    radius : float
        Drum radius R0, m.

    Returns
    -------
    list of dict
        One row per grid, coarsest first: ``grid_factor``, ``nx``, ``ny``, ``points``
        (centre-line points compared), ``mean_abs_diff``, ``max_abs_diff`` and
        ``mean_rel_diff_percent`` = 100 sum|c - c_fine| / sum|c_fine| (relative L1 difference;
        c_s may vanish pointwise).
    """
    profiles = [centre_line(ds, radius) for ds in datasets]
    sizes = [ds.sizes["x"] * ds.sizes["y"] for ds in datasets]
    fine = int(np.argmax(sizes))
    zf, cf, _ = profiles[fine]
    rows = []
    for k, (ds, f) in enumerate(zip(datasets, grid_factors, strict=True)):
        z, c, _ = profiles[k]
        zs, cs = z[::-1], c[::-1]  # increasing for np.interp
        keep = (zf >= zs[0]) & (zf <= zs[-1])
        ci = np.interp(zf[keep], zs, cs)
        diff = np.abs(ci - cf[keep])
        rows.append({
            "grid_factor": float(f), "nx": int(ds.sizes["x"]), "ny": int(ds.sizes["y"]),
            "points": int(keep.sum()),
            "mean_abs_diff": float(diff.mean()),
            "mean_rel_diff_percent": float(100 * diff.sum() / np.abs(cf[keep]).sum()),
            "max_abs_diff": float(diff.max()),
        })
    return sorted(rows, key=lambda r: r["grid_factor"])
