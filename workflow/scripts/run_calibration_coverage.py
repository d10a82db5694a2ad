"""Coverage of the S posterior's credible interval over synthetic twins at known S on a
coarsened ADS grid (granseg.coverage.coverage_study): a row per twin, and the summary."""

import json

from granseg import config, coverage, io
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
c = p["coverage"]
log.info("%d twins (true S %s m x seeds %s) on the flow grid coarsened %dx, sweep %s m "
         "coarsened %dx", len(c["percolation_length"]) * len(c["seeds"]),
         c["percolation_length"], c["seeds"], c["twin_coarsen"], p["sweep"], c["coarsen"])
r = coverage.coverage_study(
    sm.input.flow, sweep=p["sweep"], truths=c["percolation_length"], seeds=c["seeds"],
    discrepancy_S=p["discrepancy_S"], diffusivity=p["diffusivity"],
    initial_fines=p["initial_fines"], noise=p["noise"], sample_fraction=p["sample_fraction"],
    coarsen=c["coarsen"], twin_coarsen=c["twin_coarsen"], geometry=p["geometry"],
    output_every=p["output_every"], scheme=p["scheme"], posterior=p["posterior"],
    progress=Progress(log.info))
io.write_csv(r["rows"], sm.output.table)
io.write_text(json.dumps(r["summary"], indent=2) + "\n", sm.output.summary)
config.write_run_record(sm.output.record, params=p, inputs=[sm.input.flow],
                        outputs=[sm.output.table, sm.output.summary])
for row in r["rows"]:
    log.info("true S = %.4g m, seed %d: median %.4g m, interval [%.4g, %.4g] m, %s",
             row["true_percolation_length_m"], row["seed"], row["median_m"], row["lower_m"],
             row["upper_m"], "covered" if row["covered"] else "NOT covered")
s = r["summary"]
log.info("coverage of the %g %% interval: %d of %d twins (%.0f %%), discrepancy sigma %.3g",
         100 * s["level"], s["covered"], s["n"], 100 * s["fraction"], s["discrepancy_sigma"])
