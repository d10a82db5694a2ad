"""Table 1 rows of a drum: FEM mesh study (element count, surface-velocity difference to the
next finer level, wall time per level; granseg.studies.mesh_convergence)."""

from granseg import config, io
from granseg.fem import drum, drum_calibration
from granseg.plotting.fem import TABLE_01_FIELDS
from granseg.progress import Progress
from granseg.studies import mesh_convergence as mc

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
eta_files = list(sm.input.viscosity_min)  # eta_min of calibrate_viscosity_floor, if any
params = drum.params_from_config(
    p["scene"], **drum_calibration.calibrated_overrides(p["overrides"], eta_files))
study = mc.drum_mesh_study(params, p["mesh_levels"], n_points=p["points"],
                           progress=Progress(log.info))
rows = mc.table1_rows(study, sm.wildcards.scene)
for r in rows:
    log.info("level %s", r)
io.write_csv(rows, sm.output.table, columns=TABLE_01_FIELDS)
config.write_run_record(sm.output.record, params={**p, "metric": study["metric"]},
                        inputs=eta_files, outputs=[sm.output.table])
