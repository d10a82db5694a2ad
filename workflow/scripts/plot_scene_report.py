"""One-page report of a scene: geometry, flow, segregation, parameters, errors and times."""

from granseg import config
from granseg.plotting import save_figure, scene_report

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
fig = scene_report.page(p["page"]["kind"], dict(sm.input), p["page"])
save_figure(fig, sm.output.png, sm.output.pdf, dpi=p["dpi"])
config.write_run_record(sm.output.record, params=p, inputs=list(sm.input),
                        outputs=[sm.output.png, sm.output.pdf])
log.info("report of %s written to %s", p["page"]["name"], sm.output.png)
