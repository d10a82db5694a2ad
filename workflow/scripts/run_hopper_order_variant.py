"""One ADS discharge of a hopper with a stated variant (scheme, balance, shear measure,
percolation direction, D model, fill) at the calibrated S: which excess leaves first, both
species' balances and the sample curve (granseg.hopper_variants.order_measures)."""

import json
import time

from granseg import config, filling, hopper_ads, hopper_variants
from granseg import io as gio
from granseg.ads import schemes
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
v = p["variant"]
S = json.loads(open(sm.input.calibration).read())["S_opt"]
scheme = v["scheme"] or p["default_scheme"] or schemes.DEFAULT_SCHEME
fill = ({"model": "heap", "amplitude": v["heap_amplitude"]} if v["fill"] == "heap"
        else {"model": "well_mixed"})
d = p["diffusivity"]
t0 = time.perf_counter()
flow = hopper_ads.open_flow(sm.input.flow)
if d["model"] == "config":
    D, how = d["value"], f"{d['value']:.4g} m2/s (configured)"
else:  # shear_field
    D, st = hopper_ads.shear_diffusivity_field(flow, coefficient=d["coefficient"],
                                               diameter=d["diameter"], floor=d.get("floor"),
                                               cap=d.get("cap"))
    how = (f"field A gamma(x, t) d^2 with A = {d['coefficient']:g}, d = {d['diameter']:.4g} m: "
           f"D min / mean / max {st['D_min']:.3g} / {st['D_mean']:.3g} / {st['D_max']:.3g} m2/s")
direction = v.get("direction", "gravity")
log.info("%s, variant %s: scheme %s, %s balance, shear %s, direction %s, D %s, fill %s, "
         "S = %.4g m, x_f = %g",
         sm.wildcards.scene, sm.wildcards.variant, scheme, v["geometry"], v["shear"], direction,
         how,
         filling.describe(fill), S, p["initial_fines"])
ds = hopper_variants.run_discharge(
    flow, diffusivity=D, percolation_length=S, initial_fines=p["initial_fines"],
    geometry=v["geometry"], output_every=p["output_every"], scheme=scheme, shear=v["shear"],
    fill=fill, progress=Progress(log.info), direction=direction,
    projection=sm.input.projection)
row = {"scene": sm.wildcards.scene, "variant": sm.wildcards.variant, "flow": "fem",
       "flux": hopper_variants.flux_name(v["shear"], d["model"], direction), "scheme": scheme,
       "balance": v["geometry"], "fill": ds.attrs["initial_fill"], "shear": v["shear"],
       "direction": direction, "diffusivity_model": d["model"],
       "heap_amplitude": v["heap_amplitude"] if v["fill"] == "heap" else 0.0,
       "percolation_length_m": S, "diffusivity_m2_per_s": float(ds.attrs["diffusivity_m2_per_s"]),
       "diffusivity_source": how, "initial_fines": p["initial_fines"],
       **hopper_variants.order_measures(ds, p["sample_fraction"]),
       "wall_time_s": time.perf_counter() - t0}
gio.write_text(json.dumps(row, indent=2) + "\n", sm.output.order)
config.write_run_record(sm.output.record, params={**p, "S": S, "scheme_resolved": scheme},
                        inputs=[sm.input.flow, sm.input.calibration], outputs=[sm.output.order])
log.info("%s excess first: mean M/M_total fines %.3f, coarse %.3f; samples to %.3f; "
         "balance fines %.2e, coarse %.2e", row["first"], row["fines_excess_mean_m"],
         row["coarse_excess_mean_m"], row["samples_cover"], row["fines_relative_change"],
         row["coarse_relative_change"])
