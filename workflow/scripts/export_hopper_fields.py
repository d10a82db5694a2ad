"""Export a stored hopper discharge run: contract file, summary.json, discharge.csv, native."""

from granseg import config
from granseg.fem import hopper

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
res = hopper.load_result(sm.input.run)
summary = hopper.write_outputs(res, sm.output.flow, sm.wildcards.scene)
config.write_run_record(sm.output.record, params={}, inputs=[sm.input.run],
                        outputs=[sm.output.flow, sm.output.summary, sm.output.discharge])
log.info("hopper export %s: %s", sm.output.flow, summary)
