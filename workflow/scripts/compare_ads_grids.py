"""ADS grid study: grid dependence of the steady drum centre-line profile."""

from granseg import config, io
from granseg.plotting import profiles

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
datasets = [profiles.open_concentration(f) for f in sm.input.concentration]
rows = profiles.grid_dependence(datasets, sm.params.grid_factors, sm.params.radius)
io.write_csv(rows, sm.output.table)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=sm.input.concentration,
                        outputs=[sm.output.table])
log.info("grid study: %s", rows)
