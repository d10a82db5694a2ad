"""The discharge run of a hopper and its discharged samples.

The ADS equation (paper eq. 5) is solved by :func:`granseg.ads.solve` on the contract flow file
of a hopper (axisymmetric ``x = r``, ``y = z``; transient material fraction with a descending
free surface; outlet cells). The solver accumulates the bulk and fines volumes that leave through
the outlet, ``M(t)`` and ``Q(t)`` (here as fractions of the initial bulk volume). A discharged
*sample* ``i`` is the material leaving between ``M = i dM`` and ``(i + 1) dM``; its fines mass
fraction is ``x_i = (Q(M_{i+1}) - Q(M_i)) / dM`` (equal particle densities: volume and mass
fractions coincide, as for the paper's glass beads), reported as ``x_i / x_f`` against the sample's
mid-point ``M / M_total`` (``M_total`` = initial load, as in the paper's Fig. 8). ``Q(M)`` is
linear between output instants.

Late in a discharge the FEM region is cut at the orifice plane (the surface meets the outlet at
``r_c``, no material on the axis at ``z = 0``); the export still marks the bottom row of orifice
cells as outlet, and the solver's outlet sink takes the material leaving a connected region only
through the outlet cells that hold material, so the balance is unchanged by the cut.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import ads
from ..errors import ContractError, ParameterError
from .flows import section_flow


def run_discharge(flow, *, diffusivity, percolation_length: float, initial_fines: float,
                  geometry: str = "axisymmetric", output_every: float = 0.05,
                  scheme: str | None = None, progress=None, projection=None) -> xr.Dataset:
    """ADS run over the whole transient hopper field (t = 0 to its last sample).

    ``diffusivity`` is a number or a cell field on the flow's grid and time axis (m^2/s; e.g.
    :func:`shear_diffusivity_field`), passed to :func:`granseg.ads.solve`, and so is
    ``projection`` (the projected fluxes of the flow under ``geometry``'s balance,
    :func:`granseg.ads.project_flow` of :func:`section_flow`, or their file).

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
                    progress=progress, projection=projection, **kw)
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
