"""ADS discharge run of a hopper (sweep run, synthetic twin or prediction at the calibrated S):
concentration file, discharged samples x_i/x_f vs M/M_total and, for the twin, the reference."""

import json

from granseg import config, hopper_ads, io, metadata, uncertainty
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
run = dict(p["run"])
d_factor = 1.0
if run["S"] == "calibrated":
    run["S"] = json.loads(open(sm.input.calibration).read())["S_opt"]
elif run["S"] == "member":  # an ensemble member: S from the posterior, D a factor of its prior
    e = p["ensemble"]
    member = uncertainty.sample_members(
        json.loads(open(sm.input.calibration).read())["posterior"], n=run["member"] + 1,
        diffusivity_factor=e["diffusivity_factor"], seed=e["seed"])[run["member"]]
    run["S"], d_factor = member["S"], member["D_factor"]
    log.info("ensemble member %d (seed %d): S = %.4g m, D factor %.4g", run["member"],
             e["seed"], run["S"], d_factor)
flow = hopper_ads.open_flow(sm.input.flow)
if p["refine"] > 1:
    flow = hopper_ads.refine_flow(flow, p["refine"])
if p.get("coarsen", 1) > 1:
    flow = hopper_ads.coarsen_flow(flow, p["coarsen"])
d = p["diffusivity"]
if d["model"] == "config":
    D, how = d["value"], "configured"
elif d["model"] == "shear_field":
    D, st = hopper_ads.shear_diffusivity_field(flow, coefficient=d["coefficient"],
                                               diameter=d["diameter"], floor=d.get("floor"),
                                               cap=d.get("cap"))
    how = (f"field A gamma(x, t) d^2 with A = {d['coefficient']:g}, d = {d['diameter']:.4g} m: "
           f"D min / mean / max {st['D_min']:.3g} / {st['D_mean']:.3g} / {st['D_max']:.3g} m2/s")
else:
    D, gmean = hopper_ads.shear_diffusivity(flow, coefficient=d["coefficient"],
                                            diameter=d["diameter"], gamma_min=d["gamma_min"])
    how = f"A <gamma> d^2 with A = {d['coefficient']:g}, <gamma> = {gmean:.4g} 1/s"
log.info("D: %s, S = %.4g m, c0 = %g, %s", how if d["model"] == "shear_field" else
         f"{D:.4g} m2/s ({how})", run["S"], run["c0"], run["geometry"])
ds = hopper_ads.run_discharge(
    flow, diffusivity=D * d_factor, percolation_length=run["S"], initial_fines=run["c0"],
    geometry=run["geometry"], output_every=p["output_every"], scheme=p["scheme"],
    progress=Progress(log.info), projection=sm.input.get("projection"),  # none when refined
)
ds.attrs["diffusivity_source"] = how
D = ds.attrs["diffusivity_m2_per_s"]  # a field's volume-weighted mean, for headers and records
io.write_netcdf(ds, sm.output.concentration)
s = hopper_ads.discharge_samples(ds, p["sample_fraction"])
header = {
    "source": f"granseg model run (granseg.hopper_ads), git {metadata.git_revision()}",
    "kind": "model", "percolation_length_m": run["S"], "diffusivity_m2_per_s": D,
    "initial_fines": run["c0"], "geometry": run["geometry"], "refine": p["refine"],
    "sample_fraction": p["sample_fraction"],
    "fines_relative_change": ds.attrs["fines_relative_change"],
    "redistributed_fines_rel": ds.attrs.get("redistributed_fines_rel", 0.0),
    **({"diffusivity_source": how} if d["model"] == "shear_field" else {}),
    **({"coarsen": p["coarsen"], "diffusivity_factor": d_factor} if "coarsen" in p else {}),
}
hopper_ads.write_curve_csv(sm.output.samples, s["m_mid"], s["fines_ratio"], header)
log.info("fines balance %.3g, %d samples", ds.attrs["fines_relative_change"], s["m_mid"].size)
outputs = [sm.output.concentration, sm.output.samples]
if "reference" in sm.output.keys():
    x = hopper_ads.add_noise(s["fines_ratio"], p["noise"], p["seed"])
    hopper_ads.write_curve_csv(sm.output.reference, s["m_mid"], x, {
        "source": "synthetic twin made by the model itself (rule generate_synthetic_twin), not "
                  "measured data",
        "kind": "synthetic twin", "percolation_length_m": run["S"],
        "noise": f"Gaussian, standard deviation {p['noise']:g} on x_i/x_f, seed {p['seed']}",
        "grid": f"flow grid refined {p['refine']}x per direction",
        "diffusivity_m2_per_s": D, "initial_fines": run["c0"], "geometry": run["geometry"],
        "command": "snakemake -c2 results/<hopper>/reference/synthetic_twin.csv",
    })
    outputs.append(sm.output.reference)
config.write_run_record(sm.output.record, params={**p, "run": run, "D": D},
                        inputs=[sm.input.flow], outputs=outputs)
