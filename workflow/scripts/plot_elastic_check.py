"""Figure of the elastic-constants and dilatancy check."""

from granseg import config
from granseg.plotting import elastic

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
fig = elastic.figure_elastic_check(elastic.read_check(sm.input.check))
for path in (sm.output.png, sm.output.pdf):
    fig.savefig(path, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=[sm.input.check],
                        outputs=[sm.output.png, sm.output.pdf])
log.info("elastic check figure written")
