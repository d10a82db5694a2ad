"""Collect the hopper order-variant rows into results/tables/hopper_order_variants.csv."""

import json

from granseg import config, hopper_variants

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
rows = [json.loads(open(f).read()) for f in sm.input.rows]
hopper_variants.write_table(rows, sm.output.table)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=list(sm.input.rows),
                        outputs=[sm.output.table])
for r in rows:
    log.info("%s %s: %s first (fines %.3f, coarse %.3f), balance %.2e", r["scene"],
             r["variant"], r["first"], r["fines_excess_mean_m"], r["coarse_excess_mean_m"],
             r["fines_relative_change"])
