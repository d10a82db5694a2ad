"""Band of the drum's steady centre-line profile over its ensemble (granseg.drum_ensemble):
median and band per depth, the members' D and S, and the grid's effect on the baseline."""

from granseg import config, drum_ensemble, io
from granseg.plotting import profiles

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
R = float(p["radius"])
curves = []
for path in sm.input.members:
    curves.append(drum_ensemble.profile(profiles.open_concentration(path), R))
band = drum_ensemble.centreline_band(curves, level=float(p["ensemble"]["level"]))
effect = drum_ensemble.grid_effect(
    drum_ensemble.profile(profiles.open_concentration(sm.input.central[0]), R),
    drum_ensemble.profile(profiles.open_concentration(sm.input.baseline[0]), R))
rows = [{"delta_over_R0": z, "c_small_median": m, "c_small_lower": lo, "c_small_upper": hi,
         "band_width": w}
        for z, m, lo, hi, w in zip(band["m"], band["median"], band["lower"], band["upper"],
                                   band["width"], strict=True)]
io.write_csv(rows, sm.output.table)
summary = {
    "members": len(curves), "level": p["ensemble"]["level"], "seed": p["ensemble"]["seed"],
    "grid_factor": p["ensemble"]["grid_factor"],
    "priors": {name: f"log-uniform within a factor {p['ensemble'][key]:g}"
               for name, key in (("diffusivity", "diffusivity_factor"),
                                 ("percolation_length", "percolation_factor"))},
    "member_runs": p["members"],
    "band_width_mean": float(band["width"].mean()), "band_width_max": float(band["width"].max()),
    "grid_effect_mean_abs": effect,
    **{k: band[k] for k in ("m", "median", "lower", "upper")},
}
io.write_json(summary, sm.output.band)
config.write_run_record(sm.output.record, params=p, inputs=list(sm.input),
                        outputs=[sm.output.table, sm.output.band])
log.info("drum ensemble: %d members, band width mean %.3g max %.3g, grid effect %.3g",
         len(curves), summary["band_width_mean"], summary["band_width_max"], effect)
