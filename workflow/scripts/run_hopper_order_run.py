"""One run of the order-sensitivity grid (granseg.hopper_ads.order_run): the (S, D) pair of
this job, its row of the grid's table as JSON for rule tabulate_hopper_order_sensitivity."""

import json

from granseg import config, hopper_ads, io
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
S, D = p["pair"]
log.info("run %s: S = %.3g m, D = %.3g m2/s, x_f = %g, %s balance", sm.wildcards.k, S, D,
         p["initial_fines"], p["geometry"])
row = hopper_ads.order_run(
    sm.input.flow, S, D, initial_fines=p["initial_fines"], geometry=p["geometry"],
    output_every=p["output_every"], scheme=p["scheme"], progress=Progress(log.info),
    projection=sm.input.projection)
io.write_text(json.dumps(row, indent=1) + "\n", sm.output.row)
log.info("%s excess first: mean M/M_total fines %.3f, coarse %.3f, %.0f s", row["first"],
         row["fines_excess_mean_m"], row["coarse_excess_mean_m"], row["wall_time_s"])
