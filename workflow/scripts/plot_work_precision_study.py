"""Work-precision figure from the ADS and FEM study tables."""

from granseg import config
from granseg.plotting import save_figure, studies

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
fig = studies.figure_work_precision(studies.read_rows(sm.input.ads),
                                    studies.read_rows(sm.input.fem))
save_figure(fig, sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params),
                        inputs=[sm.input.ads, sm.input.fem], outputs=[sm.output.png])
log.info("work-precision figure written")
