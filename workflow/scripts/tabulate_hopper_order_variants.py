"""Collect the hopper order-variant rows into results/tables/hopper_order_variants.csv, with the
flow diagnosis's surface-slope measure per scene, the species balance check and the best match
to the paper's order (granseg.hopper_variants.table_rows)."""

import json

from granseg import config, hopper_variants

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
rows = [json.loads(open(f).read()) for f in sm.input.rows]
diagnosis = json.loads(open(sm.input.diagnosis).read())
rows = hopper_variants.table_rows(rows, diagnosis, sm.params.reference)
hopper_variants.write_table(rows, sm.output.table)
config.write_run_record(sm.output.record, params=dict(sm.params),
                        inputs=[*sm.input.rows, sm.input.diagnosis], outputs=[sm.output.table])
for r in rows:
    log.info("%s %s: %s first (fines %.3f, coarse %.3f)%s; balance fines %.2e, coarse %.2e%s",
             r["scene"], r["variant"], r["first"], r["fines_excess_mean_m"],
             r["coarse_excess_mean_m"], ", best match" if r["best_match"] else "",
             r["fines_relative_change"], r["coarse_relative_change"],
             "" if r["species_conserved"] else
             f" NOT conserved to {hopper_variants.CONSERVATION_TOL:g}")
