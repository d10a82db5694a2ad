"""Axisymmetric (r-weighted) vs planar (paper) balance: x_i/x_f curves and their difference."""

from granseg import config, hopper_ads, io
from granseg.plotting import hopper, save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
files = iter(sm.input.samples)
pairs = []
for scene in sm.params.runs:
    axi = hopper_ads.read_curve_csv(next(files))[:2]
    pla = hopper_ads.read_curve_csv(next(files))[:2]
    pairs.append((scene, axi, pla))
fig, rows = hopper.geometry_comparison(pairs)
save_figure(fig, sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
lines = ["scene,samples,mean_abs_difference,max_abs_difference"] + [
    f"{r['scene']},{r['samples']},{r['mean_abs_difference']:.6g},{r['max_abs_difference']:.6g}"
    for r in rows]
io.write_text("\n".join(lines) + "\n", sm.output.table)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=list(sm.input),
                        outputs=[sm.output.png, sm.output.pdf, sm.output.table])
log.info("geometry comparison: %s", rows)
