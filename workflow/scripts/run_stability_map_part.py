"""Stability map, one part (ADS or FEM cases): each row one run."""

from granseg import config
from granseg.progress import Progress
from granseg.studies import common, stability

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
if p["part"] == "ads":
    rows = stability.ads_rows(**p["options"], progress=Progress(log.info))
else:
    rows = stability.fem_rows(**p["options"], progress=Progress(log.info))
common.write_csv(rows, sm.output.table)
for r in rows:
    log.info("%s %s=%s %s: %s %s", r["case"], r["parameter"], r["value"], r["scheme"],
             r["failure_mode"] or "ok", r["message"][:120])
config.write_run_record(sm.output.record, params=p, outputs=[sm.output.table])
