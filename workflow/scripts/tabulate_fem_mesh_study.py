"""Table 1 rows of a drum: FEM mesh study (element count, surface-velocity difference to the
next finer level, wall time per level)."""

from granseg import config, io
from granseg.fem import drum, drum_calibration
from granseg.plotting.fem import TABLE_01_FIELDS
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
eta_files = list(sm.input.viscosity_min)  # eta_min of calibrate_viscosity_floor, if any
params = drum.params_from_config(
    p["scene"], **drum_calibration.calibrated_overrides(p["overrides"], eta_files))
study = drum.mesh_study(params, p["mesh_levels"], n_points=p["points"],
                        progress=Progress(log.info))
rows = []
for r in study["levels"]:
    d = r["difference_to_finer"]
    rows.append({"scene": sm.wildcards.scene, "element_size_m": r["size_surface_m"],
                 "elements": r["elements"], "wall_time_s": r["wall_time_s"],
                 "difference_to_finer": "" if d is None else d,
                 "compared": f"streamwise surface velocity at {p['points']} stations",
                 "delta0_m": r["delta0_m"], "discharge_rate_kg_s": ""})
    log.info("level %s", rows[-1])
io.write_csv(rows, sm.output.table, columns=TABLE_01_FIELDS)
config.write_run_record(sm.output.record, params={**p, "metric": study["metric"]},
                        inputs=eta_files, outputs=[sm.output.table])
