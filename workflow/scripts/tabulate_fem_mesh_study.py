"""Table 1 rows of a drum: FEM mesh study (element count, surface-velocity difference to the
next finer level, wall time per level; granseg.studies.mesh_convergence)."""

from granseg import config, io
from granseg.fem import drum
from granseg.plotting.fem import TABLE_01_FIELDS
from granseg.progress import Progress
from granseg.studies import mesh_convergence as mc

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
params = drum.params_from_config(p["scene"], **p["overrides"])
study = mc.drum_mesh_study(params, p["mesh_levels"], n_points=p["points"],
                           progress=Progress(log.info))
rows = mc.table1_rows(study, sm.wildcards.scene)
for r in rows:
    log.info("level %s", r)
io.write_csv(rows, sm.output.table, columns=TABLE_01_FIELDS)
config.write_run_record(sm.output.record, params={**p, "metric": study["metric"]},
                        outputs=[sm.output.table])
