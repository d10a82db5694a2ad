"""Fig. 10: snapshots of the small-particle concentration in the 15 deg hopper."""

import xarray as xr

from granseg import config
from granseg.plotting import hopper, save_figure

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0])
with xr.open_dataset(sm.input.concentration) as ds:
    ds = ds.load()
title = (f"15 deg hopper, x_f = {float(ds.attrs['initial_fines']):g}, "
         f"S = {ds.attrs['percolation_length_m'] * 1e3:.3g} mm (calibrated), "
         f"D = {ds.attrs['diffusivity_m2_per_s'] * 1e6:.3g} mm2/s, "
         f"{ds.attrs['hopper_geometry_treatment']} balance")
fig = hopper.snapshots(ds, sm.params.fractions, title=title)
save_figure(fig, sm.output.png, sm.output.pdf, dpi=sm.params.dpi)
config.write_run_record(sm.output.record, params=dict(sm.params), inputs=list(sm.input),
                        outputs=[sm.output.png, sm.output.pdf])
log.info("Fig. 10 written")
