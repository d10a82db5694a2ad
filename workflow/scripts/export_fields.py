"""Interpolate a solved FEM flow (native mesh + summary.json) onto an ADS grid as the contract
NetCDF file."""

from granseg import config
from granseg.fem import drum

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
drum.export_fields(sm.input.native, sm.input.summary, sm.output.flow,
                   grid_spacing=p["grid_spacing"])
config.write_run_record(sm.output.record, params=p, inputs=[sm.input.native, sm.input.summary],
                        outputs=[sm.output.flow])
log.info("FEM flow exported to %s with cell size %g m", sm.output.flow, p["grid_spacing"])
