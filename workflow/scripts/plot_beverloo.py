"""Discharge rate of each hopper's FEM flow against the outlet diameter, with Beverloo's law and
the hopper correlations (orifice Froude numbers), and the rate ratio between the hoppers."""

import json

from granseg import config, discharge, io
from granseg.plotting import fem, save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
studies = []
for path in sm.input.studies:
    with open(path) as f:
        studies.append(json.load(f))
ratios = discharge.compare_rates(studies)
io.write_text(json.dumps({"rate_ratios": ratios, "sources": discharge.SOURCES}, indent=2),
              sm.output.ratios)
for r in ratios:
    log.info("W(%g deg) / W(%g deg) = %s, correlations %s", *r["half_angles_deg"],
             [round(x, 3) for x in r["model_ratio"]], r["correlations"]["range"])
fig = fem.beverloo_figure(studies, ratios)
save_figure(fig, sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=list(sm.input.studies),
                        outputs=[sm.output.png, sm.output.pdf, sm.output.ratios])
log.info("Beverloo figure written")
