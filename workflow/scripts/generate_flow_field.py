"""Write the analytic thin-layer (lens) drum flow field on the ADS grid."""

from granseg import config, io
from granseg.flows import analytic

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
ds = analytic.lens_drum(
    radius=p["radius"], delta0=p["delta0"], omega=p["omega"], nx=p["nx"], ny=p["ny"]
)
io.write_netcdf(ds, sm.output.flow)
config.write_run_record(sm.output.record, params=p, outputs=[sm.output.flow])
log.info("lens flow field %s written with %s", sm.output.flow, p)
