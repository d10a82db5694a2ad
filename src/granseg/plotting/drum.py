"""Rotating-drum figures in the style of the paper's Figs. 5, 6 and 7.

Fields are drawn in the coordinates of the flow file: for the analytic thin-layer field x runs
along the free surface and y normal to it, so the free surface is horizontal at the top of the
material; a lab-frame (FEM) field shows the inclined surface, and the centre line is taken normal
to it (:mod:`granseg.plotting.profiles`). c_s is drawn with a fixed 0..1 colour scale so that
panels and figures compare.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle

from .profiles import centre_line, centre_line_path, field_at

CMAP = "viridis"
NO_REFERENCE = "DEM reference (Schlick et al. 2015) not available"


def _drum_axes(ax, radius: float) -> None:
    ax.add_patch(Circle((0, 0), radius * 1e3, fill=False, color="k", lw=1.0))
    ax.set_xlim(-1.05 * radius * 1e3, 1.05 * radius * 1e3)
    ax.set_ylim(-1.05 * radius * 1e3, 1.05 * radius * 1e3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")


def figure_05(ds, times, radius: float):
    """Snapshots of c_s in the drum at several times (paper Fig. 5).

    Parameters
    ----------
    ds : xarray.Dataset
        Concentration dataset of the drum run.
    times : sequence of float
        Requested times, s; each panel shows the nearest stored time and is labelled with it.
    radius : float
        Drum radius R0, m (drum outline).

    Returns
    -------
    matplotlib.figure.Figure
    """
    times = list(times)
    n = len(times)
    ncol = min(n, 3)
    nrow = -(-n // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol + 0.8, 3.0 * nrow),
                             squeeze=False, layout="constrained")
    x = np.asarray(ds["x"].values) * 1e3
    y = np.asarray(ds["y"].values) * 1e3
    mesh = None
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.set_axis_off()
            continue
        t, c = field_at(ds, times[k])
        mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(c), cmap=CMAP, vmin=0, vmax=1,
                             shading="nearest", rasterized=True)
        _drum_axes(ax, radius)
        ax.set_title(f"t = {t:g} s")
        if k % ncol:
            ax.tick_params(labelleft=False)
        else:
            ax.set_ylabel("y (mm)")
        if k == n - 1:  # the path of the centre-line profiles (Fig. 6)
            path = centre_line_path(ds, radius, t) * 1e3
            ax.plot(path[:, 0], path[:, 1], "w--", lw=1.2)
    fig.colorbar(mesh, ax=axes, shrink=0.8, label="$c_s$ (small-particle concentration)")
    return fig


def figure_06(ds, radius: float, reference=None, band=None):
    """Steady c_s along the drum centre line vs delta/R0 (paper Fig. 6).

    Parameters
    ----------
    ds : xarray.Dataset
        Concentration dataset; its last time is taken as steady.
    radius : float
        Drum radius R0, m.
    reference : tuple, optional
        ``(delta_over_R0, c_small, source)`` of reference data (e.g. DEM) to overlay; when None
        the figure states that the DEM reference is not available.
    band : dict, optional
        The ensemble band (``drum_ensemble_band.json``: ``m`` depths, ``median``, ``lower``,
        ``upper``, ``level``, ``members``, ``grid_factor``, ``grid_effect_mean_abs``), shaded.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(4.5, 4.5), layout="constrained")
    z, c, t = centre_line(ds, radius)
    implicit = ds.attrs.get("steady_solver") == "implicit"
    label = "ADS, steady (implicit solve)" if implicit else f"ADS (t = {t:g} s)"
    if band is not None:
        ax.fill_betweenx(band["m"], band["lower"], band["upper"], color="C0", alpha=0.2, lw=0,
                         label=f"{100 * band['level']:g} % band, {band['members']} members "
                               f"(grid x{band['grid_factor']:g}: grid effect "
                               f"{band['grid_effect_mean_abs']:.3f})")
        ax.plot(band["median"], band["m"], "--", color="C0", lw=1, label="ensemble median")
    ax.plot(c, z, "-", color="C0", label=label)
    if reference is not None:
        zr, cr, source = reference
        ax.plot(cr, zr, "o", mfc="none", color="C3", label=f"reference: {source}")
    else:
        ax.text(0.5, 0.02, NO_REFERENCE, transform=ax.transAxes, ha="center", va="bottom",
                fontsize=8, style="italic", color="0.3")
    _profile_axes(ax)
    ax.legend(loc="upper right", fontsize=8)
    return fig


def figure_07(sweep_D, sweep_S, radius: float):
    """Steady centre-line profiles for sweeps of D (a) and of S (b) (paper Fig. 7).

    Parameters
    ----------
    sweep_D : sequence of (float, xarray.Dataset)
        ``(D, dataset)`` pairs, D in m2 s-1.
    sweep_S : sequence of (float, xarray.Dataset)
        ``(S, dataset)`` pairs, S in m.
    radius : float
        Drum radius R0, m.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (a, b) = plt.subplots(1, 2, figsize=(8.5, 4.5), sharey=True, layout="constrained")
    for ax, sweep, fmt, title in (
        (a, sweep_D, lambda v: f"D = {v * 1e6:.3g} mm$^2$/s", "(a) diffusion coefficient"),
        (b, sweep_S, lambda v: f"S = {v * 1e3:.3g} mm", "(b) percolation length"),
    ):
        colours = plt.cm.plasma(np.linspace(0.05, 0.85, max(len(sweep), 1)))
        for colour, (value, ds) in zip(colours, sorted(sweep, key=lambda p: p[0]), strict=True):
            z, c, _ = centre_line(ds, radius)
            ax.plot(c, z, color=colour, label=fmt(value))
        _profile_axes(ax)
        ax.set_title(title, fontsize=10)
        ax.legend(loc="lower right", fontsize=8)  # the profiles leave this corner empty
    b.set_ylabel("")
    return fig


def _profile_axes(ax) -> None:
    ax.set_xlim(0, 1)
    ax.set_ylim(-1.0, 0.0)
    ax.set_xlabel("$c_s$")
    ax.set_ylabel(r"$\delta / R_0$ (0 = free surface)")
    ax.grid(alpha=0.3)
