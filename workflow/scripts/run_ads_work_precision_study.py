"""ADS work-precision study: every scheme on exact-solution cases and on the lens drum."""

from granseg import config
from granseg.progress import Progress
from granseg.studies import common, work_precision

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
schemes = common.scheme_names() if p["include_numpy"] else [
    s for s in common.scheme_names() if s != "liu-lax-wendroff-numpy"]
progress = Progress(log.info)
exact, drum = progress.parts([1, 2], ["exact solutions", "lens drum"])
rows = work_precision.ads_exact_rows(p["exact_grids"], schemes, progress=exact)
log.info("exact-solution cases: %d rows", len(rows))
rows += work_precision.ads_drum_rows(
    p["drum_grids"], p["drum_reference_grid"], schemes, radius=p["radius"],
    delta0=p["delta0"], omega=p["omega"], diffusivity=p["diffusivity"],
    percolation_length=p["percolation_length"], initial_fines=p["initial_fines"],
    t_end=p["drum_t_end"], progress=drum)
common.write_csv(rows, sm.output.table)
ratios = work_precision.ratio_rows(rows)
common.write_csv(ratios, sm.output.ratio)
for r in ratios:
    log.info("equal %s, reference %s: error ratio %s min %.3g median %.3g max %.3g",
             r["time"], r["reference"], r["scheme"], r["ratio_min"], r["ratio_median"],
             r["ratio_max"])
config.write_run_record(sm.output.record, params=p, outputs=[sm.output.table, sm.output.ratio])
