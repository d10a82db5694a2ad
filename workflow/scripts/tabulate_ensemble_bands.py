"""Prediction ensembles: pointwise median and band of each case's members
(granseg.uncertainty.bands), the band widths and the coarse grid's effect on the central curve
(mean |x_i/x_f| difference of the central member from the full-grid prediction)."""

import json

import numpy as np

from granseg import config, hopper_ads, io, uncertainty

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = sm.params
e = p.ensemble
n = e["members"]
post = json.loads(open(sm.input.calibration).read())["posterior"]
rows, out = [], {}
for k, case in enumerate(p.cases):
    curves = [hopper_ads.read_curve_csv(f)[:2] for f in sm.input.members[k * n:(k + 1) * n]]
    b = uncertainty.bands(curves, level=e["level"])
    cm, cx, _ = hopper_ads.read_curve_csv(sm.input.central[k])
    fm, fx, _ = hopper_ads.read_curve_csv(sm.input.full[k])
    grid = hopper_ads.mean_abs_difference(cm, cx, fm, fx)
    key = f"{case['scene']}/c{case['c0']:g}"
    out[key] = {**{q: np.asarray(v).tolist() for q, v in b.items()}, "level": e["level"],
                "members": n, "grid_effect": grid, "coarsen": e["coarsen"]}
    i = int(np.argmax(b["width"]))
    rows.append({"scene": case["scene"], "initial_fines": case["c0"], "members": n,
                 "level": e["level"], "mean_band_width": float(np.mean(b["width"])),
                 "max_band_width": float(b["width"][i]), "max_width_at_m": float(b["m"][i]),
                 "grid_effect_central": grid, "coarsen": e["coarsen"],
                 "diffusivity_factor": e["diffusivity_factor"], "seed": e["seed"],
                 "S_median_m": post["median"], "S_lower_m": post["lower"],
                 "S_upper_m": post["upper"]})
    log.info("%s: %d members, mean %g %% band width %.3g of x_i/x_f (max %.3g at M/M_total "
             "%.2f); coarse-grid central curve vs full-grid prediction: mean |diff| %.3g", key,
             n, 100 * e["level"], rows[-1]["mean_band_width"], rows[-1]["max_band_width"],
             rows[-1]["max_width_at_m"], grid)
io.write_csv(rows, sm.output.table)
io.write_text(json.dumps(out, indent=1) + "\n", sm.output.bands)
config.write_run_record(sm.output.record, params=dict(p), inputs=list(sm.input),
                        outputs=[sm.output.table, sm.output.bands])
