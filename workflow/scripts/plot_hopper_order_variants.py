"""Companion of Fig. 10: x_i/x_f vs M/M_total of every hopper order variant, the paper's model
and the best match to "large particles are discharged first" highlighted (from the variants'
order files, which carry their sample curves)."""

import json

from granseg import config, hopper_variants
from granseg.plotting import hopper_variants as plot
from granseg.plotting import save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
rows = [json.loads(open(f).read()) for f in sm.input.rows]
ref = sm.params.reference
best = hopper_variants.best_match(rows, ref)
titles = {s: f"{s}: paper's model ({ref}); closest to coarse first: {best.get(s) or 'none'}"
          for s in sm.params.scenes}
fig = plot.figure_order_variants(rows, sm.params.scenes, ref, best, titles)
save_figure(fig, sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params={**dict(sm.params), "best_match": best},
                        inputs=list(sm.input.rows), outputs=[sm.output.png, sm.output.pdf])
log.info("best match to 'large first' per scene: %s", best)
