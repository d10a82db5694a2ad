"""One ADS discharge of a hopper with a stated variant (scheme, balance) at the calibrated S:
which excess leaves first, the species balance (granseg.hopper_variants.order_measures)."""

import json
import time

from granseg import config, hopper_ads, hopper_variants
from granseg import io as gio
from granseg.ads import schemes
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
v = p["variant"]
S = json.loads(open(sm.input.calibration).read())["S_opt"]
scheme = v["scheme"] or p["default_scheme"] or schemes.DEFAULT_SCHEME
log.info("%s, variant %s: scheme %s, %s balance, S = %.4g m, D = %.4g m2/s, x_f = %g",
         sm.wildcards.scene, sm.wildcards.variant, scheme, v["geometry"], S, p["diffusivity"],
         p["initial_fines"])
t0 = time.perf_counter()
ds = hopper_ads.run_discharge(
    hopper_ads.open_flow(sm.input.flow), diffusivity=p["diffusivity"], percolation_length=S,
    initial_fines=p["initial_fines"], geometry=v["geometry"], output_every=p["output_every"],
    scheme=scheme, progress=Progress(log.info))
row = {"scene": sm.wildcards.scene, "variant": sm.wildcards.variant, "flow": "fem",
       "flux": "paper eq. 5 (|dv_x/dy| along gravity)", "scheme": scheme,
       "balance": v["geometry"], "fill": "well-mixed", "percolation_length_m": S,
       "diffusivity_m2_per_s": p["diffusivity"], "initial_fines": p["initial_fines"],
       **hopper_variants.order_measures(ds, p["sample_fraction"]),
       "wall_time_s": time.perf_counter() - t0}
gio.write_text(json.dumps(row, indent=2) + "\n", sm.output.order)
config.write_run_record(sm.output.record, params={**p, "S": S, "scheme_resolved": scheme},
                        inputs=[sm.input.flow, sm.input.calibration], outputs=[sm.output.order])
log.info("%s excess first: mean M/M_total fines %.3f, coarse %.3f; samples to %.3f; "
         "fines balance %.2e", row["first"], row["fines_excess_mean_m"],
         row["coarse_excess_mean_m"], row["samples_cover"], row["fines_relative_change"])
