"""Write the mesh the FEM drum solve starts from: .npz (lossless, the solve reads it), .vtu (to
view) and its .json record (the solve moves and remeshes it as the free surface evolves)."""

import json

from granseg import config, io
from granseg.fem import drum

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
params = drum.params_from_config(p["scene"], **p["overrides"])
info = drum.write_initial_mesh(params, sm.output.vtu, sm.output.mesh)
io.write_text(json.dumps({"scene": sm.wildcards.scene, **info}, indent=2) + "\n",
              sm.output.info)
log.info("starting mesh %s: %s", sm.output.mesh, info)
