"""Fig. 7: centre-line profiles for the sweeps of D and S."""

from granseg import config
from granseg.plotting import drum, profiles, save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = sm.params
sweep_D = [(v, profiles.open_concentration(f)) for v, f in zip(p.D, sm.input.sweep_D, strict=True)]
sweep_S = [(v, profiles.open_concentration(f)) for v, f in zip(p.S, sm.input.sweep_S, strict=True)]
fig = drum.figure_07(sweep_D, sweep_S, p.radius)
save_figure(fig, sm.output.png, sm.output.pdf, dpi=p.dpi)
config.write_run_record(sm.output.record, params=dict(p), inputs=list(sm.input),
                        outputs=[sm.output.png, sm.output.pdf])
log.info("Fig. 7 written")
