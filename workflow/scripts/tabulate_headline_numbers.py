"""The run's headline numbers (granseg.headline.collect) as one CSV with units and sources."""

from granseg import config, headline, io

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
rows = headline.collect(sm.input.summaries, root=sm.params.results)
io.write_csv(rows, sm.output.table, columns=headline.COLUMNS)
config.write_run_record(sm.output.record, params=dict(sm.params),
                        inputs=list(sm.input.summaries), outputs=[sm.output.table])
log.info("%d headline numbers from %d files", len(rows), len(sm.input.summaries))
