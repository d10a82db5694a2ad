"""Figure of the drum's eta_min calibration (:mod:`granseg.fem.drum_calibration`): the measured
delta0(eta_min) points of each mesh, the DEM target and the accepted root."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np


def read_calibration(path) -> dict:
    """The calibration JSON written by ``calibrate_viscosity_floor`` (rule of the same name)."""
    return json.loads(Path(path).read_text())


def figure_calibration(cal: dict):
    """delta0 against eta_min: the solves of each level in evaluation order (numbered), the
    target band (``rtol``) and the accepted root.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(6.0, 4.0), layout="constrained")
    rows = cal["evaluations"]
    styles = {"coarse": ("s", "C1"), "fine": ("o", "C0")}
    for level, (marker, colour) in styles.items():
        sel = [(k, r) for k, r in enumerate(rows) if r["level"] == level
               and np.isfinite(r["delta0_m"])]
        if not sel:
            continue
        x = np.array([r["viscosity_min_Pa_s"] for _, r in sel])
        y = np.array([r["delta0_m"] for _, r in sel]) * 1e3
        order = np.argsort(x)
        ax.plot(x[order], y[order], marker=marker, color=colour, ls="-", lw=0.8,
                label=f"{level} mesh, h = {sel[0][1]['size_surface_m'] * 1e3:g} mm")
        for k, r in sel:
            ax.annotate(str(k + 1), (r["viscosity_min_Pa_s"], r["delta0_m"] * 1e3),
                        textcoords="offset points", xytext=(4, 4), fontsize=7, color=colour)
    t = cal["target_m"] * 1e3
    ax.axhline(t, color="k", lw=0.8, label=f"DEM delta0 = {t:.1f} mm")
    ax.axhspan(t * (1 - cal["rtol"]), t * (1 + cal["rtol"]), color="0.85", zorder=0,
               label=f"accepted band (+/- {cal['rtol'] * 100:g} %)")
    ax.plot(cal["viscosity_min_Pa_s"], cal["delta0_m"] * 1e3, "*", ms=14, color="C3",
            label=f"calibrated eta_min = {cal['viscosity_min_Pa_s']:.4g} Pa s")
    ax.set_xlabel("viscosity floor eta_min (Pa s)")
    ax.set_ylabel("maximum flowing-layer thickness delta0 (mm)")
    ax.set_title(f"Drum eta_min calibration: delta0 = {cal['delta0_m'] * 1e3:.2f} mm "
                 f"({cal['relative_error'] * 100:+.2f} %)\n{cal['coarse_solves']} coarse + "
                 f"{cal['fine_solves']} fine solves, {cal['wall_time_s']:.0f} s", fontsize=9)
    ax.legend(fontsize=7)
    return fig
