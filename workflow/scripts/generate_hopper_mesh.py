"""Write the mesh the FEM discharge of a hopper starts from (the initial fill): .npz (lossless,
the discharge reads it), .vtu (to view) and its .json record."""

from granseg import config
from granseg.fem import hopper

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
cfg = hopper.HopperConfig(**sm.params.hopper)
hopper.write_mesh(cfg, sm.output.vtu)
log.info("starting hopper mesh %s (size %g m)", sm.output.mesh, cfg.mesh_size)
