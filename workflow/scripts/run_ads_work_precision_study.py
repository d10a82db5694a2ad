"""ADS work-precision study: every scheme on exact-solution cases and on the lens drum."""

from granseg import config
from granseg.progress import Progress
from granseg.studies import common, work_precision

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
schemes = common.scheme_names() if p["include_numpy"] else [
    s for s in common.scheme_names() if s != "liu-lax-wendroff-numpy"]
# the exact-solution runs the ADS verification made (same cases, grids, schemes) are read
# from its table, with the times it measured; the others run here
measured = work_precision.verification_runs(common.read_csv(sm.input.verification))
progress = Progress(log.info)
exact, drum = progress.parts(
    [work_precision.ads_exact_cost(p["exact_grids"], schemes, measured),
     work_precision.ads_drum_cost(p["drum_grids"], p["drum_reference_grid"], schemes)],
    ["exact solutions", "lens drum"])
rows = work_precision.ads_exact_rows(p["exact_grids"], schemes, progress=exact,
                                     measured=measured)
log.info("exact-solution cases: %d rows, %d of them timed by the ADS verification", len(rows),
         sum(r["timed_by"] == "ADS verification" for r in rows))
rows += work_precision.ads_drum_rows(
    p["drum_grids"], p["drum_reference_grid"], schemes, radius=p["radius"],
    delta0=p["delta0"], omega=p["omega"], diffusivity=p["diffusivity"],
    percolation_length=p["percolation_length"], initial_fines=p["initial_fines"],
    t_end=p["drum_t_end"], progress=drum, timing_processes=p["drum_timing_processes"])
common.write_csv(rows, sm.output.table)
ratios = work_precision.ratio_rows(rows)
common.write_csv(ratios, sm.output.ratio)
for r in ratios:
    log.info("equal %s, reference %s: error ratio %s min %.3g median %.3g max %.3g",
             r["time"], r["reference"], r["scheme"], r["ratio_min"], r["ratio_median"],
             r["ratio_max"])
config.write_run_record(sm.output.record, params=p, inputs=[sm.input.verification],
                        outputs=[sm.output.table, sm.output.ratio])
