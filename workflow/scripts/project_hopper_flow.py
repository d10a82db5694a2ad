"""Projected face fluxes of a hopper flow under one geometry's balance, on the flow grid
coarsened ``coarsen`` times: computed once here, read by every ADS run on that grid."""

from granseg import ads, config, hopper_ads

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
geometry, coarsen = sm.wildcards.geometry, int(sm.wildcards.coarsen)
flow = hopper_ads.open_flow(sm.input.flow)
if coarsen > 1:
    flow = hopper_ads.coarsen_flow(flow, coarsen)
proj = ads.project_flow(hopper_ads.section_flow(flow, geometry))
log.info("%s balance, grid coarsened %dx: %d samples, divergence after projection %.2g "
         "(relative L1), material volume imbalance %.2g", geometry, coarsen, len(proj["Fx"]),
         float(proj["after"][:, 0].max()), float(proj.get("imbalance", 0.0)))
ads.problem.save_projection(sm.output.projection, proj)
