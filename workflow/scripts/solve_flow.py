"""Solve the steady FEM drum flow; write the native mesh + nodal fields, summary.json and the
surface velocity profile of Fig. 4."""

import json

from granseg import config
from granseg.fem import drum, drum_calibration
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
# eta_min from calibrate_viscosity_floor when the scene calibrates it
eta_files = list(sm.input.viscosity_min)
params = drum.params_from_config(
    p["scene"], **drum_calibration.calibrated_overrides(p["overrides"], eta_files))
log.info("solving %s with %s", sm.wildcards.scene, params)
mesh = drum.read_initial_mesh(sm.input.mesh)  # written by generate_mesh
sol = drum.solve_drum(params, progress=Progress(log.info), initial_mesh=mesh)
summary = drum.write_outputs(sol, native_path=sm.output.native, summary_path=sm.output.summary)
drum.write_figure4(sol, sm.output.profile, delta0_reference=p["delta0_reference"])
config.write_run_record(sm.output.record, params=p, inputs=[sm.input.mesh, *eta_files],
                        outputs=[sm.output.native, sm.output.summary, sm.output.profile])
log.info("summary: %s", json.dumps({k: summary[k] for k in (
    "delta0_m", "repose_angle_deg", "kinematic_residual", "area_error", "elements",
    "wall_time_s")}))
