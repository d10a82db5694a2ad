"""Stability-map figure from results/tables/stability_map.csv."""

from granseg import config
from granseg.plotting import save_figure, studies

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
rows = studies.read_rows(sm.input.table)
save_figure(studies.figure_stability_map(rows), sm.output.png, sm.output.pdf,
            dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=[sm.input.table],
                        outputs=[sm.output.png])
log.info("stability-map figure written from %d rows", len(rows))
