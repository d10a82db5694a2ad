"""Render a FEM table as a figure for the report: Table 1 (mesh study) or a flow summary."""

from granseg import config
from granseg.plotting import fem

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
if sm.params.kind == "table1":
    rows = fem.table_01_rows(fem.read_table(sm.input.table))
    fig = fem.table_figure(rows, fem.TABLE_01_COLUMNS, sm.params.title)
else:
    fig = fem.table_figure(fem.summary_rows(sm.input.table), fem.SUMMARY_COLUMNS,
                           sm.params.title)
for path in (sm.output.png, sm.output.pdf):
    fig.savefig(path, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=[sm.input.table],
                        outputs=[sm.output.png, sm.output.pdf])
log.info("%s rendered", sm.params.kind)
