"""FEM work-precision study: the drum over mesh levels, and the ADS profile on each export."""

from granseg import config
from granseg.fem import drum
from granseg.progress import Progress
from granseg.studies import common, work_precision

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
base = drum.params_from_config(p["scene"], kinematic_tol=p["kinematic_tol"])
seg = p["scene"]["segregation"]
rows, _ = work_precision.fem_levels(
    p["sizes"], base=base, grid_spacing=p["grid_spacing"], diffusivity=seg["diffusivity"],
    percolation_length=seg["percolation_length"], initial_fines=seg["initial_fines"],
    steady_tol=p["steady_tol"], progress=Progress(log.info))
common.write_csv(rows, sm.output.table)
for r in rows:
    log.info("h = %g m: %d elements, %.1f s, Table 1 %.3g, L2 %.3g, profile %.3g",
             r["resolution"], r["elements"], r["wall_time_s"], r["error"],
             r["velocity_l2_rel"], r["profile_error"])
config.write_run_record(sm.output.record, params=p, outputs=[sm.output.table])
