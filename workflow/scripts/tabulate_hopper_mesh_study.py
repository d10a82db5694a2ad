"""Table 1 rows of a hopper: FEM mesh study of the open-outlet flow (element count, outlet-speed
difference to the next finer level, wall time per level; granseg.studies.mesh_convergence)."""

from granseg import config, io
from granseg.fem import hopper
from granseg.plotting.fem import TABLE_01_FIELDS
from granseg.progress import Progress
from granseg.studies import mesh_convergence as mc

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
cfg = hopper.HopperConfig(**sm.params.hopper)
study = mc.hopper_mesh_study(cfg, sm.params.mesh_levels, progress=Progress(log.info))
rows = mc.table1_rows(study, sm.wildcards.scene)
for r in rows:
    log.info("level %s", r)
io.write_csv(rows, sm.output.table, columns=TABLE_01_FIELDS)
config.write_run_record(sm.output.record, params={**dict(sm.params), "metric": study["metric"]},
                        outputs=[sm.output.table])
