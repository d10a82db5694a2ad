"""File contract between flow and ADS: reading, validating and writing NetCDF-4 (CF-1.11).

The contract (``shared/contracts/flow-field.md`` in the project's documents, summarised in the
README) fixes a regular grid of cell centres ``x``, ``y`` (m), optional ``time`` (s of model time;
written as CF ``seconds since 0001-01-01 00:00:00``, a placeholder reference, and read as
``s``, ``seconds since 0`` or that; :func:`open_dataset` keeps it in float seconds), bulk velocity
``velocity_x``, ``velocity_y`` (m s-1), ``material_fraction`` (0..1) and an optional ``outlet``
mask.
Global attributes ``geometry`` (planar | axisymmetric), ``gravity = "-y"`` and optional
``periodic = "x"``.

Every writer here is atomic: data go to a temporary file in the target directory that is renamed
over the target only once complete, so an interrupted run never leaves a file that looks finished.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import metadata
from .errors import ContractError

if TYPE_CHECKING:  # imported where used: a run that only reads and writes arrays needs no xarray
    import xarray as xr

GEOMETRIES = ("planar", "axisymmetric")
_LENGTH_UNITS = {"m", "meter", "meters", "metre", "metres"}
_VELOCITY_UNITS = {"m s-1", "m/s", "m s^-1", "m.s-1", "m s**-1"}
#: Model time in seconds: ``s``, ``seconds since 0`` (earlier files) or ``seconds since
#: 0001-01-01 00:00:00`` (:data:`granseg.metadata.TIME_UNITS`, what granseg writes).
_TIME_UNITS = re.compile(
    r"^\s*(s|sec|second|seconds)(\s+since\s+(0+(\.0*)?"
    r"|0*1-0?1-0?1([ T]0?0:00(:00(\.0*)?)?)?(\s*(Z|UTC|[+-]0?0(:?00)?))?))?\s*$"
)
#: Relative tolerance for "uniformly spaced" coordinates.
UNIFORM_RTOL = 1e-6


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success.

    On any exception the temporary file is removed and ``path`` is left untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def write_netcdf(ds: xr.Dataset, path: str | Path, *, compress: bool = False) -> Path:
    """Write ``ds`` to NetCDF-4 atomically; float64 data keep full precision."""
    encoding = {}
    for name, var in ds.data_vars.items():
        enc = {"zlib": True, "complevel": 1} if compress else {}
        if np.issubdtype(var.dtype, np.floating):
            enc["_FillValue"] = np.nan
        encoding[name] = enc
    for name in ds.coords:
        encoding[name] = {"_FillValue": None}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, format="NETCDF4", engine="netcdf4", encoding=encoding)
    return Path(path)


def write_variables(variables: dict, attrs: dict, path: str | Path) -> Path:
    """Write ``variables`` (``name: (dims, values, attrs)``, coordinates being the variables
    named after their one dimension) and global ``attrs`` to NetCDF-4 atomically with netCDF4
    itself, as :func:`write_netcdf` writes :func:`dataset` of them: float data variables with
    ``_FillValue`` NaN, coordinates without one, contiguous and uncompressed."""
    import netCDF4

    with atomic_path(path) as tmp, netCDF4.Dataset(tmp, "w", format="NETCDF4") as nc:
        for dims, values, _ in variables.values():
            for d, n in zip(dims, np.shape(values), strict=True):
                if d not in nc.dimensions:
                    nc.createDimension(d, n)
        for name, (dims, values, vattrs) in variables.items():
            values = np.asarray(values)
            float_data = tuple(dims) != (name,) and np.issubdtype(values.dtype, np.floating)
            v = nc.createVariable(name, values.dtype, dims, contiguous=True,
                                  fill_value=np.nan if float_data else None)
            v.setncatts(vattrs)
            v[:] = values
        nc.setncatts(attrs)
    return Path(path)


def dataset(variables: dict, attrs: dict) -> xr.Dataset:
    """The xarray dataset of ``variables`` and ``attrs`` (as :func:`write_variables` takes)."""
    import xarray as xr

    coords = {k: v for k, v in variables.items() if tuple(v[0]) == (k,)}
    data = {k: v for k, v in variables.items() if k not in coords}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def write_text(text: str, path: str | Path) -> Path:
    """Write a text file (CSV, JSON, YAML) atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def strict_json(obj):
    """``obj`` made writable as strict JSON: numpy scalars and arrays as Python numbers and
    lists, tuples as lists, NaN as ``None`` (JSON ``null``: no value), and +-inf as the strings
    ``"inf"`` / ``"-inf"`` (a bound that does not exist, e.g. no viscosity cap)."""
    if isinstance(obj, dict):
        return {str(k): strict_json(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [strict_json(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return strict_json(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None if np.isnan(obj) else ("inf" if obj > 0 else "-inf")
    if obj is None or isinstance(obj, bool | int | float | str):
        return obj
    return str(obj)


def write_json(obj, path: str | Path, indent: int | None = 2) -> Path:
    """Write ``obj`` as strict JSON (:func:`strict_json`) atomically."""
    return write_text(json.dumps(strict_json(obj), indent=indent, allow_nan=False) + "\n", path)


def write_csv(rows, path: str | Path, columns=None) -> Path:
    """Write a list of dicts as CSV atomically; ``columns`` orders (and selects) the fields."""
    import csv
    import io as _io

    rows = list(rows)
    columns = list(columns) if columns is not None else list(rows[0]) if rows else []
    buf = _io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return write_text(buf.getvalue(), path)


def global_attrs(title: str, what: str, **extra) -> dict:
    """CF global attributes for a file granseg writes, plus run parameters in ``extra``.

    No wall-clock timestamp is recorded, so reruns give byte-comparable data.
    """
    out = {
        "Conventions": metadata.CONVENTIONS,
        "title": title,
        "source": metadata.source(what),
        "history": f"created by {metadata.source(what)}",
        "references": metadata.REFERENCES,
    }
    for key, value in extra.items():
        if isinstance(value, bool):
            value = int(value)
        elif value is None:
            value = "none"
        elif isinstance(value, (list, tuple)):
            value = np.asarray(value)
        out[key] = value
    return out


# --------------------------------------------------------------------------------------------
# Flow-field files
# --------------------------------------------------------------------------------------------


@dataclass
class FlowField:
    """A validated flow field on a regular grid of cell centres.

    Arrays are float64, shaped ``(nt, ny, nx)`` (``nt == 1`` for a steady field); velocities are
    zero (not NaN) outside the material.
    """

    x: np.ndarray
    y: np.ndarray
    time: np.ndarray
    velocity_x: np.ndarray
    velocity_y: np.ndarray
    material_fraction: np.ndarray
    geometry: str = "planar"
    periodic_x: bool = False
    outlet: np.ndarray | None = None
    attrs: dict = field(default_factory=dict)
    path: str | None = None
    checksum: str | None = None

    @property
    def dx(self) -> float:
        return float(self.x[1] - self.x[0])

    @property
    def dy(self) -> float:
        return float(self.y[1] - self.y[0])

    @property
    def steady(self) -> bool:
        return self.time.size == 1

    @property
    def shape(self) -> tuple[int, int]:
        return (self.y.size, self.x.size)

    def to_dataset(self, title: str = "granseg flow field", what: str = "flow field") -> xr.Dataset:
        """The CF dataset of this field, ready for :func:`write_netcdf`."""
        return flow_dataset(
            self.x, self.y, self.velocity_x, self.velocity_y, self.material_fraction,
            time=None if self.steady else self.time,
            outlet=self.outlet, geometry=self.geometry, periodic_x=self.periodic_x,
            title=title, what=what,
            **{k: v for k, v in self.attrs.items() if k not in _RESERVED},
        )


_RESERVED = {"Conventions", "title", "source", "history", "references", "geometry", "gravity",
             "periodic"}


def flow_dataset(
    x, y, velocity_x, velocity_y, material_fraction, *, time=None, outlet=None,
    geometry: str = "planar", periodic_x: bool = False, title: str = "granseg flow field",
    what: str = "flow field", **extra,
) -> xr.Dataset:
    """Build a contract flow-field dataset from arrays shaped ``(ny, nx)`` or ``(nt, ny, nx)``.

    ``extra`` keyword arguments become global attributes (run parameters, provenance).
    """
    if geometry not in GEOMETRIES:
        raise ContractError(f"geometry must be one of {GEOMETRIES}, got {geometry!r}")
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    coords = {"x": ("x", x, metadata.attrs("x")), "y": ("y", y, metadata.attrs("y"))}
    arrays = {
        "velocity_x": np.asarray(velocity_x, float),
        "velocity_y": np.asarray(velocity_y, float),
        "material_fraction": np.asarray(material_fraction, float),
    }
    if time is not None:
        time = np.atleast_1d(np.asarray(time, float))
        coords["time"] = ("time", time, metadata.attrs("time"))
        dims = ("time", "y", "x")
        arrays = {k: v.reshape((time.size, y.size, x.size)) for k, v in arrays.items()}
    else:
        dims = ("y", "x")
        arrays = {k: v.reshape((y.size, x.size)) for k, v in arrays.items()}
    data_vars = {k: (dims, v, metadata.attrs(k)) for k, v in arrays.items()}
    if outlet is not None:
        data_vars["outlet"] = (("y", "x"), np.asarray(outlet, np.int8), metadata.attrs("outlet"))
    gattrs = global_attrs(title, what, **extra)
    gattrs.update(geometry=geometry, gravity="-y")
    if periodic_x:
        gattrs["periodic"] = "x"
    return dataset({**data_vars, **coords}, gattrs)


def _check_units(name: str, var, allowed: set[str]) -> None:
    units = var.attrs.get("units")
    if units is not None and str(units).strip() not in allowed:
        raise ContractError(
            f"variable {name!r} has units {units!r}; expected one of {sorted(allowed)}"
        )


def check_coordinate(name: str, values: np.ndarray) -> float:
    """Check a 1-D coordinate is finite, strictly increasing and uniform; return its spacing."""
    if values.ndim != 1 or values.size < 2:
        raise ContractError(f"coordinate {name!r} must be 1-D with at least 2 points")
    if not np.all(np.isfinite(values)):
        raise ContractError(f"coordinate {name!r} has non-finite values")
    d = np.diff(values)
    if np.any(d <= 0):
        i = int(np.argmax(d <= 0))
        raise ContractError(
            f"coordinate {name!r} is not strictly increasing at index {i + 1} "
            f"({values[i]!r} then {values[i + 1]!r})"
        )
    h = (values[-1] - values[0]) / (values.size - 1)
    dev = np.max(np.abs(d - h)) / h
    if dev > UNIFORM_RTOL:
        raise ContractError(
            f"coordinate {name!r} is not uniformly spaced (spacing varies by {dev:.2e} relative)"
        )
    return float(h)


def open_dataset(path: str | Path) -> xr.Dataset:
    """Open a NetCDF file granseg wrote (or any contract file) with ``time`` as float seconds.

    Times are not decoded to dates: the CF units ``seconds since <placeholder>`` stand for model
    time since the start of the run, and every reader here works in seconds.
    """
    import xarray as xr

    path = Path(path)
    if not path.is_file():
        raise ContractError(f"file not found: {path}")
    try:
        return xr.open_dataset(path, decode_times=False, engine="netcdf4")
    except Exception as exc:  # netCDF4 raises OSError/ValueError of several kinds
        raise ContractError(f"cannot read {path} as NetCDF: {exc}") from None


def read_attrs(path: str | Path) -> dict:
    """The global attributes of NetCDF file ``path`` (netCDF4 itself, no xarray)."""
    with _open_nc(Path(path)) as nc:
        return dict(nc.attrs)


class _NcVar:
    """A NetCDF variable as xarray decodes it (``_FillValue`` and ``missing_value`` to NaN, then
    ``scale_factor`` and ``add_offset``), as float: what :func:`load_flow` reads."""

    def __init__(self, var):
        self._var, self.dims = var, tuple(var.dimensions)
        self.attrs = {k: var.getncattr(k) for k in var.ncattrs()}

    def values(self, order=None) -> np.ndarray:
        a = np.array(self._var[:], dtype=float)
        for key in ("_FillValue", "missing_value"):
            if key in self.attrs:
                a[np.isin(a, np.asarray(self.attrs[key], float))] = np.nan
        if "scale_factor" in self.attrs:
            a = a * self.attrs["scale_factor"]
        if "add_offset" in self.attrs:
            a = a + self.attrs["add_offset"]
        return a if order is None else np.transpose(a, [self.dims.index(d) for d in order])


@contextlib.contextmanager
def _open_nc(path: Path):
    """The variables, dimensions and global attributes of NetCDF file ``path`` read with
    netCDF4 itself (:class:`_NcVar`), for the reader every ADS run uses, without xarray."""
    import netCDF4

    if not path.is_file():
        raise ContractError(f"file not found: {path}")
    try:
        nc = netCDF4.Dataset(path)
    except Exception as exc:  # OSError/ValueError of several kinds
        raise ContractError(f"cannot read {path} as NetCDF: {exc}") from None
    with nc:
        nc.set_auto_maskandscale(False)
        yield _NcFile(nc)


class _NcFile:
    """Variables (:class:`_NcVar`), dimension sizes and global attributes of an open file."""

    def __init__(self, nc):
        self.variables = {k: _NcVar(v) for k, v in nc.variables.items()}
        self.dims = {k: len(d) for k, d in nc.dimensions.items()}
        self.attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}

    def __getitem__(self, name: str) -> _NcVar:
        return self.variables[name]


def _field(ds: _NcFile, name: str, has_time: bool, nt: int, path) -> np.ndarray:
    if name not in ds.variables:
        raise ContractError(f"{path}: missing variable {name!r}")
    var = ds[name]
    want = ("time", "y", "x") if has_time and "time" in var.dims else ("y", "x")
    if set(var.dims) != set(want):
        raise ContractError(f"{path}: variable {name!r} has dims {var.dims}, expected {want}")
    arr = var.values(want)
    if arr.ndim == 2:
        arr = np.broadcast_to(arr, (nt,) + arr.shape).copy()
    return arr


def load_flow(path: str | Path) -> FlowField:
    """Read and validate a flow-field file; raise :class:`ContractError` with one line if bad."""
    path = Path(path)
    with _open_nc(path) as ds:
        for c in ("x", "y"):
            if c not in ds.variables:
                raise ContractError(f"{path}: missing coordinate {c!r}")
            _check_units(c, ds[c], _LENGTH_UNITS)
        x = ds["x"].values()
        y = ds["y"].values()
        dx = check_coordinate("x", x)
        check_coordinate("y", y)
        geometry = str(ds.attrs.get("geometry", "")).strip().lower()
        if geometry not in GEOMETRIES:
            raise ContractError(
                f"{path}: global attribute geometry={ds.attrs.get('geometry')!r}; "
                f"expected one of {GEOMETRIES}"
            )
        gravity = ds.attrs.get("gravity")
        if gravity is not None and str(gravity).strip() != "-y":
            raise ContractError(f"{path}: gravity={gravity!r}; only '-y' is supported")
        periodic = str(ds.attrs.get("periodic", "")).strip().lower()
        if periodic not in ("", "x", "none", "false"):
            raise ContractError(f"{path}: periodic={ds.attrs['periodic']!r}; only 'x' is supported")
        periodic_x = periodic == "x"
        if geometry == "axisymmetric":
            if periodic_x:
                raise ContractError(f"{path}: an axisymmetric field cannot be periodic in x (r)")
            if abs(x[0] - dx / 2) > 1e-6 * dx:
                raise ContractError(
                    f"{path}: axisymmetric x[0]={x[0]!r} m must be the first cell centre dx/2="
                    f"{dx / 2!r} m (the axis is the inner face of the first column)"
                )
        has_time = "time" in ds.dims
        if has_time:
            tvar = ds["time"]
            units = str(tvar.attrs.get("units", "s"))
            if not _TIME_UNITS.match(units):
                raise ContractError(
                    f"{path}: time has units {units!r}; expected 's', 'seconds since 0' or "
                    f"{metadata.TIME_UNITS!r}"
                )
            time = tvar.values()
            if time.size > 1:
                if not np.all(np.isfinite(time)) or np.any(np.diff(time) <= 0):
                    raise ContractError(f"{path}: time is not finite and strictly increasing")
        else:
            time = np.zeros(1)
        nt = time.size
        vx = _field(ds, "velocity_x", has_time, nt, path)
        vy = _field(ds, "velocity_y", has_time, nt, path)
        phi = _field(ds, "material_fraction", has_time, nt, path)
        for name in ("velocity_x", "velocity_y"):
            _check_units(name, ds[name], _VELOCITY_UNITS)
        _check_units("material_fraction", ds["material_fraction"], {"1", "", "-", "dimensionless"})
        outlet = None
        if "outlet" in ds.variables:
            o = ds["outlet"]
            if set(o.dims) != {"y", "x"}:
                raise ContractError(f"{path}: outlet has dims {o.dims}, expected ('y', 'x')")
            ov = o.values(("y", "x"))
            if not np.all(np.isin(np.nan_to_num(ov, nan=0.0), (0.0, 1.0))):
                raise ContractError(f"{path}: outlet must hold only 0 and 1")
            outlet = np.nan_to_num(ov, nan=0.0) > 0.5
        attrs = dict(ds.attrs)
    phi = np.where(np.isnan(phi), 0.0, phi)
    bad = (phi < -1e-9) | (phi > 1 + 1e-9)
    if np.any(bad):
        v = phi[bad].flat[0]
        raise ContractError(f"{path}: material_fraction={v!r} outside [0, 1]")
    phi = np.clip(phi, 0.0, 1.0)
    material = phi > 0
    for name, v in (("velocity_x", vx), ("velocity_y", vy)):
        if np.any(~np.isfinite(v) & material):
            raise ContractError(f"{path}: {name} is not finite inside the material")
        v[~np.isfinite(v)] = 0.0
    return FlowField(
        x=x, y=y, time=time, velocity_x=vx, velocity_y=vy, material_fraction=phi,
        geometry=geometry, periodic_x=periodic_x, outlet=outlet, attrs=attrs,
        path=str(path), checksum=metadata.sha256(path),
    )


def load_concentration(path: str | Path, x: np.ndarray, y: np.ndarray,
                       index: int = -1) -> np.ndarray:
    """``concentration_small`` at time ``index`` of a concentration file on grid ``x``, ``y``.

    Used to seed a run with a layered or partially mixed load. NaN marks no material.
    """
    path = Path(path)
    with open_dataset(path) as ds:
        if "concentration_small" not in ds.variables:
            raise ContractError(f"{path}: missing variable 'concentration_small'")
        for name, ref in (("x", x), ("y", y)):
            if name not in ds.variables:
                raise ContractError(f"{path}: missing coordinate {name!r}")
            v = np.asarray(ds[name].values, float)
            if v.shape != ref.shape or not np.allclose(v, ref, rtol=1e-9, atol=1e-12):
                raise ContractError(
                    f"{path}: coordinate {name!r} differs from the flow field's grid")
        c = ds["concentration_small"]
        if "time" in c.dims:
            c = c.isel(time=index)
        if set(c.dims) != {"y", "x"}:
            raise ContractError(f"{path}: concentration_small has dims {c.dims}")
        return np.asarray(c.transpose("y", "x").values, dtype=float)
