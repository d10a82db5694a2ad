"""Which excess leaves a hopper first over a grid of S and D: the rows of the grid's runs
(rule run_hopper_order_pair, one job per pair, granseg.hopper_ads.order_run) gathered in the
grid's order (granseg.hopper_ads.order_pairs) into one CSV, a row each."""

import json

from granseg import config, hopper_ads, io

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
g = p["grid"]
pairs = hopper_ads.order_pairs(g["percolation_length"], g["diffusivity"])
log.info("%d runs: S = %s m, D = %s m2/s, x_f = %g, %s balance", len(pairs),
         g["percolation_length"], g["diffusivity"], g["initial_fines"], p["geometry"])
rows = [json.loads(open(f).read()) for f in sm.input.rows]
for (S, D), r in zip(pairs, rows, strict=True):  # the runs belong to the grid, in its order
    if (r["percolation_length_m"], r["diffusivity_m2_per_s"]) != (S, D):
        raise RuntimeError(f"order-sensitivity row of S = {r['percolation_length_m']!r}, "
                           f"D = {r['diffusivity_m2_per_s']!r} where the grid has ({S!r}, {D!r})")
io.write_csv(rows, sm.output.table)
config.write_run_record(sm.output.record, params=p, inputs=[sm.input.flow],
                        outputs=[sm.output.table])
for r in rows:
    log.info("S = %.3g m, D = %.3g m2/s: excess-weighted mean M/M_total fines %.3f, coarse %.3f "
             "(%s first), %.0f s", r["percolation_length_m"], r["diffusivity_m2_per_s"],
             r["fines_excess_mean_m"], r["coarse_excess_mean_m"], r["first"], r["wall_time_s"])
log.info("%d of %d runs leave the fines excess first", sum(r["first"] == "fines" for r in rows),
         len(rows))
