"""Fig. 6: steady c_s along the drum centre line, with reference data and the ensemble band if
any."""

import json

from granseg import config
from granseg.plotting import drum, profiles, save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
ds = profiles.open_concentration(sm.input.concentration[0])
reference = profiles.read_reference(sm.input.reference[0]) if sm.input.reference else None
band = json.loads(open(sm.input.band[0]).read()) if sm.input.band else None
fig = drum.figure_06(ds, sm.params.radius, reference, band)
save_figure(fig, sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=list(sm.input),
                        outputs=[sm.output.png, sm.output.pdf])
log.info("Fig. 6 written (reference: %s)", reference[2] if reference else "not available")
