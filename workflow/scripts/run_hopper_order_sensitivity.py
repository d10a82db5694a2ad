"""Which excess leaves a hopper first over a grid of S and D: one ADS discharge per pair
(granseg.hopper_ads.order_sensitivity), a CSV row each."""

from granseg import config, hopper_ads, io
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
g = p["grid"]
log.info("%d runs: S = %s m, D = %s m2/s, x_f = %g, %s balance",
         len(g["percolation_length"]) * len(g["diffusivity"]), g["percolation_length"],
         g["diffusivity"], g["initial_fines"], p["geometry"])
rows = hopper_ads.order_sensitivity(
    sm.input.flow, g["percolation_length"], g["diffusivity"], initial_fines=g["initial_fines"],
    geometry=p["geometry"], output_every=p["output_every"], scheme=p["scheme"],
    progress=Progress(log.info))
io.write_csv(rows, sm.output.table)
config.write_run_record(sm.output.record, params=p, inputs=[sm.input.flow],
                        outputs=[sm.output.table])
for r in rows:
    log.info("S = %.3g m, D = %.3g m2/s: excess-weighted mean M/M_total fines %.3f, coarse %.3f "
             "(%s first), %.0f s", r["percolation_length_m"], r["diffusivity_m2_per_s"],
             r["fines_excess_mean_m"], r["coarse_excess_mean_m"], r["first"], r["wall_time_s"])
log.info("%d of %d runs leave the fines excess first", sum(r["first"] == "fines" for r in rows),
         len(rows))
