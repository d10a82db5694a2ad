"""Figure of the hopper flow diagnosis (:mod:`granseg.hopper_flow_diagnosis`): surface slope
against the angle of repose, along-surface speed against the surface's descent, and the shear
components by region, against M/M_total, for every hopper."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np


def figure_flow_diagnosis(rows_by_scene: dict):
    """Three panels per hopper row: (a) slope and crater depth, (b) along-surface speed over
    descent rate, (c) mean |dv_r/dz| and |dv_z/dr| in the surface band, wall layer and orifice.

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(rows_by_scene)
    fig, axes = plt.subplots(n, 3, figsize=(12.0, 3.2 * n), layout="constrained",
                             squeeze=False)
    for (scene, rows), ax in zip(rows_by_scene.items(), axes, strict=True):
        m = np.array([r["m_discharged"] for r in rows])
        col = {k: np.array([r[k] for r in rows], float) for k in rows[0] if k != "scene"}
        a = ax[0]
        a.plot(m, col["surface_slope_deg"], "o-", ms=2, label="surface slope (fit)")
        a.axhline(col["repose_angle_deg"][0], color="k", ls="--", lw=0.8,
                  label=f"atan(sin phi) = {col['repose_angle_deg'][0]:.1f} deg")
        a.set_ylabel("slope (deg)")
        a2 = a.twinx()
        a2.plot(m, col["crater_depth_m"] * 1e3, color="C1", lw=0.8)
        a2.set_ylabel("crater depth (mm)", color="C1")
        a.set_title(f"{scene}: free surface", fontsize=9)
        a.legend(fontsize=7, loc="lower center")
        b = ax[1]
        b.semilogy(m, col["along_to_descent"], "o-", ms=2)
        b.axhline(1.0, color="k", lw=0.6)
        b.set_ylabel("along-surface speed / descent rate")
        b.set_title(f"{scene}: avalanche? (top cells; median half-speed depth "
                    f"{np.nanmedian(col['half_speed_depth_cells']):.0f} cells)", fontsize=9)
        c = ax[2]
        for reg, colour in (("surface", "C0"), ("wall", "C2"), ("orifice", "C3")):
            c.semilogy(m, col[f"dvr_dz_{reg}"], "-", color=colour, label=f"|dv_r/dz| {reg}")
            c.semilogy(m, col[f"dvz_dr_{reg}"], "--", color=colour, label=f"|dv_z/dr| {reg}")
        c.set_ylabel("mean shear component (1/s)")
        c.set_title(f"{scene}: shear components by region", fontsize=9)
        c.legend(fontsize=6, ncol=2)
        for a_ in ax:
            a_.set_xlabel("M / M_total")
    return fig
