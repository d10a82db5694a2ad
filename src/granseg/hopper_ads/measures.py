"""The Fig. 10 measures of a hopper discharge: where, where to and when it segregates.

The paper describes segregation "mainly near the free surface where large particles tend to roll
down the incline towards the hopper centerline ... these large particles are discharged first".
Each part is measured, not asserted. *Where*: the share of the percolation's variance production
and composition change within ``depth`` of the free surface (:func:`surface_segregation`).
*Where to*: the fines concentration of that surface layer on the centre line against the wall
(same function). *When*: the discharged samples; the excess-weighted mean discharge position of
the coarse and of the fines excess (:func:`excess_order`); and two arrivals at the outlet. The
*coarse arrival* is the first discharged sample of a segregating run whose ``x_i / x_f`` falls
to ``1 - coarse_drop`` or below (coarse-enriched material). The *surface arrival* is the first
sample of a passive run (``S = 0``, same D, same flow) holding at least ``tracer_share`` of
material that started within ``depth`` of the free surface (:func:`surface_layer`). Both use
the same sampling of the discharge (:func:`arrival_comparison`). Whether the order of the
excesses belongs to the model or to one (S, D) pair is measured by
:func:`granseg.hopper_ads.order.order_sensitivity`.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..ads.problem import at_time
from ..errors import ContractError, ParameterError
from .discharge import cumulative
from .flows import open_flow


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
