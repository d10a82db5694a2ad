"""Run the FEM discharge of a hopper (settle, open the outlet, quasi-static stages) and store it."""

from granseg import config
from granseg.fem import hopper
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
cfg = hopper.HopperConfig(**sm.params.hopper)
log.info("discharge of %s with %s", sm.wildcards.scene, cfg)
mesh = hopper.read_mesh(sm.input.mesh, cfg)  # written by generate_hopper_mesh
res = hopper.run_discharge(cfg, log=log.info, progress=Progress(log.info, every=0.02), mesh=mesh)
hopper.save_result(res, sm.output.run)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=[sm.input.mesh],
                        outputs=[sm.output.run])
log.info("discharge run stored in %s", sm.output.run)
