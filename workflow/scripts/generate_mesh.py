"""Write the starting FEM mesh of a scene (the solve remeshes as the free surface moves)."""

import json

from granseg import config, io
from granseg.fem import drum

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
params = drum.params_from_config(p["scene"], **p["overrides"])
info = drum.write_initial_mesh(params, sm.output.mesh)
io.write_text(json.dumps({"scene": sm.wildcards.scene, **info,
                          "size_surface_m": params.size_surface}, indent=2) + "\n",
              sm.output.info)
log.info("initial mesh %s: %s", sm.output.mesh, info)
