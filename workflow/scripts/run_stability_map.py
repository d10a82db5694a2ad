"""The stability map table: the ADS and FEM parts in one CSV."""

from granseg import config
from granseg.studies import common

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
rows = [r for path in sm.input.parts for r in common.read_csv(path)]
common.write_csv(rows, sm.output.table)
config.write_run_record(sm.output.record, params={}, inputs=list(sm.input.parts),
                        outputs=[sm.output.table])
log.info("%d stability-map rows written", len(rows))
