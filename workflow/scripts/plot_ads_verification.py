"""ADS verification figure from results/verification/ads.csv."""

from granseg import config
from granseg.plotting import save_figure, verification

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
rows = verification.read_table(sm.input.table)
fig = verification.figure_verification(rows)
save_figure(fig, sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=[sm.input.table],
                        outputs=[sm.output.png, sm.output.pdf])
log.info("verification figure written from %d rows", len(rows))
