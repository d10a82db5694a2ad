"""Figs. 8, 11, 12: x_i/x_f vs M/M_total of model runs with the configured reference."""

import json

from granseg import config, hopper_ads, uncertainty
from granseg.plotting import hopper, save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
spec = sm.params.spec
cal = json.loads(open(sm.input.calibration).read())
curves = []
for label, f in zip(spec["labels"], sm.input.samples, strict=True):
    m, x, h = hopper_ads.read_curve_csv(f)
    S = f"S = {float(h['percolation_length_m']) * 1e3:.3g} mm"
    curves.append((label if "S =" in label else f"{label} ({S})", m, x))
ref, kind = None, None
if sm.input.reference:
    rm, rx, rh = hopper_ads.read_curve_csv(sm.input.reference[0])
    ref, kind = (rm, rx), hopper_ads.reference_kind(rh)
bands = None
if spec.get("posterior_band"):  # Fig. 8: the sweep at S drawn from the posterior (no new runs)
    e, post = spec["posterior_band"], cal["posterior"]
    sweep = [(m, x) for _, m, x in curves]
    band = uncertainty.posterior_band(spec["percolation_lengths"], sweep, post, n=e["draws"],
                                      seed=e["seed"], level=e["level"])
    mid = uncertainty.interpolate_curves(spec["percolation_lengths"],
                                         uncertainty.curves_at(band["m"], sweep)[1],
                                         post["median"])[0]
    curves.append((f"sweep interpolated at the posterior median S = {post['median'] * 1e3:.3g} mm",
                   band["m"], mid))
    bands = [None] * (len(curves) - 1) + [{
        **band, "level": e["level"],
        "label": f"S posterior alone ({e['draws']} draws, sweep interpolated in log S)"}]
if sm.input.bands:  # ensemble bands of the curves that have one
    allb = json.loads(open(list(sm.input.bands)[0]).read())
    bands = []
    for key in spec.get("bands") or [None] * len(curves):
        b = allb.get(key) if key else None
        if b is not None:
            b = {**b, "label": f"{b['members']} members, {b['coarsen']}x coarser grid "
                               f"(central curve off by {b['grid_effect']:.2g})"}
        bands.append(b)
title = f"{spec['title']} (calibrated S = {cal['S_opt'] * 1e3:g} mm)"
fig = hopper.curves(curves, ref, title=title, reference_label=kind, bands=bands)
save_figure(fig, sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=list(sm.input),
                        outputs=[sm.output.png, sm.output.pdf])
log.info("figure written: %s", sm.output.png)
