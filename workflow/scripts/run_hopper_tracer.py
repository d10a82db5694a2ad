"""Passive surface-tracer run of a hopper (S = 0, same D and flow as the segregating runs): the
material that starts within a given depth of the free surface, and its share in each discharged
sample (Fig. 10 arrival measure)."""

from granseg import config, hopper_ads, io, metadata
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
flow = hopper_ads.open_flow(sm.input.flow)
d = p["diffusivity"]
if d["model"] == "config":
    D, how = d["value"], "configured"
else:
    D, gmean = hopper_ads.shear_diffusivity(flow, coefficient=d["coefficient"],
                                            diameter=d["diameter"], gamma_min=d["gamma_min"])
    how = f"A <gamma> d^2 with A = {d['coefficient']:g}, <gamma> = {gmean:.4g} 1/s"
tracer = hopper_ads.surface_layer(flow, p["depth"])
log.info("D = %.4g m2/s (%s), S = 0, tracer layer %.4g m deep, %d cells", D, how, p["depth"],
         int(tracer.sum()))
ds = hopper_ads.run_discharge(
    flow, diffusivity=D, percolation_length=0.0, initial_fines=tracer,
    geometry=p["geometry"], output_every=p["output_every"], scheme=p["scheme"],
    progress=Progress(log.info), projection=sm.input.projection,
)
ds.attrs["diffusivity_source"] = how
ds.attrs["tracer"] = f"material within {p['depth']:g} m of the initial free surface (S = 0)"
ds.attrs["tracer_depth_m"] = p["depth"]
io.write_netcdf(ds, sm.output.concentration)
s = hopper_ads.discharge_samples(ds, p["sample_fraction"], initial_fines=1.0)
hopper_ads.write_curve_csv(sm.output.samples, s["m_mid"], s["fines"], {
    "source": f"granseg model run (granseg.hopper_ads), git {metadata.git_revision()}",
    "kind": "model, passive surface tracer (S = 0); fines_ratio column = tracer share",
    "tracer_depth_m": p["depth"], "diffusivity_m2_per_s": D, "geometry": p["geometry"],
    "sample_fraction": p["sample_fraction"],
    "tracer_relative_change": ds.attrs["fines_relative_change"],
})
log.info("tracer balance %.3g, %d samples", ds.attrs["fines_relative_change"], s["m_mid"].size)
config.write_run_record(sm.output.record, params={**p, "D": D}, inputs=[sm.input.flow],
                        outputs=[sm.output.concentration, sm.output.samples])
