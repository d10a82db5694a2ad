"""Effect of E, nu and the dilation angle on the stored FEM drum flow (granseg.fem.elastic)."""

import json

from granseg import config
from granseg.fem import elastic
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
log.info("checking %s with material %s and settings %s", sm.input.native, p["material"],
         p["settings"])
result = elastic.run_check(sm.input.native, sm.input.summary, p["material"], p["settings"],
                           progress=Progress(log.info))
elastic.write_check(result, sm.output.check)
config.write_run_record(sm.output.record, params=p, inputs=[sm.input.native, sm.input.summary],
                        outputs=[sm.output.check])
resolve = result.get("drum")  # the re-solves of the stored drum flow, by case
log.info("velocity change: %s", json.dumps({k: v["velocity_change"]
                                            for k, v in resolve["cases"].items()}))
log.info("layer: De_max %.3g, steady difference %.3g", result["layer"]["deborah_max"],
         result["layer"]["steady_difference_max_rel"])
