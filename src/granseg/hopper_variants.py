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

Variants so far: the ADS scheme (the default bounded finite-volume scheme against the paper's
own ``liu-lax-wendroff`` with clipping, eqs. (6)-(20)); each row names the flow, the flux,
the scheme and the fill, so further variants add rows, not columns.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from granseg import hopper_ads
from granseg import io as gio

COLUMNS = ("scene", "variant", "flow", "flux", "scheme", "balance", "fill", "percolation_length_m",
           "diffusivity_m2_per_s", "initial_fines", "first", "fines_excess", "coarse_excess",
           "fines_excess_mean_m", "coarse_excess_mean_m", "max_abs_deviation_before_half",
           "samples_cover", "fines_relative_change", "clipped_steps", "wall_time_s")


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
            "clipped_steps": int(ds.attrs.get("clipped_steps", 0))}


def write_table(rows, path):
    """The variants table (one row per run, :data:`COLUMNS`), atomically."""
    return gio.write_csv([{k: r.get(k, "") for k in COLUMNS} for r in rows], path,
                         columns=list(COLUMNS))
