"""Run the ADS verification cases (constant D, then D fields): errors, observed orders, mass
errors and wall times."""

from granseg import config, io
from granseg.ads import verification
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
# the diffusivity-field cases (finite-volume schemes) after the constant-D cases of every scheme
constant, field = Progress(log.info).parts([3, 1], ["constant D", "D field"])
rows = (verification.run_cases(quick=sm.params.quick, progress=constant)
        + verification.run_field_cases(quick=sm.params.quick, progress=field))
io.write_csv(rows, sm.output.table, columns=verification.COLUMNS)
config.write_run_record(sm.output.record, params=dict(sm.params), outputs=[sm.output.table])
log.info("%d verification rows written to %s", len(rows), sm.output.table)
