"""Fig. 4: streamwise surface velocity of the drum, FEM against the lens model."""

import json
from pathlib import Path

from granseg import config
from granseg.plotting import fem

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
data = fem.read_surface_velocity(sm.input.profile)
# the eta_min the run used (configured or calibrated), from its summary
eta_min = json.loads(Path(sm.input.summary).read_text())["parameters"]["viscosity_min"]
fig = fem.figure_04(data, eta_min=eta_min)
for path in (sm.output.png, sm.output.pdf):
    fig.savefig(path, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params={**dict(sm.params), "eta_min": eta_min},
                        inputs=[sm.input.profile, sm.input.summary],
                        outputs=[sm.output.png, sm.output.pdf])
log.info("Fig. 4 written")
