"""Find the drum's viscosity floor eta_min whose FEM delta0 matches the DEM's; write the JSON
and the delta0(eta_min) figure."""

import json

from granseg import config
from granseg import io as gio
from granseg.fem import drum, drum_calibration
from granseg.plotting import drum_calibration as plot
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
params = drum.params_from_config(p["scene"], **p["overrides"])
settings = drum_calibration.settings_from_config(p["settings"], p["target"],
                                                 params.warm_start_size)
log.info("calibrating eta_min of %s: %s", sm.wildcards.scene, settings)
cal = drum_calibration.calibrate_viscosity_floor(params, settings, progress=Progress(log.info))
gio.write_text(json.dumps(cal, indent=2) + "\n", sm.output.calibration)
fig = plot.figure_calibration(cal)
for path in (sm.output.png, sm.output.pdf):
    fig.savefig(path, dpi=p["dpi"])
config.write_run_record(sm.output.record, params=p, inputs=[],
                        outputs=[sm.output.calibration, sm.output.png, sm.output.pdf])
log.info("eta_min = %.5g Pa s, delta0 = %.4g mm (%+.2f %%), %d coarse + %d fine solves, %.0f s",
         cal["viscosity_min_Pa_s"], cal["delta0_m"] * 1e3, cal["relative_error"] * 100,
         cal["coarse_solves"], cal["fine_solves"], cal["wall_time_s"])
if not cal["converged"]:
    log.warning("eta_min calibration did not reach rtol = %g: delta0 %+.2f %% off the target "
                "(eta_min bounds %s Pa s); the run uses the closest eta_min found",
                settings.rtol, cal["relative_error"] * 100, settings.bounds)
