"""Drum runs table: per run, D, S, grid and the key numbers of its steady centre-line profile."""

from granseg import config, io
from granseg.plotting import profiles

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
rows = []
for (label, run), path in zip(sm.params.runs.items(), sm.input.concentration, strict=True):
    summary = profiles.run_summary(profiles.open_concentration(path), sm.params.radius)
    rows.append({"run": label, **run, **summary})
io.write_csv(rows, sm.output.table)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=sm.input.concentration,
                        outputs=[sm.output.table])
log.info("%d drum runs tabulated", len(rows))
