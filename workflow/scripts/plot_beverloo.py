"""Discharge rate of each hopper's FEM flow against the outlet diameter, with Beverloo's law."""

import json

from granseg import config
from granseg.plotting import fem, save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
studies = []
for path in sm.input.studies:
    with open(path) as f:
        studies.append(json.load(f))
fig = fem.beverloo_figure(studies)
save_figure(fig, sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=list(sm.input.studies),
                        outputs=[sm.output.png, sm.output.pdf])
log.info("Beverloo figure written")
