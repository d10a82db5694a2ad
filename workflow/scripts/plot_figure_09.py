"""Fig. 9: mean absolute difference of x_i/x_f against the reference vs S, optimum marked."""

import json

from granseg import config
from granseg.plotting import hopper, save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
result = json.loads(open(sm.input.calibration).read())
save_figure(hopper.calibration(result), sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=list(sm.input),
                        outputs=[sm.output.png, sm.output.pdf])
log.info("Fig. 9 written (optimum S = %g m)", result["S_opt"])
