"""Table 1 rows of a hopper: FEM mesh study of the open-outlet flow (element count, outlet-speed
difference to the next finer level, wall time per level)."""

from granseg import config, io
from granseg.fem import hopper
from granseg.plotting.fem import TABLE_01_FIELDS
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
cfg = hopper.HopperConfig(**sm.params.hopper)
study = hopper.mesh_study(cfg, sizes=tuple(sorted(sm.params.mesh_levels, reverse=True)),
                          progress=Progress(log.info))
rows = []
for r in study["levels"]:
    rows.append({"scene": sm.wildcards.scene, "element_size_m": r["mesh_size_m"],
                 "elements": r["elements"], "wall_time_s": r["wall_time_s"],
                 "difference_to_finer": r.get("difference_to_next", ""),
                 "compared": f"downward speed at {study['points']} points across the outlet",
                 "delta0_m": "", "discharge_rate_kg_s": r["discharge_rate_kg_s"]})
    log.info("level %s", rows[-1])
io.write_csv(rows, sm.output.table, columns=TABLE_01_FIELDS)
config.write_run_record(sm.output.record, params=dict(sm.params), outputs=[sm.output.table])
