"""Hopper flow fields as the ADS runs read them: loaded, labelled with a balance, refined or
coarsened.

Geometry: ``axisymmetric`` (default) keeps the r-weighted balance of the export (cell volume
``2 pi r dr dz``); ``planar`` re-labels the same r-z field as a planar 2-D section (the paper's
treatment), so a cell's weight no longer grows with ``r``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import io
from ..errors import ParameterError

GEOMETRIES = ("axisymmetric", "planar")


def open_flow(flow) -> xr.Dataset:
    """The flow file ``flow`` (path or dataset) loaded into memory, ``time`` in seconds."""
    if isinstance(flow, xr.Dataset):
        return flow
    with io.open_dataset(flow) as ds:
        return ds.load()


def section_flow(flow, geometry: str = "axisymmetric") -> xr.Dataset:
    """The hopper flow dataset with ``geometry`` set: ``axisymmetric`` (as exported) or
    ``planar`` (the same r-z field read as a planar 2-D section, the paper's treatment)."""
    if geometry not in GEOMETRIES:
        raise ParameterError(f"geometry must be one of {GEOMETRIES}, got {geometry!r}")
    ds = open_flow(flow).copy()
    ds.attrs["geometry"] = geometry
    return ds


def _whole_factor(factor, what: str) -> int:
    """``factor`` as an int, or a ParameterError naming the ``what`` factor unless it is a whole
    number >= 1."""
    if int(factor) != factor or factor < 1:
        raise ParameterError(f"{what} factor must be a positive integer, got {factor!r}")
    return int(factor)


def refine_flow(flow, factor: int) -> xr.Dataset:
    """The flow on a grid ``factor`` times finer in x and y (integer >= 1), for a reference run.

    Velocities and material fraction are interpolated linearly (constant beyond the outermost
    centres); a fine cell is an outlet cell when its parent coarse cell is.
    """
    factor = _whole_factor(factor, "refinement")
    ds = open_flow(flow)
    if factor == 1:
        return ds

    def fine(c):
        h = float(c[1] - c[0])
        return c[0] - h / 2 + h / factor * (np.arange(c.size * factor) + 0.5)

    x, y = ds.x.values, ds.y.values
    xf, yf = fine(x), fine(y)
    xi, yi = np.clip(xf, x[0], x[-1]), np.clip(yf, y[0], y[-1])
    out = ds[["velocity_x", "velocity_y", "material_fraction"]].interp(
        x=xr.DataArray(xi, dims="x"), y=xr.DataArray(yi, dims="y"))
    time = ds.time.values if "time" in ds.dims else None
    outlet = None
    if "outlet" in ds:
        outlet = np.repeat(np.repeat(ds.outlet.values, factor, axis=0), factor, axis=1)
    keep = {k: v for k, v in ds.attrs.items()
            if k not in ("Conventions", "title", "source", "history", "references")}
    keep.pop("geometry", None)
    keep.pop("periodic", None)
    return io.flow_dataset(
        xf, yf, out.velocity_x.values, out.velocity_y.values,
        np.clip(out.material_fraction.values, 0.0, 1.0), time=time, outlet=outlet,
        geometry=ds.attrs.get("geometry", "axisymmetric"),
        title=f"{ds.attrs.get('title', 'flow')} refined {factor}x", what="refined flow field",
        **{**keep, "refinement_factor": factor},
    )


def coarsen_flow(flow, factor: int) -> xr.Dataset:
    """The flow on a grid ``factor`` times coarser in x and y (integer >= 1), for cheap
    ensemble and coverage runs.

    A coarse cell is a block of ``factor x factor`` cells (the grid is padded with empty cells
    at its upper x and y ends to a whole number of blocks): its material fraction is the block
    mean, its velocity the material-weighted block mean (plain mean in an empty block), and it
    is an outlet cell when any of its cells is.
    """
    factor = _whole_factor(factor, "coarsening")
    ds = open_flow(flow)
    if factor == 1:
        return ds
    x, y = ds.x.values, ds.y.values
    nx, ny = -(-x.size // factor), -(-y.size // factor)

    def blocks(a):
        pad = [(0, 0)] * (a.ndim - 2) + [(0, ny * factor - y.size), (0, nx * factor - x.size)]
        a = np.pad(a, pad)
        return a.reshape(*a.shape[:-2], ny, factor, nx, factor)

    phi = blocks(ds.material_fraction.values)
    wsum = phi.sum(axis=(-3, -1))
    mat = wsum / factor**2

    def velocity(name):
        v = blocks(ds[name].values)
        weighted = np.divide((v * phi).sum(axis=(-3, -1)), wsum, out=v.mean(axis=(-3, -1)),
                             where=wsum > 0)
        return weighted

    hx, hy = float(x[1] - x[0]), float(y[1] - y[0])
    xc = x[0] - hx / 2 + factor * hx * (np.arange(nx) + 0.5)
    yc = y[0] - hy / 2 + factor * hy * (np.arange(ny) + 0.5)
    outlet = None
    if "outlet" in ds:
        outlet = blocks(ds.outlet.values.astype(float)).max(axis=(-3, -1)) > 0
    keep = {k: v for k, v in ds.attrs.items()
            if k not in ("Conventions", "title", "source", "history", "references")}
    keep.pop("geometry", None)
    keep.pop("periodic", None)
    return io.flow_dataset(
        xc, yc, velocity("velocity_x"), velocity("velocity_y"), np.clip(mat, 0.0, 1.0),
        time=ds.time.values if "time" in ds.dims else None, outlet=outlet,
        geometry=ds.attrs.get("geometry", "axisymmetric"),
        title=f"{ds.attrs.get('title', 'flow')} coarsened {factor}x", what="coarsened flow field",
        **{**keep, "coarsening_factor": factor},
    )
