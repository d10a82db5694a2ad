"""Table 1: FEM mesh study of the drum (element count, surface-velocity difference to the next
finer level, wall time per level)."""

from granseg import config, io
from granseg.fem import drum

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0])
p = dict(sm.params)
params = drum.params_from_config(p["scene"], **p["overrides"])
study = drum.mesh_study(params, p["mesh_levels"], n_points=p["points"])
rows = [{"scene": "drum", **{k: v for k, v in r.items() if k != "u_s_m_s"}}
        for r in study["levels"]]
for r in rows:
    r["difference_to_finer"] = "" if r["difference_to_finer"] is None else r["difference_to_finer"]
    log.info("level %s", r)
io.write_csv(rows, sm.output.table, columns=[
    "scene", "size_surface_m", "elements", "wall_time_s", "delta0_m", "difference_to_finer"])
config.write_run_record(sm.output.record, params={**p, "metric": study["metric"]},
                        outputs=[sm.output.table])
