"""Run the ADS solver in a flow field with the parameters of one run."""

import granseg.ads as ads
from granseg import config
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
options = {k: p[k] for k in ("scheme", "dt", "steady_tol", "steady_solver") if p[k] is not None}
ads.run(
    sm.input.flow, sm.output.concentration, diffusivity=p["diffusivity"],
    percolation_length=p["percolation_length"], initial_fines=p["initial_fines"],
    t_end=p["t_end"], output_times=p["output_times"], **options,
    progress=Progress(log.info),
)
config.write_run_record(
    sm.output.record, params=p, inputs=[sm.input.flow], outputs=[sm.output.concentration]
)
log.info("ADS run written to %s", sm.output.concentration)
