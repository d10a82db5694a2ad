"""Table 1: the FEM mesh-study rows of every scene in one CSV."""

from granseg import config, io
from granseg.plotting.fem import TABLE_01_FIELDS, read_table

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
rows = [r for path in sm.input.rows for r in read_table(path)]
io.write_csv(rows, sm.output.table, columns=TABLE_01_FIELDS)
config.write_run_record(sm.output.record, params={}, inputs=sm.input.rows,
                        outputs=[sm.output.table])
log.info("Table 1: %d rows", len(rows))
