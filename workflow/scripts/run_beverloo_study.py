"""Beverloo study of a hopper: steady-phase FEM discharge rate W for several outlet diameters
and the fit W = C rho sqrt(g) (D0 - k d)^n (granseg.studies.beverloo)."""

import dataclasses
import json

from granseg import config, io
from granseg.fem import hopper
from granseg.progress import Progress
from granseg.studies import beverloo

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = sm.params.study
cfg = dataclasses.replace(hopper.HopperConfig(**sm.params.hopper),
                          particle_diameter=float(sm.params.particle_diameter))
study = beverloo.beverloo_study(cfg, diameters=tuple(p["diameters"]), k=float(p["k"]),
                                discharged_fraction=float(p["discharged_fraction"]),
                                log=log.info, progress=Progress(log.info))
study.update(scene=sm.wildcards.scene, half_angle_deg=cfg.half_angle_deg,
             rheology=cfg.rheology, assumed=hopper.ASSUMED)
for d, w, b in zip(study["outlet_diameters_m"], study["discharge_rates_kg_s"],
                   study["beverloo_reference_kg_s"], strict=True):
    log.info("D0 = %.4f m: W = %.4f kg/s (Beverloo C = 0.58: %.4f kg/s)", d, w, b)
log.info("fitted exponent %.3f, C at exponent 2.5: %.3f", study["fitted_exponent"],
         study["C_at_exponent_2.5"])
io.write_text(json.dumps(study, indent=2), sm.output.study)
