"""Diagnose the hopper flows: surface slope vs repose angle, avalanche measure, shear components
(granseg.hopper_flow_diagnosis); the table, a JSON summary per hopper and the figure."""

import json

import numpy as np

from granseg import config, hopper_ads
from granseg import hopper_flow_diagnosis as diag
from granseg import io as gio
from granseg.plotting import hopper_flow_diagnosis as plot
from granseg.progress import Progress

sm = snakemake  # noqa: F821 (injected by Snakemake)
log = config.log_to(sm.log[0], verbose=sm.config.get("verbose", False))
p = dict(sm.params)
progress = Progress(log.info)
rows, summaries = {}, {}
for k, (scene, path) in enumerate(zip(p["scenes"], sm.input.flows, strict=True)):
    s = p["hoppers"][scene]
    rows[scene] = diag.diagnose(hopper_ads.open_flow(path), friction_angle=s["friction_angle"],
                                outlet_diameter=s["outlet_diameter"], scene=scene,
                                band_cells=p["band_cells"], fit=tuple(p["fit"]))
    summaries[scene] = diag.summary(rows[scene])
    progress((k + 1) / len(p["scenes"]), f"{scene}: {len(rows[scene])} samples", force=True)
    log.info("%s: %s", scene, summaries[scene])
diag.write_table([r for rs in rows.values() for r in rs], sm.output.table)
strict = {sc: {k: (v if np.isfinite(v) else None) for k, v in d.items()}  # NaN -> null
          for sc, d in summaries.items()}
gio.write_text(json.dumps(strict, indent=2, allow_nan=False) + "\n", sm.output.summary)
fig = plot.figure_flow_diagnosis(rows)
for path in (sm.output.png, sm.output.pdf):
    fig.savefig(path, dpi=p["dpi"])
config.write_run_record(sm.output.record, params=p, inputs=list(sm.input.flows),
                        outputs=[sm.output.table, sm.output.summary, sm.output.png,
                                 sm.output.pdf])
