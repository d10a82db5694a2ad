"""Which excess leaves a hopper first, per model or numerical variant (issue 13, items 3 and 5).

The paper's Sec. 4.2 says the coarse grains of the 15 deg mass-flow hopper leave first. Whether
an order belongs to the model or to its numerics is measured by running the same discharge with
different ingredients and comparing one row of measures per run
(:func:`order_measures`): the excess-weighted mean discharge position of the fines and of the
coarse excess (:func:`granseg.hopper_ads.excess_order`), which leaves first, the largest
``|x_i/x_f - 1|`` of the samples before ``M / M_total = 0.5``, the load the samples cover and
the species balance (``fines_relative_change``; conservative schemes hold it to round-off, the
paper's clipping scheme need not). Rows of several runs make
``results/tables/hopper_order_variants.csv`` (:func:`write_table`).

Variants: the ADS scheme and balance; the flux's shear measure (the paper's ``|dv_x/dy|`` or
the invariant ``sqrt(2 D:D)``), its direction (along gravity, the paper, or along the gravity
component normal to the local shear plane, Gray & Thornton 2005, Fan et al. 2014) and
diffusivity (the configured constant or the field
``A gamma d^2``); the fill (well mixed, the paper, or heap filled,
:func:`granseg.filling.heap_fill`). Each row names its flow, flux, scheme, balance and fill,
so further variants add rows, not columns. The table adds per scene the ``M/M_total`` at which
the free surface's slope first reaches the angle of repose (from the flow diagnosis, one flow
per scene), the species balance check (:func:`conserved`) and the variant that best matches
the paper's "large particles are discharged first" (:func:`best_match`).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from granseg import ads, filling, hopper_ads
from granseg import io as gio
from granseg.errors import ContractError, ParameterError

COLUMNS = ("scene", "variant", "flow", "flux", "scheme", "balance", "fill", "shear",
           "direction", "diffusivity_model", "heap_amplitude", "percolation_length_m",
           "diffusivity_m2_per_s", "initial_fines", "first", "order_gap", "best_match",
           "fines_excess", "coarse_excess",
           "fines_excess_mean_m", "coarse_excess_mean_m", "max_abs_deviation_before_half",
           "samples_cover", "m_slope_reaches_repose", "max_surface_slope_deg",
           "repose_angle_deg", "fines_relative_change", "coarse_relative_change",
           "species_conserved", "clipped_steps", "wall_time_s")
#: Largest |relative change| of each species' inventory (vessel + discharged) a run may show.
CONSERVATION_TOL = 1e-12
#: Flux ingredients as the table names them.
SHEAR_NAMES = {"dvx_dy": "|dv_x/dy| (paper eq. 3)", "magnitude": "sqrt(2 D:D) (invariant)"}
DIRECTION_NAMES = {"gravity": "along gravity",
                   "shear_normal": "along (g.n) n, n normal to the streamlines (Gray-Thornton)"}
DIFFUSIVITY_NAMES = {"config": "D constant (configured)",
                     "shear_field": "D = A gamma(x, t) d^2 (field)"}


def flux_name(shear: str, diffusivity_model: str, direction: str = "gravity") -> str:
    """The flux column: eq. 5 with its shear measure, its direction and its D model."""
    return (f"eq. 5: S {SHEAR_NAMES[shear]} {DIRECTION_NAMES[direction]}; "
            f"{DIFFUSIVITY_NAMES[diffusivity_model]}")


def run_discharge(flow, *, diffusivity, percolation_length: float, initial_fines: float,
                  geometry: str = "axisymmetric", output_every: float = 0.05,
                  scheme: str | None = None, shear: str = "dvx_dy", fill: dict | None = None,
                  progress=None, direction: str = "gravity", projection=None) -> xr.Dataset:
    """:func:`granseg.hopper_ads.run_discharge` with the flux's shear measure and the fill
    (``projection`` as there).

    ``shear`` goes to :func:`granseg.ads.solve` (``dvx_dy``, the paper's ``|dv_x/dy|``, or
    ``magnitude``, ``sqrt(2 D:D)``), and so does ``direction`` (``gravity``, the paper, or
    ``shear_normal``, the Gray-Thornton direction). ``initial_fines`` is the load's fines
    fraction (a number) and ``fill`` how it is laid out
    (:func:`granseg.filling.initial_fines`: ``None`` or ``{"model": "well_mixed"}``, or
    ``{"model": "heap", "amplitude": a}``, the heap-filled
    load on the flow's first material field under ``geometry``'s balance, which holds the
    same fines). The result records ``initial_fines`` as the load's fraction (the excesses are
    measured against it) and ``initial_fill`` (:func:`granseg.filling.describe`).

    (Here rather than in :mod:`granseg.hopper_ads`, whose every workflow job would rerun on a
    change to it.)
    """
    if np.ndim(initial_fines) != 0:
        raise ParameterError("initial_fines of an order variant is the load's fines fraction "
                             "(a number); a fill lays it out")
    ds = hopper_ads.section_flow(flow, geometry)
    if "time" not in ds.dims or ds.sizes["time"] < 2:
        raise ContractError("hopper discharge needs a transient flow field (>= 2 time samples)")
    c0 = filling.initial_fines(fill, ds.material_fraction.isel(time=0).values, ds.x.values,
                               mean=float(initial_fines), geometry=geometry)
    kw = {} if scheme is None else {"scheme": scheme}
    out = ads.solve(ds, diffusivity=diffusivity, percolation_length=percolation_length,
                    initial_fines=c0, t_end=float(ds.time.values[-1]),
                    output_every=output_every, shear=shear, progress=progress,
                    direction=direction, projection=projection, **kw)
    out.attrs.update(hopper_geometry_treatment=geometry, initial_fines=float(initial_fines),
                     initial_fill=filling.describe(fill))
    return out


def check_config(cfg: dict) -> None:
    """The order variants' cross-key rules (the workflow checks them when it reads its
    configuration): each variant's ``scenes`` are paper hoppers, a heap fill has
    ``hopper_segregation.heap_fill``, and ``order_reference`` names a variant that runs on
    every paper hopper. Raises :class:`ParameterError`, one line naming the key and value."""
    h = cfg.get("hopper_segregation", {})
    variants = {k: v for k, v in (h.get("order_variants") or {}).items() if v is not None}
    if not variants:
        return
    hoppers = list((cfg.get("paper") or {}).get("hopper_scenes") or [])
    for name, v in variants.items():
        bad = [s for s in (v.get("scenes") or []) if s not in hoppers]
        if bad:
            raise ParameterError(
                f"config hopper_segregation.order_variants.{name}.scenes: {bad[0]!r} is not a "
                f"paper hopper (paper.hopper_scenes: {hoppers})")
        if v.get("fill") == "heap" and not h.get("heap_fill"):
            raise ParameterError(
                f"config hopper_segregation.order_variants.{name}.fill: 'heap' needs "
                "hopper_segregation.heap_fill.amplitude")
    ref = h.get("order_reference")
    if ref not in variants:
        raise ParameterError(
            f"config hopper_segregation.order_reference: {ref!r} is not an order variant "
            f"({sorted(variants)})")
    missing = [s for s in hoppers if s not in (variants[ref].get("scenes") or hoppers)]
    if missing:
        raise ParameterError(
            f"config hopper_segregation.order_reference: {ref!r} does not run on {missing[0]!r}"
            " (the reference must run on every paper hopper)")


def order_measures(ds: xr.Dataset, sample_fraction: float, min_excess: float = 1e-6) -> dict:
    """Order measures of one ADS discharge result.

    ``first`` is ``fines`` or ``coarse`` by the smaller excess-weighted mean ``M/M_total``, or
    ``none`` when either excess is below ``min_excess`` of the load (no segregation, no order).
    ``max_abs_deviation_before_half`` is the largest ``|x_i/x_f - 1|`` of the samples that end
    at or before ``M/M_total = 0.5``; ``samples_cover`` the ``M/M_total`` the last sample ends at.
    """
    e = hopper_ads.excess_order(ds)
    s = hopper_ads.discharge_samples(ds, sample_fraction)
    early = s["m_end"] <= 0.5 + 1e-12
    mf, mc = e["fines_excess_mean_m"], e["coarse_excess_mean_m"]
    first = ("none" if min(e["fines_excess"], e["coarse_excess"]) < min_excess
             else "fines" if mf < mc else "coarse")
    return {**e, "first": first,
            "max_abs_deviation_before_half": (float(np.max(np.abs(s["fines_ratio"][early] - 1)))
                                              if early.any() else float("nan")),
            "samples_cover": float(s["m_end"][-1]) if s["m_end"].size else 0.0,
            "fines_relative_change": float(ds.attrs["fines_relative_change"]),
            "coarse_relative_change": float(ds.attrs["large_relative_change"]),
            "clipped_steps": int(ds.attrs.get("clipped_steps", 0)),
            "samples": {k: [float(v) for v in s[k]] for k in ("m_start", "m_end", "fines_ratio")}}


def conserved(row: dict, tol: float = CONSERVATION_TOL) -> bool:
    """Whether both species' inventories (in the vessel plus discharged) changed by at most
    ``tol`` relative to the start. The solver tracks the fines and the coarse inventory
    separately (``fines_relative_change``, ``large_relative_change``), so both are checked:
    the fines balance alone does not bound the coarse one unless the bulk is conserved too."""
    return all(abs(float(row[k])) <= tol
               for k in ("fines_relative_change", "coarse_relative_change"))


def order_gap(row: dict) -> float:
    """``fines_excess_mean_m - coarse_excess_mean_m``: positive when the coarse excess leaves
    first (the paper's description), by how much of the load; NaN without an order."""
    if row.get("first") == "none":
        return float("nan")
    return float(row["fines_excess_mean_m"]) - float(row["coarse_excess_mean_m"])


def best_match(rows, reference: str) -> dict:
    """Per scene, the variant other than ``reference`` that best matches "large particles are
    discharged first": the largest :func:`order_gap` (coarse excess earliest relative to the
    fines excess) among the rows with an order; ``{scene: variant}`` (a scene whose only row
    is the reference, or none of whose other rows has an order, maps to ``None``)."""
    out = {}
    for r in rows:
        out.setdefault(r["scene"], None)
        g = order_gap(r)
        if r["variant"] == reference or not np.isfinite(g):
            continue
        b = out[r["scene"]]
        if b is None or g > b[1]:
            out[r["scene"]] = (r["variant"], g)
    return {k: (v[0] if v else None) for k, v in out.items()}


def table_rows(rows, diagnosis: dict, reference: str, tol: float = CONSERVATION_TOL) -> list:
    """The variant rows with the columns the table adds: ``order_gap``, ``best_match``, the
    conservation check and, per scene from the flow diagnosis (``diagnosis[scene]`` of
    :mod:`granseg.hopper_flow_diagnosis`'s summary), the ``M/M_total`` at which the surface
    slope first reaches the angle of repose (``never`` when it does not), the largest slope
    and the angle of repose (deg)."""
    best = best_match(rows, reference)
    out = []
    for r in rows:
        d = diagnosis.get(r["scene"])
        if d is None:
            raise ParameterError(f"flow diagnosis has no scene {r['scene']!r} "
                                 f"(scenes {sorted(diagnosis)})")
        m = d["m_slope_reaches_repose"]
        out.append({**r, "order_gap": order_gap(r), "best_match": best[r["scene"]] == r["variant"],
                    "species_conserved": conserved(r, tol),
                    "m_slope_reaches_repose": "never" if m is None else float(m),
                    "max_surface_slope_deg": float(d["max_surface_slope_deg"]),
                    "repose_angle_deg": float(d["repose_angle_deg"])})
    return out


def write_table(rows, path):
    """The variants table (one row per run, :data:`COLUMNS`), atomically."""
    return gio.write_csv([{k: r.get(k, "") for k in COLUMNS} for r in rows], path,
                         columns=list(COLUMNS))
