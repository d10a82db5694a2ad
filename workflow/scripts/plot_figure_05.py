"""Fig. 5: snapshots of c_s in the drum."""

from granseg import config
from granseg.plotting import drum, profiles, save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
ds = profiles.open_concentration(sm.input.concentration[0])
fig = drum.figure_05(ds, sm.params.times, sm.params.radius)
save_figure(fig, sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=sm.input.concentration,
                        outputs=[sm.output.png, sm.output.pdf])
log.info("Fig. 5 written")
