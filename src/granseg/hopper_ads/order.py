"""The order-sensitivity study: which excess leaves first, over a grid of (S, D) pairs."""

from __future__ import annotations

import time

from .. import ads
from ..errors import ParameterError
from .discharge import run_discharge
from .flows import open_flow, section_flow
from .measures import excess_order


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
    its result. The runs share one projection of the flow (:func:`granseg.ads.project_flow`)."""
    flow = open_flow(flow)
    projection = ads.project_flow(section_flow(flow, geometry))
    pairs = order_pairs(percolation_lengths, diffusivities)
    rows = []
    for k, (S, D) in enumerate(pairs):
        part = None if progress is None else progress.part(
            k, len(pairs), f"run {k + 1} of {len(pairs)}, S = {S:.3g} m, D = {D:.3g} m2/s")
        rows.append(order_run(flow, S, D, initial_fines=initial_fines, geometry=geometry,
                              output_every=output_every, scheme=scheme,
                              min_excess=min_excess, progress=part, projection=projection))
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
              scheme: str | None = None, min_excess: float = 1e-6, progress=None,
              projection=None) -> dict:
    """One row of :func:`order_sensitivity`: the run at percolation length ``S`` (m) and
    scalar diffusivity ``D`` (m^2/s). ``progress`` (a :class:`granseg.progress.Progress` or
    one of its parts) hears the run and, at its end, its result; ``projection`` goes to
    :func:`run_discharge`."""
    t0 = time.perf_counter()
    ds = run_discharge(flow, diffusivity=float(D), percolation_length=float(S),
                       initial_fines=initial_fines, geometry=geometry,
                       output_every=output_every, scheme=scheme, progress=progress,
                       projection=projection)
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
