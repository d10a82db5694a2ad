"""S calibration (paper Fig. 9): error of every sweep run against the reference, optimum; with
the synthetic twin, fail unless the optimum is within one sweep step of the twin's S; the
posterior over S (granseg.uncertainty.calibrate), its median and credible interval."""

import json

from granseg import config, hopper_ads, io, uncertainty

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = sm.params
reference = list(sm.input.reference)[0]
rm, rx, header = hopper_ads.read_curve_csv(reference)
errors, models = [], []
for S, f in zip(p.percolation_lengths, sm.input.samples, strict=True):
    m, x, _ = hopper_ads.read_curve_csv(f)
    models.append((m, x))
    errors.append(hopper_ads.mean_abs_difference(m, x, rm, rx))
    log.info("S = %.4g m: mean |x_i/x_f - reference| = %.4g", S, errors[-1])
opt = hopper_ads.calibrate(p.percolation_lengths, errors)
twin = header.get("kind", "").startswith("synthetic")
result = {**opt, "percolation_lengths": list(p.percolation_lengths), "errors": errors,
          "reference": reference, "reference_kind": hopper_ads.reference_kind(header),
          "synthetic_twin": twin}
if twin:
    s_true = float(header["percolation_length_m"])
    result["twin_S"] = s_true
    result["twin_recovered"] = abs(opt["S_opt"] - s_true) <= opt["step"] * (1 + 1e-9)
    if not result["twin_recovered"]:
        raise SystemExit(f"calibration: optimum S = {opt['S_opt']:.4g} m is more than one sweep "
                         f"step ({opt['step']:.3g} m) from the twin's S = {s_true:.4g} m")
q = p.posterior
if twin:  # the twin's noise is the configured one; its grid error is measured at its own S
    noise, disc, shift = p.twin_noise, None, None
    cm, cx, _ = hopper_ads.read_curve_csv(list(sm.input.twin_clean)[0])
    clean = (cm, cx)
else:
    noise = float(header.get("noise_sigma", q["noise"] if q["noise"] is not None else "nan"))
    disc, shift, clean = q["discrepancy"], q["discrepancy_log_S"], None
    if not noise > 0:
        raise SystemExit("calibration: the measured reference states no noise (a '# noise_sigma:'"
                         " line or hopper_segregation.posterior.noise)")
post = uncertainty.calibrate(p.percolation_lengths, models, rm, rx, noise=noise,
                             discrepancy=disc, shift=shift, clean=clean,
                             S_clean=result.get("twin_S"), interpolation=q["interpolation"],
                             prior=q["prior"], n_grid=q["grid_points"], level=q["level"])
result["posterior"] = post
log.info("posterior (%s prior, sigma = %.3g: noise %.3g, discrepancy %.3g, interpolation %.3g;"
         " S-like discrepancy %.3g in log S): median S = %.4g m, %g %% interval [%.4g, %.4g] m",
         post["prior"], post["sigma"], post["noise_sigma"], post["discrepancy_sigma"],
         post["interpolation_sigma"], post["discrepancy_log_S"], post["median"],
         100 * post["level"], post["lower"], post["upper"])
for h in post["holdout"]:
    log.info("interpolation check: S = %.4g m left out, RMS error %.3g (max %.3g)", h["S"],
             h["rms"], h["max"])
io.write_text(json.dumps(result, indent=2) + "\n", sm.output.calibration)
rows = ["percolation_length_m,mean_abs_difference"] + [
    f"{S:.6g},{e:.6g}" for S, e in zip(p.percolation_lengths, errors, strict=True)]
io.write_text("\n".join(rows) + "\n", sm.output.table)
config.write_run_record(sm.output.record, params=dict(p), inputs=list(sm.input),
                        outputs=[sm.output.calibration, sm.output.table])
log.info("optimum S = %.4g m (error %.4g)", opt["S_opt"], opt["error_opt"])
