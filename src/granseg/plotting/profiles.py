"""Profiles extracted from concentration files: the drum centre line and the grid study.

The drum centre line is the vertical through the drum axis (x = 0) from the free surface down to
the wall, as in the paper's Figs. 6 and 7. Its coordinate is the signed depth over the drum
radius, delta/R0 = (y - y_s)/R0, 0 at the free surface y_s and -1 at the wall. c_s on the line is
linearly interpolated in x between the two cell columns around x = 0; the free surface is the top
face of the highest material cell of the centre column.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import ContractError

#: Columns of a reference centre-line file.
REFERENCE_COLUMNS = ("delta_over_R0", "c_small")


def open_concentration(path: str | Path) -> xr.Dataset:
    """Open a concentration file (loaded into memory, file closed)."""
    path = Path(path)
    if not path.is_file():
        raise ContractError(f"file not found: {path}")
    with xr.open_dataset(path, decode_times=False, engine="netcdf4") as ds:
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


def centre_line(ds: xr.Dataset, radius: float, time: float | None = None):
    """c_s along the drum centre line.

    Parameters
    ----------
    ds : xarray.Dataset
        Concentration dataset (``concentration_small`` on ``x``, ``y`` in m).
    radius : float
        Drum radius R0, m.
    time : float, optional
        Time, s (nearest stored instant); default the last (steady) one.

    Returns
    -------
    delta_over_R0 : ndarray
        Signed depth over R0 of the material cell centres, from near 0 down to near -1.
    c : ndarray
        c_s at those depths.
    t : float
        The time used, s.
    """
    t, c = field_at(ds, time)
    x = np.asarray(ds["x"].values, float)
    y = np.asarray(ds["y"].values, float)
    j = int(np.clip(np.searchsorted(x, 0.0), 1, x.size - 1))
    w = (0.0 - x[j - 1]) / (x[j] - x[j - 1])
    line = (1 - w) * c[:, j - 1] + w * c[:, j]
    inside = np.isfinite(line)
    if not inside.any():
        raise ContractError("no material on the drum centre line x = 0")
    dy = float(y[1] - y[0])
    surface = y[inside].max() + dy / 2
    order = np.argsort(y[inside])[::-1]  # from the surface downwards
    return ((y[inside][order] - surface) / radius, line[inside][order], t)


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
