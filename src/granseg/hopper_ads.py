"""Hopper discharge segregation: ADS runs on transient FEM hopper fields, discharged samples,
x_i/x_f curves, the S calibration and its synthetic-twin reference.

The ADS equation (paper eq. 5) is solved by :func:`granseg.ads.solve` on the contract flow file
of a hopper (axisymmetric ``x = r``, ``y = z``; transient material fraction with a descending
free surface; outlet cells). The solver accumulates the bulk and fines volumes that leave through
the outlet, ``M(t)`` and ``Q(t)`` (here as fractions of the initial bulk volume). A discharged
*sample* ``i`` is the material leaving between ``M = i dM`` and ``(i + 1) dM``; its fines mass
fraction is ``x_i = (Q(M_{i+1}) - Q(M_i)) / dM`` (equal particle densities: volume and mass
fractions coincide, as for the paper's glass beads), reported as ``x_i / x_f`` against the sample's
mid-point ``M / M_total`` (``M_total`` = initial load, as in the paper's Fig. 8). ``Q(M)`` is
linear between output instants.

Geometry: ``axisymmetric`` (default) keeps the r-weighted balance of the export (cell volume
``2 pi r dr dz``); ``planar`` re-labels the same r-z field as a planar 2-D section (the paper's
treatment), so a cell's weight no longer grows with ``r``.

Calibration error (paper Fig. 9): the mean absolute difference of ``x_i / x_f`` between a model
curve and a reference curve, the model linearly interpolated at the reference points inside the
model's range of ``M / M_total``.

Fig. 10 measures: the paper describes segregation "mainly near the free surface where large
particles tend to roll down the incline towards the hopper centerline ... these large particles
are discharged first". Each part is measured, not asserted. *Where*: the share of the
percolation's variance production and composition change within ``depth`` of the free surface
(:func:`surface_segregation`). *Where to*: the fines concentration of that surface layer on the
centre line against the wall (same function). *When*: the discharged samples; the excess-weighted
mean discharge position of the coarse and of the fines excess (:func:`excess_order`); and two
arrivals at the outlet. The *coarse arrival* is the first discharged sample of a segregating
run whose ``x_i / x_f`` falls to ``1 - coarse_drop`` or below (coarse-enriched material). The
*surface arrival* is the first sample of a passive run (``S = 0``, same D, same flow) holding
at least ``tracer_share`` of material that started within ``depth`` of the free surface
(:func:`surface_layer`). Both use the same sampling of the discharge. Whether the order of the
excesses belongs to the model or to one (S, D) pair is measured by :func:`order_sensitivity`,
one run per pair of a grid.

Late in a discharge the FEM region is cut at the orifice plane (the surface meets the outlet at
``r_c``, no material on the axis at ``z = 0``); the export still marks the bottom row of orifice
cells as outlet, and the solver's outlet sink takes the material leaving a connected region only
through the outlet cells that hold material, so the balance is unchanged by the cut.

Diffusivity: a configured scalar; ``D = A <gamma> d^2`` with ``<gamma>`` the volume- and
time-averaged strain-rate magnitude over the flowing cells (``gamma >= gamma_min``), ``d`` the
mean particle diameter and ``A`` a dimensionless coefficient of the shear-induced
self-diffusion correlation (Bridgwater 1980, Powder Technol. 25, 165; Utter & Behringer 2004,
Phys. Rev. E 69, 031308: ``A ~ 0.04-0.11``); or the same correlation as a field,
``D(x, t) = A gamma(x, t) d^2`` (:func:`shear_diffusivity_field`), with ``gamma`` the cell
strain-rate magnitude at every flow sample, which :func:`granseg.ads.solve` interpolates
linearly in time like the velocity. The strain rate is that of the exported flow (its
axisymmetric hoop term included) under either balance.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import xarray as xr

from . import ads, io
from .ads.problem import at_time
from .errors import ContractError, ParameterError

#: Columns of a discharge curve CSV.
CURVE_COLUMNS = ("mass_fraction_discharged", "fines_ratio")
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


def refine_flow(flow, factor: int) -> xr.Dataset:
    """The flow on a grid ``factor`` times finer in x and y (integer >= 1), for a reference run.

    Velocities and material fraction are interpolated linearly (constant beyond the outermost
    centres); a fine cell is an outlet cell when its parent coarse cell is.
    """
    if int(factor) != factor or factor < 1:
        raise ParameterError(f"refinement factor must be a positive integer, got {factor!r}")
    factor = int(factor)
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
    if int(factor) != factor or factor < 1:
        raise ParameterError(f"coarsening factor must be a positive integer, got {factor!r}")
    factor = int(factor)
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


def shear_diffusivity(flow, *, coefficient: float, diameter: float,
                      gamma_min: float = 0.1) -> tuple[float, float]:
    """``(D, <gamma>)``: ``D = A <gamma> d^2`` (m^2/s) from the flow's strain-rate magnitude.

    ``<gamma>`` (1/s) is the volume-weighted mean over all samples of the cells holding material
    (``material_fraction >= 0.5``) whose strain-rate magnitude is at least ``gamma_min``.
    """
    for name, v in (("coefficient", coefficient), ("diameter", diameter)):
        if not np.isfinite(v) or v <= 0:
            raise ParameterError(f"{name} must be a positive number, got {v!r}")
    f = ads.solver.as_flow(open_flow(flow))
    grid = ads.grid.Grid(f.x, f.y, f.geometry, f.periodic_x)
    num = den = 0.0
    for k in range(f.velocity_x.shape[0]):
        act = f.material_fraction[k] >= 0.5
        _, oy = grid.open_faces(act)
        g = grid.face_shear(f.velocity_x[k], f.velocity_y[k], act, oy, "magnitude")
        gc = 0.5 * (g[1:, :] + g[:-1, :])
        sel = act & (gc >= gamma_min)
        num += float((gc * grid.V)[sel].sum())
        den += float(grid.V[sel].sum())
    if den == 0:
        raise ContractError(f"no material cell has a strain rate >= {gamma_min!r} 1/s")
    mean = num / den
    return coefficient * mean * diameter**2, mean


def cell_shear_rate(flow, threshold: float = 0.5) -> np.ndarray:
    """Strain-rate magnitude ``sqrt(2 D:D)`` (1/s) of every cell at every sample ``(nt, ny, nx)``.

    At sample ``k`` the material cells are those with ``material_fraction >= threshold``; the
    face values are those of the scalar model (:meth:`granseg.ads.grid.Grid.face_shear`,
    ``"magnitude"``), and a cell's value is the mean over its open y-faces (faces to another
    material cell; a closed face carries no shear value). Cells without such a face (outside the
    material at that sample, or a lone cell) take the value of the nearest cell that has one, so
    a cell the free surface is about to cross holds its neighbour's rate, not 0.
    """
    from scipy.ndimage import distance_transform_edt

    f = flow if isinstance(flow, io.FlowField) else ads.solver.as_flow(open_flow(flow))
    grid = ads.grid.Grid(f.x, f.y, f.geometry, f.periodic_x)
    out = np.zeros(f.velocity_x.shape)
    for k in range(out.shape[0]):
        act = f.material_fraction[k] >= threshold
        _, oy = grid.open_faces(act)
        g = grid.face_shear(f.velocity_x[k], f.velocity_y[k], act, oy, "magnitude")
        n = oy[1:, :].astype(int) + oy[:-1, :]
        valid = act & (n > 0)
        if not valid.any():
            raise ContractError(f"flow sample {k}: no material cell has a material neighbour "
                                "along y (no strain rate can be evaluated)")
        gc = np.where(valid, (g[1:, :] + g[:-1, :]) / np.maximum(n, 1), 0.0)
        _, (i, j) = distance_transform_edt(~valid, return_indices=True)
        out[k] = gc[i, j]
    return out


def shear_diffusivity_field(flow, *, coefficient: float, diameter: float,
                            floor: float | None = None,
                            cap: float | None = None) -> tuple[np.ndarray, dict]:
    """``(D, stats)``: the field ``D(x, t) = A gamma(x, t) d^2`` (m^2/s, ``(nt, ny, nx)``).

    ``gamma`` is :func:`cell_shear_rate`, ``A = coefficient``, ``d = diameter`` (m). Optional
    ``floor`` and ``cap`` (m^2/s) bound ``D`` from below and above (None: not bounded); the
    solver needs neither (``D = 0`` in stagnant cells is stable, and the time step follows the
    local ``D``). ``stats`` holds the min, volume-weighted mean and max of ``D`` and ``gamma``
    over the material cells of all samples (``material_fraction >= 0.5``) and the settings.
    """
    for name, v in (("coefficient", coefficient), ("diameter", diameter)):
        if not np.isfinite(v) or v <= 0:
            raise ParameterError(f"{name} must be a positive number, got {v!r}")
    for name, v in (("floor", floor), ("cap", cap)):
        if v is not None and (not np.isfinite(v) or v < 0):
            raise ParameterError(f"{name} must be a non-negative number (m2 s-1), got {v!r}")
    if floor is not None and cap is not None and floor > cap:
        raise ParameterError(f"floor {floor!r} m2/s exceeds cap {cap!r} m2/s")
    f = ads.solver.as_flow(open_flow(flow))
    gamma = cell_shear_rate(f)
    D = coefficient * gamma * diameter**2
    if floor is not None or cap is not None:
        D = np.clip(D, floor, cap)
    grid = ads.grid.Grid(f.x, f.y, f.geometry, f.periodic_x)
    sel = f.material_fraction >= 0.5
    w = np.broadcast_to(grid.V, D.shape)[sel]
    stats = {"coefficient": coefficient, "diameter_m": diameter, "floor_m2_per_s": floor,
             "cap_m2_per_s": cap}
    for name, a in (("D", D), ("gamma", gamma)):
        v = a[sel]
        stats.update({f"{name}_min": float(v.min()), f"{name}_max": float(v.max()),
                      f"{name}_mean": float(np.sum(v * w) / np.sum(w))})
    return D, stats


def run_discharge(flow, *, diffusivity, percolation_length: float, initial_fines: float,
                  geometry: str = "axisymmetric", output_every: float = 0.05,
                  scheme: str | None = None, progress=None) -> xr.Dataset:
    """ADS run over the whole transient hopper field (t = 0 to its last sample).

    ``diffusivity`` is a number or a cell field on the flow's grid and time axis (m^2/s; e.g.
    :func:`shear_diffusivity_field`), passed to :func:`granseg.ads.solve`.

    Returns the :func:`granseg.ads.solve` dataset (``concentration_small``,
    ``discharged_mass_fraction``, ``discharged_fines_fraction``) with ``geometry`` recorded.
    """
    ds = section_flow(flow, geometry)
    if "time" not in ds.dims or ds.sizes["time"] < 2:
        raise ContractError("hopper discharge needs a transient flow field (>= 2 time samples)")
    t_end = float(ds.time.values[-1])
    kw = {} if scheme is None else {"scheme": scheme}
    out = ads.solve(ds, diffusivity=diffusivity, percolation_length=percolation_length,
                    initial_fines=initial_fines, t_end=t_end, output_every=output_every,
                    progress=progress, **kw)
    out.attrs["hopper_geometry_treatment"] = geometry
    return out


def cumulative(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """Cumulative discharged bulk and fines volumes ``M(t), Q(t)`` (fractions of the initial
    bulk volume) at the output instants of an ADS result."""
    m = np.asarray(ds["discharged_mass_fraction"].values, float)
    f = np.asarray(ds["discharged_fines_fraction"].values, float)
    if not np.all(np.isfinite(m)):
        raise ContractError("ADS result has no discharge (single-snapshot flow field?)")
    dm = np.diff(m, prepend=0.0)
    q = np.cumsum(np.where(dm > 0, np.nan_to_num(f) * dm, 0.0))
    return m, q


def discharge_samples(ds: xr.Dataset, sample_fraction: float,
                      initial_fines: float | None = None,
                      last_min: float = 0.2) -> dict[str, np.ndarray]:
    """Discharged samples of size ``sample_fraction`` of the initial load.

    Returns arrays ``m_start``, ``m_end``, ``m_mid`` (``M / M_total``), ``fines`` (``x_i``) and
    ``fines_ratio`` (``x_i / x_f``). ``initial_fines`` (``x_f``) defaults to the run's
    ``initial_fines`` attribute.

    The discharge of a FEM hopper ends short of the whole load (it stops with a few tenths of a
    per cent left in the vessel), so its last sample is a partial one: it is kept, from the last
    full sample's end to the last discharged ``M``, when it holds at least ``last_min`` of a
    full sample (its ``x_i`` is its own fines over its own size); a smaller sliver would be a
    noisy point and is left out. Without it, samples of 0.05 end at ``M / M_total = 0.95``.
    """
    if not 0 < sample_fraction < 1:
        raise ParameterError(f"sample_fraction must lie in (0, 1), got {sample_fraction!r}")
    if not 0 < last_min <= 1:
        raise ParameterError(f"last_min must lie in (0, 1], got {last_min!r}")
    xf = float(ds.attrs["initial_fines"] if initial_fines is None else initial_fines)
    if not 0 < xf <= 1:
        raise ParameterError(f"initial fines fraction must lie in (0, 1], got {xf!r}")
    m, q = cumulative(ds)
    mm, keep = np.maximum.accumulate(m), np.r_[True, np.diff(np.maximum.accumulate(m)) > 0]
    m_last = float(mm[-1])
    n = int(np.floor(m_last / sample_fraction * (1 + 1e-12)))
    edges = sample_fraction * np.arange(n + 1)
    if m_last - edges[-1] >= last_min * sample_fraction * (1 - 1e-12):
        edges = np.r_[edges, m_last]
    qe = np.interp(edges, mm[keep], q[keep])
    fines = np.diff(qe) / np.diff(edges)
    return {"m_start": edges[:-1], "m_end": edges[1:], "m_mid": 0.5 * (edges[:-1] + edges[1:]),
            "fines": fines, "fines_ratio": fines / xf}


def mean_abs_difference(m, x, ref_m, ref_x) -> float:
    """Mean ``|x_model - x_ref|`` over the reference points inside the model's range of ``m``."""
    m, x, ref_m, ref_x = (np.asarray(a, float) for a in (m, x, ref_m, ref_x))
    inside = (ref_m >= m.min()) & (ref_m <= m.max())
    if not inside.any():
        raise ParameterError("the reference curve does not overlap the model's discharged range "
                             f"[{m.min():.3g}, {m.max():.3g}]")
    return float(np.mean(np.abs(np.interp(ref_m[inside], m, x) - ref_x[inside])))


def calibrate(percolation_lengths, errors) -> dict:
    """Optimum of a sweep: ``{"S_opt", "error_opt", "index", "step"}`` (``step`` = the largest
    spacing of the sweep next to the optimum, m)."""
    s = np.asarray(percolation_lengths, float)
    e = np.asarray(errors, float)
    if s.size != e.size or s.size == 0 or not np.all(np.isfinite(e)):
        raise ParameterError(f"calibration needs finite errors for every S, got {e.tolist()!r}")
    order = np.argsort(s)
    s, e = s[order], e[order]
    i = int(np.argmin(e))
    near = [abs(s[j] - s[i]) for j in (i - 1, i + 1) if 0 <= j < s.size]
    return {"S_opt": float(s[i]), "error_opt": float(e[i]), "index": i,
            "step": float(max(near)) if near else 0.0}


def add_noise(x, noise: float, seed: int) -> np.ndarray:
    """``x`` plus Gaussian noise of standard deviation ``noise`` (seeded, reproducible)."""
    if not np.isfinite(noise) or noise < 0:
        raise ParameterError(f"noise must be a non-negative number, got {noise!r}")
    return np.asarray(x, float) + noise * np.random.default_rng(seed).standard_normal(np.size(x))


def write_curve_csv(path, m, x, header: dict) -> Path:
    """Write a discharge curve with ``# key: value`` provenance lines (``source`` required)."""
    if "source" not in header:
        raise ParameterError("a reference curve needs a 'source' provenance line")
    lines = [f"# {k}: {' '.join(str(v).split())}" for k, v in header.items()]
    lines.append(",".join(CURVE_COLUMNS))
    lines += [f"{a:.8g},{b:.8g}" for a, b in zip(m, x, strict=True)]
    return io.write_text("\n".join(lines) + "\n", path)


def read_curve_csv(path) -> tuple[np.ndarray, np.ndarray, dict]:
    """``(m, x, header)`` of a discharge-curve CSV; a missing ``# source:`` line or bad columns
    raise :class:`ContractError`."""
    header, rows, cols = {}, [], None
    for n, line in enumerate(Path(path).read_text().splitlines(), 1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            k, _, v = s[1:].partition(":")
            header[k.strip()] = v.strip()
        elif cols is None:
            cols = tuple(c.strip() for c in s.split(","))
            if cols != CURVE_COLUMNS:
                raise ContractError(f"{path}: columns {cols!r}, expected {CURVE_COLUMNS!r}")
        else:
            try:
                rows.append([float(v) for v in s.split(",")])
            except ValueError:
                raise ContractError(f"{path}: line {n} is not two numbers: {s!r}") from None
    if "source" not in header:
        raise ContractError(f"{path}: no '# source: ...' provenance line")
    if not rows:
        raise ContractError(f"{path}: no data rows")
    a = np.asarray(rows, float)
    return a[:, 0], a[:, 1], header


def reference_kind(header: dict) -> str:
    """A one-line label of a reference curve for figure legends."""
    if header.get("kind", "").startswith("synthetic"):
        return (f"synthetic twin, S = {float(header['percolation_length_m']) * 1e3:g} mm, "
                f"noise {header.get('noise', '?')}")
    return f"{header.get('kind', 'reference')}: {header['source']}"


def _surface_band(mat: np.ndarray, y: np.ndarray, depth: float) -> np.ndarray:
    """Cells of the (ny, nx) material mask ``mat`` whose centre lies within ``depth`` below the
    top face of their column's highest material cell (the free surface)."""
    dy = float(y[1] - y[0])
    top = np.where(mat.any(axis=0), y[::-1][np.argmax(mat[::-1], axis=0)] + dy / 2, -np.inf)
    return mat & (y[:, None] >= top[None, :] - depth)


def surface_layer(flow, depth: float, threshold: float = 0.5) -> np.ndarray:
    """Passive tracer ``(ny, nx)``: 1 in the material cells of the first flow sample whose
    centre lies within ``depth`` (m) below the free surface of their column, else 0.

    The surface height of a column is the top face of its highest cell with
    ``material_fraction >= threshold``.
    """
    if not np.isfinite(depth) or depth <= 0:
        raise ParameterError(f"tracer depth must be a positive number of metres, got {depth!r}")
    ds = open_flow(flow)
    phi = ds["material_fraction"].values
    phi = phi[0] if phi.ndim == 3 else phi
    y = ds.y.values
    full = phi >= threshold
    if not full.any():
        raise ContractError(f"no cell has material_fraction >= {threshold!r}")
    return np.where(_surface_band(full, y, depth), 1.0, 0.0)


def _flow_at(flow: xr.Dataset, name: str, t: float) -> np.ndarray:
    """A flow variable at time ``t``, linear between samples (the solver's interpolation)."""
    v = flow[name].values
    if "time" not in flow.dims:
        return v
    return at_time(v, flow.time.values, t)


def surface_segregation(flow, result: xr.Dataset, depth: float) -> dict:
    """Where percolation acts in a hopper ADS run, and where it leaves the coarse material
    (the paper's Fig. 10 description, measured).

    At every output instant of ``result`` the percolation flux through each y-face between two
    material cells is ``F = S |dv_x/dy| c (1 - c)`` (the solver's ``dvx_dy`` shear by the
    two-point difference across the face, the face ``c`` the mean of its cells; zero on faces
    to empty cells, as the solver's closed boundaries). Two densities measure where it
    segregates:

    * the *variance production* ``-F dc/dy`` at each face: the rate at which percolation
      builds concentration variance, d/dt ∫ ½(c - c0)² dV, so where segregation creates the
      pattern (diffusion and the bulk flow only destroy or carry it);
    * the *composition change rate* ``|dF/dy|`` in each cell (``|dc/dt|`` due to percolation).

    Each is integrated over the cells (the r-weighted volume under the axisymmetric balance,
    the plane area under the planar one) and the output instants, and its share within
    ``depth`` of the free surface (the top face of each column's highest material cell) is
    reported, with the band's share of the material volume for comparison.

    The surface composition across the radius: the fines concentration of the same surface
    band averaged over its inner third (``r < R_s / 3``, ``R_s`` the outer edge of the
    material at that instant) and its outer third (``r > 2 R_s / 3``), at every output
    instant (arrays ``surface_m``, ``surface_fines_centre``, ``surface_fines_wall``).
    """
    if not np.isfinite(depth) or depth <= 0:
        raise ParameterError(f"surface band depth must be a positive number of metres, "
                             f"got {depth!r}")
    fl = open_flow(flow)
    S = float(result.attrs["percolation_length_m"])
    x, y = result.x.values, result.y.values
    dx, dy = float(x[1] - x[0]), float(y[1] - y[0])
    axi = result.attrs.get("hopper_geometry_treatment", "axisymmetric") == "axisymmetric"
    w = np.broadcast_to((x if axi else np.ones_like(x))[None, :], (y.size, x.size))
    conc = result["concentration_small"].values
    m = result["discharged_mass_fraction"].values
    tot = np.zeros(3)
    band_sum = np.zeros(3)
    sm, centre, wall = [], [], []
    for k, t in enumerate(result.time.values):
        c = conc[k]
        mat = np.isfinite(c)
        if not mat.any():
            continue
        c = np.where(mat, c, 0.0)
        vx = _flow_at(fl, "velocity_x", float(t))
        face = mat[1:] & mat[:-1]
        cf = 0.5 * (c[1:] + c[:-1])
        F = np.where(face, S * np.abs(np.diff(vx, axis=0)) / dy * cf * (1 - cf), 0.0)
        prod = np.vstack([-F * np.diff(c, axis=0) / dy, np.zeros((1, x.size))])
        Fp = np.vstack([np.zeros((1, x.size)), F, np.zeros((1, x.size))])
        rate = np.abs(np.diff(Fp, axis=0)) / dy * mat
        band = _surface_band(mat, y, depth)
        for i, f in enumerate((prod, rate, mat.astype(float))):
            tot[i] += float(np.sum(f * w * mat))
            band_sum[i] += float(np.sum(f * w * band))
        rs = float(x[np.nonzero(mat.any(axis=0))[0][-1]] + dx / 2)
        inner, outer = band & (x[None, :] < rs / 3), band & (x[None, :] > 2 * rs / 3)
        if inner.any() and outer.any():
            sm.append(float(m[k]) if np.isfinite(m[k]) else 0.0)
            centre.append(float(np.sum(c * w * inner) / np.sum(w * inner)))
            wall.append(float(np.sum(c * w * outer) / np.sum(w * outer)))
    share = np.divide(band_sum, tot, out=np.full(3, np.nan), where=tot > 0)
    return {"depth_m": depth, "variance_production_share": float(share[0]),
            "composition_rate_share": float(share[1]), "band_volume_share": float(share[2]),
            "surface_m": np.asarray(sm), "surface_fines_centre": np.asarray(centre),
            "surface_fines_wall": np.asarray(wall)}


def excess_order(ds: xr.Dataset) -> dict:
    """When the segregated material leaves: the fines excess ``dQ - x_f dM`` of each output
    interval of the discharge (the partial last one included), split into the intervals where
    it is positive (fines-enriched outflow) and negative (coarse-enriched), and the
    excess-weighted mean ``M / M_total`` of each (``fines_excess_mean_m``,
    ``coarse_excess_mean_m``) with the total excess of each (fractions of the load)."""
    xf = float(ds.attrs["initial_fines"])
    m, q = cumulative(ds)
    dm, dq = np.diff(m, prepend=0.0), np.diff(q, prepend=0.0)
    ok = dm > 0
    ex, mid = (dq - xf * dm)[ok], (m - dm / 2)[ok]
    out = {}
    for name, sel in (("fines", ex > 0), ("coarse", ex < 0)):
        e = np.abs(ex[sel])
        out[f"{name}_excess"] = float(e.sum())
        out[f"{name}_excess_mean_m"] = (float(np.sum(mid[sel] * e) / e.sum()) if e.sum() > 0
                                        else float("nan"))
    return out


def order_sensitivity(flow, percolation_lengths, diffusivities, *, initial_fines: float,
                      geometry: str = "axisymmetric", output_every: float = 0.05,
                      scheme: str | None = None, min_excess: float = 1e-6,
                      progress=None) -> list[dict]:
    """:func:`excess_order` of one :func:`run_discharge` per pair of ``percolation_lengths``
    (m) and scalar ``diffusivities`` (m^2/s), in that nested order: a row per run with ``S``,
    ``D``, the two excess-weighted means, ``first`` (``fines``, ``coarse``, or ``none`` when
    the fines or the coarse excess is below ``min_excess`` of the load: a run that does not
    segregate has no order), the fines balance and the run's wall time.
    ``progress`` (a :class:`granseg.progress.Progress`) hears each run's part of the grid and
    its result."""
    flow = open_flow(flow)
    pairs = order_pairs(percolation_lengths, diffusivities)
    rows = []
    for k, (S, D) in enumerate(pairs):
        part = None if progress is None else progress.part(
            k, len(pairs), f"run {k + 1} of {len(pairs)}, S = {S:.3g} m, D = {D:.3g} m2/s")
        rows.append(order_run(flow, S, D, initial_fines=initial_fines, geometry=geometry,
                              output_every=output_every, scheme=scheme,
                              min_excess=min_excess, progress=part))
    return rows


def order_pairs(percolation_lengths, diffusivities) -> list[tuple[float, float]]:
    """The ``(S, D)`` pairs of :func:`order_sensitivity`, in its nested order (S outer)."""
    S_list, D_list = list(percolation_lengths), list(diffusivities)
    if not S_list or not D_list:
        raise ParameterError(f"order_sensitivity needs S and D values, got S={S_list!r}, "
                             f"D={D_list!r}")
    return [(float(S), float(D)) for S in S_list for D in D_list]


def order_run(flow, S: float, D: float, *, initial_fines: float,
              geometry: str = "axisymmetric", output_every: float = 0.05,
              scheme: str | None = None, min_excess: float = 1e-6, progress=None) -> dict:
    """One row of :func:`order_sensitivity`: the run at percolation length ``S`` (m) and
    scalar diffusivity ``D`` (m^2/s). ``progress`` (a :class:`granseg.progress.Progress` or
    one of its parts) hears the run and, at its end, its result."""
    t0 = time.perf_counter()
    ds = run_discharge(flow, diffusivity=float(D), percolation_length=float(S),
                       initial_fines=initial_fines, geometry=geometry,
                       output_every=output_every, scheme=scheme, progress=progress)
    e = excess_order(ds)
    mf, mc = e["fines_excess_mean_m"], e["coarse_excess_mean_m"]
    first = ("none" if min(e["fines_excess"], e["coarse_excess"]) < min_excess
             else "fines" if mf < mc else "coarse")
    row = {"percolation_length_m": float(S), "diffusivity_m2_per_s": float(D),
           **e, "first": first,
           "fines_relative_change": float(ds.attrs["fines_relative_change"]),
           "wall_time_s": time.perf_counter() - t0}
    if progress is not None:
        progress.done(f"{first} excess first: mean M/M_total fines {mf:.3f}, coarse {mc:.3f}")
    return row


def description_measures(flow, result: xr.Dataset, depth: float,
                         window=(0.1, 0.9)) -> tuple[dict, dict]:
    """The scalar Fig. 10 measures of one run: :func:`surface_segregation`'s shares, the mean
    surface-layer c_s on the centre line and by the wall over ``window`` of M/M_total
    (``surface_fines_centre_mean``, ``surface_fines_wall_mean``) and :func:`excess_order`;
    returns ``(scalars, surface_segregation record)``."""
    surf = surface_segregation(flow, result, depth)
    sel = (surf["surface_m"] > window[0]) & (surf["surface_m"] < window[1])
    if not sel.any():
        sel = np.ones_like(surf["surface_m"], bool)
    return {"surface_band_depth_m": depth,
            **{k: surf[k] for k in ("variance_production_share", "composition_rate_share",
                                    "band_volume_share")},
            "surface_fines_centre_mean": float(np.mean(surf["surface_fines_centre"][sel])),
            "surface_fines_wall_mean": float(np.mean(surf["surface_fines_wall"][sel])),
            **excess_order(result)}, surf


def first_arrival(samples: dict, values, threshold: float, *, below: bool) -> float:
    """``M / M_total`` (sample mid-point) of the first sample whose value is ``<= threshold``
    (``below``) or ``>= threshold``; NaN if no sample reaches it."""
    v = np.asarray(values, float)
    hit = v <= threshold if below else v >= threshold
    idx = np.nonzero(hit)[0]
    return float(samples["m_mid"][idx[0]]) if idx.size else float("nan")


def arrival_comparison(segregating: dict, tracer: dict, *, coarse_drop: float,
                       tracer_share: float) -> dict:
    """Coarse arrival of a segregating run against the surface arrival of a passive tracer run.

    Parameters
    ----------
    segregating : dict
        :func:`discharge_samples` of the segregating run (``fines_ratio`` = x_i/x_f).
    tracer : dict
        :func:`discharge_samples` of the ``S = 0`` tracer run with ``initial_fines=1`` (so
        ``fines`` is the share of surface material in each sample).
    coarse_drop, tracer_share : float
        Thresholds (1): x_i/x_f <= 1 - coarse_drop; surface share >= tracer_share.
    """
    for name, v in (("coarse_drop", coarse_drop), ("tracer_share", tracer_share)):
        if not 0 < v < 1:
            raise ParameterError(f"{name} must lie in (0, 1), got {v!r}")
    seg_m = first_arrival(segregating, segregating["fines_ratio"], 1.0 - coarse_drop,
                          below=True)
    tr_m = first_arrival(tracer, tracer["fines"], tracer_share, below=False)
    early = segregating["m_mid"] < (seg_m if np.isfinite(seg_m) else np.inf)
    return {
        "coarse_arrival_m": seg_m,
        "surface_tracer_arrival_m": tr_m,
        "coarse_drop": coarse_drop,
        "tracer_share": tracer_share,
        "min_fines_ratio": float(np.min(segregating["fines_ratio"])),
        "min_fines_ratio_m": float(segregating["m_mid"][int(np.argmin(
            segregating["fines_ratio"]))]),
        "mean_fines_ratio_before_coarse_arrival": (
            float(np.mean(segregating["fines_ratio"][early])) if early.any() else float("nan")),
        "last_sample_m": float(segregating["m_mid"][-1]),
    }

