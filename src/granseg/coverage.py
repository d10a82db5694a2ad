"""Coverage of the S posterior's credible interval: does a 90 % interval hold the true S in
about 90 % of calibrations?

A cheap copy of the calibration (:func:`granseg.uncertainty.calibrate`) on a coarsened ADS grid:
the S sweep on the flow grid coarsened ``coarsen`` times, synthetic twins on a grid coarsened
``twin_coarsen`` times (finer than the sweep's, as the real twin is finer than the real sweep),
at true S values off the sweep grid, each with several noise seeds. The twins' grid discrepancy
(its S-like part and the residual, :func:`granseg.uncertainty.measure_discrepancy`) is measured
once, from one twin-grid run at ``discrepancy_S`` fitted by the sweep, and used for every twin
(a true S is never used to set a twin's own discrepancy). Every
twin then gets the same posterior as the pipeline's calibration, and the study counts the
intervals that hold the true S.
"""

from __future__ import annotations

import time

import numpy as np

from . import ads, hopper_ads, uncertainty
from .progress import members


def coverage_study(flow, *, sweep, truths, seeds, discrepancy_S: float, diffusivity: float,
                   initial_fines: float, noise: float, sample_fraction: float,
                   coarsen: int, twin_coarsen: int, geometry: str = "axisymmetric",
                   output_every: float = 0.05, scheme: str | None = None,
                   posterior: dict | None = None, progress=None) -> dict:
    """Calibrate ``len(truths) x len(seeds)`` synthetic twins and count the covered true S.

    Parameters
    ----------
    flow : path or Dataset
        The hopper's transient flow file.
    sweep : sequence of float
        Swept S (m); the prior's range.
    truths : sequence of float
        True S of the twins (m), inside the sweep's range.
    seeds : sequence of int
        Noise seeds; each twin's reference is its noise-free curve plus Gaussian noise ``noise``.
    discrepancy_S : float
        The swept S (m) at which the twins' grid discrepancy is measured.
    posterior : dict
        Settings of :func:`granseg.uncertainty.calibrate` (``prior``, ``grid_points``, ``level``,
        ``interpolation``).

    Returns ``{"rows": [...], "summary": {...}}``: a row per twin (true S, seed, median,
    interval, covered) and the coverage with the discrepancy and the runs' wall time.
    """
    q = {"prior": "log-uniform", "grid_points": 401, "level": 0.9, "interpolation": True,
         **(posterior or {})}
    fl = hopper_ads.open_flow(flow)
    coarse = hopper_ads.coarsen_flow(fl, coarsen)
    fine = hopper_ads.coarsen_flow(fl, twin_coarsen)
    # the runs on each grid share one projection of its flow
    shared = {id(f): ads.project_flow(hopper_ads.section_flow(f, geometry))
              for f in (coarse, fine)}
    runs = [(coarse, S, "sweep") for S in sweep]
    runs += [(fine, S, "twin") for S in [discrepancy_S, *truths]]
    # a twin-grid run's cost per sweep run: measured nearer the cell ratio than cells x steps
    # on these small grids (fixed costs per step weigh more on the coarser one)
    cost = (coarsen / twin_coarsen) ** 2
    parts = members(progress, [1.0 if k == "sweep" else cost for _, _, k in runs],
                    [f"{k} run at S = {S:.3g} m" for _, S, k in runs])
    curves, t0 = [], time.perf_counter()
    for (f, S, _), part in zip(runs, parts, strict=True):
        ds = hopper_ads.run_discharge(f, diffusivity=diffusivity, percolation_length=S,
                                      initial_fines=initial_fines, geometry=geometry,
                                      output_every=output_every, scheme=scheme, progress=part,
                                      projection=shared[id(f)])
        s = hopper_ads.discharge_samples(ds, sample_fraction)
        curves.append((s["m_mid"], s["fines_ratio"]))
        if part is not None:
            part.done(f"{len(s['m_mid'])} samples")
    wall = time.perf_counter() - t0
    models, twins = curves[:len(sweep)], curves[len(sweep):]
    d = uncertainty.measure_discrepancy(sweep, models, twins[0], discrepancy_S,
                                        n_grid=q["grid_points"])
    rows = []
    for S_true, (m, x) in zip(truths, twins[1:], strict=True):
        for seed in seeds:
            ref = hopper_ads.add_noise(x, noise, seed)
            post = uncertainty.calibrate(sweep, models, m, ref, noise=noise,
                                         discrepancy=d["discrepancy"], shift=d["log_S"],
                                         interpolation=q["interpolation"], prior=q["prior"],
                                         n_grid=q["grid_points"], level=q["level"])
            rows.append({"true_percolation_length_m": float(S_true), "seed": int(seed),
                         "median_m": post["median"], "lower_m": post["lower"],
                         "upper_m": post["upper"], "sigma": post["sigma"],
                         "covered": bool(post["lower"] <= S_true <= post["upper"])})
    cov = uncertainty.coverage([r["true_percolation_length_m"] for r in rows],
                               [r["lower_m"] for r in rows], [r["upper_m"] for r in rows])
    widths = np.array([r["upper_m"] - r["lower_m"] for r in rows])
    summary = {**cov, "level": q["level"], "noise_sigma": float(noise),
               "discrepancy_sigma": d["discrepancy"], "discrepancy_log_S": d["log_S"],
               "discrepancy_S_fit_m": d["S_fit"], "discrepancy_S_m": float(discrepancy_S),
               "coarsen": int(coarsen), "twin_coarsen": int(twin_coarsen),
               "sweep_m": [float(S) for S in sweep], "mean_interval_width_m": float(widths.mean()),
               "runs": len(runs), "runs_wall_time_s": wall}
    return {"rows": rows, "summary": summary,
            "curves": [{"kind": k, "S": float(S), "m": c[0].tolist(), "x": c[1].tolist()}
                       for (_, S, k), c in zip(runs, curves, strict=True)]}
