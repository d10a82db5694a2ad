"""Fig. 10: snapshots of the small-particle concentration in the 15 deg hopper, with the three
parts of the paper's description measured: where percolation segregates (share within the
surface layer), where the coarse material goes (surface composition on the centre line against
the wall), and when it leaves (the discharged samples, the excess-weighted mean discharge
position of the coarse and fines excess, the surface-tracer arrival, and which excess leaves
first over the grid of S and D of rule tabulate_hopper_order_sensitivity)."""

import csv
import json

from granseg import config, hopper_ads, io
from granseg.plotting import hopper, save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = sm.params
with io.open_dataset(sm.input.concentration) as ds:
    ds = ds.load()
with io.open_dataset(sm.input.tracer) as tr:
    tr = tr.load()
seg = hopper_ads.discharge_samples(ds, p.sample_fraction)
trs = hopper_ads.discharge_samples(tr, p.sample_fraction, initial_fines=1.0)
measures = hopper_ads.arrival_comparison(seg, trs, coarse_drop=p.coarse_drop,
                                         tracer_share=p.tracer_share)
fines_back = seg["fines_ratio"] >= 1.0 + p.coarse_drop
after = fines_back & (seg["m_mid"] > measures["coarse_arrival_m"])
before = fines_back & (seg["m_mid"] < measures["coarse_arrival_m"])
measures.update(
    fines_enriched_before_coarse_m=(seg["m_mid"][before].tolist()),
    first_fines_enriched_after_coarse_m=(float(seg["m_mid"][after][0]) if after.any()
                                         else float("nan")),
    sample_fraction=p.sample_fraction, tracer_depth_m=p.depth,
    percolation_length_m=float(ds.attrs["percolation_length_m"]),
    diffusivity_m2_per_s=float(ds.attrs["diffusivity_m2_per_s"]),
    fines_relative_change=float(ds.attrs["fines_relative_change"]),
    tracer_relative_change=float(tr.attrs["fines_relative_change"]))
scalars, surf = hopper_ads.description_measures(sm.input.flow, ds, p.depth)
measures.update(scalars)
grid = None
if p.grid_refine > 1:  # the same measures on the refined-grid run of the same prediction
    with io.open_dataset(sm.input.refined[0]) as fine:
        fine = fine.load()
    grid, _ = hopper_ads.description_measures(
        hopper_ads.refine_flow(hopper_ads.open_flow(sm.input.flow), p.grid_refine), fine,
        p.depth)
    measures["grid_check"] = {"refine": p.grid_refine, **grid}
with open(sm.input.order, newline="") as fh:
    order = list(csv.DictReader(fh))
firsts = [r["first"] for r in order]


def _range(key):
    """[min, max] of a column over the runs with a value (NaN, NaN if none has one)."""
    v = [float(r[key]) for r in order if float(r[key]) == float(r[key])]
    return [min(v), max(v)] if v else [float("nan")] * 2


measures["order_sensitivity"] = {
    "runs": len(order),
    "fines_first": firsts.count("fines"), "coarse_first": firsts.count("coarse"),
    "percolation_length_m": sorted({float(r["percolation_length_m"]) for r in order}),
    "diffusivity_m2_per_s": sorted({float(r["diffusivity_m2_per_s"]) for r in order}),
    "fines_excess_mean_m_range": _range("fines_excess_mean_m"),
    "coarse_excess_mean_m_range": _range("coarse_excess_mean_m")}
osens = measures["order_sensitivity"]


def _m(v):
    return "not reached" if v != v else f"{v:.3f}"


mm = p.depth * 1e3
before = ", ".join(f"{v:.3f}" for v in measures["fines_enriched_before_coarse_m"]) or "none"
after = measures["first_fines_enriched_after_coarse_m"]
note = (f"where: {measures['variance_production_share']:.0%} of the variance production "
        f"and {measures['composition_rate_share']:.0%} of the composition change by "
        f"percolation lie within {mm:g} mm of the free surface "
        f"({measures['band_volume_share']:.0%} of the volume)\n"
        f"where to: mean c_s of that surface layer over 0.1 < M/M_total < 0.9: inner third "
        f"(centre line) {measures['surface_fines_centre_mean']:.3f}, outer third (wall) "
        f"{measures['surface_fines_wall_mean']:.3f}; initial "
        f"{float(ds.attrs['initial_fines']):g}\n"
        f"when (M/M_total of the samples): coarse-enriched (x_i/x_f <= {1 - p.coarse_drop:g}) "
        f"from {_m(measures['coarse_arrival_m'])}; fines-enriched (>= {1 + p.coarse_drop:g}) "
        f"before it: {before}; after it: "
        f"{'none among the complete samples' if after != after else f'from {after:.3f}'}\n"
        f"excess-weighted mean M/M_total over the whole discharge: coarse excess "
        f"{_m(measures['coarse_excess_mean_m'])}, fines excess "
        f"{_m(measures['fines_excess_mean_m'])}; surface material (S = 0, white contour) "
        f"first at {_m(measures['surface_tracer_arrival_m'])}\n"
        f"over S = {', '.join(f'{v * 1e3:g}' for v in osens['percolation_length_m'])} mm and "
        f"D = {', '.join(f'{v * 1e6:.3g}' for v in osens['diffusivity_m2_per_s'])} mm2/s: the "
        f"fines excess leaves first in {osens['fines_first']} of {osens['runs']} runs, the "
        f"coarse excess in {osens['coarse_first']} (means: fines "
        f"{' to '.join(_m(v) for v in osens['fines_excess_mean_m_range'])}, coarse "
        f"{' to '.join(_m(v) for v in osens['coarse_excess_mean_m_range'])})"
        + ("" if grid is None else
           f"\non the {p.grid_refine}x finer ADS grid: variance production share "
           f"{grid['variance_production_share']:.0%}, surface c_s centre / wall "
           f"{grid['surface_fines_centre_mean']:.3f} / {grid['surface_fines_wall_mean']:.3f}, "
           f"excess-weighted mean coarse {_m(grid['coarse_excess_mean_m'])}, fines "
           f"{_m(grid['fines_excess_mean_m'])}"))
title = (f"15 deg hopper, x_f = {float(ds.attrs['initial_fines']):g}, "
         f"S = {ds.attrs['percolation_length_m'] * 1e3:.3g} mm (calibrated), "
         f"D = {ds.attrs['diffusivity_m2_per_s'] * 1e6:.3g} mm2/s, "
         f"{ds.attrs['hopper_geometry_treatment']} balance")
fig = hopper.snapshots(ds, p.fractions, title=title, tracer=tr, note=note,
                       measures={**surf, **seg, **measures})
save_figure(fig, sm.output.png, sm.output.pdf, dpi=p.dpi)
def _json(v):
    if isinstance(v, dict):
        return {k: _json(x) for k, x in v.items()}
    return None if isinstance(v, float) and v != v else v


io.write_text(json.dumps(_json(measures), indent=2) + "\n", sm.output.measures)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=list(sm.input),
                        outputs=[sm.output.png, sm.output.pdf, sm.output.measures])
log.info("Fig. 10 written: %s", note)
