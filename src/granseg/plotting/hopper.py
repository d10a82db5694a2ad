"""Hopper figures: x_i/x_f vs M/M_total (paper Figs. 8, 11, 12), the S calibration error
(Fig. 9), concentration snapshots of the discharge (Fig. 10) and the axisymmetric-vs-planar
comparison. Inputs are the discharge-curve CSVs and ADS results of :mod:`granseg.hopper_ads`."""

from __future__ import annotations

import textwrap

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr


def curves(curves, reference=None, *, title: str, reference_label: str | None = None,
           compare=None, bands=None):
    """x_i/x_f vs M/M_total of model curves ``[(label, m, x), ...]`` with an optional reference
    ``(m, x)`` drawn as points and labelled by its kind; ``bands`` (one per curve or None) are
    ensemble bands (:func:`band`) drawn in the colour of their curve."""
    fig, ax = plt.subplots(figsize=(9.0, 4.4), constrained_layout=True)
    for k, (label, m, x) in enumerate(curves):
        ax.plot(m, x, "-", marker=".", label=label, color=f"C{k}")
        if bands is not None and bands[k] is not None:
            band(ax, bands[k], label=bands[k].get("label", "ensemble"), color=f"C{k}")
    if reference is not None:
        ax.plot(reference[0], reference[1], "ks", mfc="none", ms=5,
                label=textwrap.fill(f"reference ({reference_label})", 40))
    else:
        ax.text(0.02, 0.03, "no measured reference available (Ketterhagen et al. data not "
                "published with the paper)", transform=ax.transAxes, fontsize=7)
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("M / M_total (discharged share of the initial load)")
    ax.set_ylabel("x_i / x_f")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def calibration(result: dict):
    """Mean |x_i/x_f - reference| vs S with the optimum marked (paper Fig. 9)."""
    s = np.asarray(result["percolation_lengths"]) * 1e3
    e = np.asarray(result["errors"])
    o = np.argsort(s)
    fig, ax = plt.subplots(figsize=(5.6, 4.0), constrained_layout=True)
    ax.plot(s[o], e[o], "o-")
    ax.plot(result["S_opt"] * 1e3, result["error_opt"], "r*", ms=14,
            label=f"optimum S = {result['S_opt'] * 1e3:g} mm")
    if result.get("synthetic_twin"):
        ax.axvline(result["twin_S"] * 1e3, color="k", ls="--", lw=0.8,
                   label=f"twin's S = {result['twin_S'] * 1e3:g} mm")
    post = result.get("posterior")
    if post is not None:
        lvl = 100 * post["level"]
        ax.axvspan(post["lower"] * 1e3, post["upper"] * 1e3, color="C1", alpha=0.3,
                   label=f"{lvl:g} % credible interval [{post['lower'] * 1e3:.3g}, "
                         f"{post['upper'] * 1e3:.3g}] mm")
        ax.axvline(post["median"] * 1e3, color="C1", lw=1.2,
                   label=f"posterior median S = {post['median'] * 1e3:.3g} mm")
        ax2 = ax.twinx()
        ax2.plot(np.asarray(post["S_grid"]) * 1e3, np.asarray(post["density"]) * 1e-3, "C1-",
                 lw=0.8)
        ax2.set_ylabel("posterior density (1/mm)", color="C1", fontsize=8)
        ax2.set_ylim(bottom=0)
    ax.set_xlabel("percolation length S (mm)")
    ax.set_ylabel("mean |x_i/x_f - reference|")
    ax.set_title(textwrap.fill(f"reference: {result['reference_kind']}", 70), fontsize=8)
    ax.legend(fontsize=7)
    return fig


def band(ax, b: dict, *, label: str, color: str = "C0") -> None:
    """Shade an ensemble band (:func:`granseg.uncertainty.bands`) with its median on ``ax``."""
    ax.fill_between(b["m"], b["lower"], b["upper"], color=color, alpha=0.25, lw=0,
                    label=textwrap.fill(f"{label}: {100 * b['level']:g} % band", 45))
    ax.plot(b["m"], b["median"], "--", color=color, lw=1.0, label="band median")


def snapshot_times(ds: xr.Dataset, fractions) -> list[float]:
    """Output instants at which the discharged share first reaches each of ``fractions``."""
    m = ds["discharged_mass_fraction"].values
    t = ds.time.values
    return [float(t[min(int(np.searchsorted(m, f)), t.size - 1)]) for f in fractions]


def snapshots(ds: xr.Dataset, fractions, *, title: str, tracer: xr.Dataset | None = None,
              note: str | None = None, measures: dict | None = None):
    """c_s(r, z) at the given discharged shares, mirrored about the axis (paper Fig. 10).

    ``tracer``: a passive surface-tracer run on the same flow and output instants; its 0.5
    contour (where the material that started at the surface is under S = 0) is drawn in white.
    ``note``: a text line under the panels (e.g. the measured arrivals at the outlet).
    ``measures``: adds a row of two plots under the snapshots, the surface-layer c_s on the
    centre line and by the wall against M/M_total (keys ``surface_m``,
    ``surface_fines_centre``, ``surface_fines_wall`` of
    :func:`granseg.hopper_ads.surface_segregation`) and the discharged samples' x_i/x_f
    (``m_mid``, ``fines_ratio``) with the excess-weighted mean M/M_total of the coarse and
    the fines excess (``coarse_excess_mean_m``, ``fines_excess_mean_m``).
    """
    times = snapshot_times(ds, fractions)
    r, z = ds.x.values, ds.y.values
    rr = np.concatenate([-r[::-1], r])
    width = 2.2 * len(times) + 1.0
    if measures is None:
        fig = plt.figure(figsize=(width, 4.2), layout="constrained")
        top = fig
    else:
        fig = plt.figure(figsize=(width, 7.4), layout="constrained")
        top, bottom = fig.subfigures(2, 1, height_ratios=[4.2, 3.2])
    axes = np.atleast_1d(top.subplots(1, len(times), sharey=True))
    c0 = float(ds.attrs["initial_fines"])
    vmax = max(2 * c0, float(np.nanmax(ds["concentration_small"].values)))
    im = None
    m = ds["discharged_mass_fraction"].values
    for ax, t in zip(axes, times, strict=True):
        k = int(np.argmin(np.abs(ds.time.values - t)))
        c = ds["concentration_small"].values[k]
        im = ax.pcolormesh(rr * 1e3, z * 1e3, np.concatenate([c[:, ::-1], c], axis=1),
                           vmin=0, vmax=vmax, cmap="viridis", shading="auto")
        if tracer is not None:
            kt = int(np.argmin(np.abs(tracer.time.values - t)))
            ct = np.nan_to_num(tracer["concentration_small"].values[kt], nan=0.0)
            if np.nanmax(ct) > 0.5:
                ax.contour(rr * 1e3, z * 1e3, np.concatenate([ct[:, ::-1], ct], axis=1),
                           levels=[0.5], colors="white", linewidths=0.8)
        ax.set_aspect("equal")
        ax.set_title(f"t = {t:.2f} s\nM/M_total = {m[k]:.2f}", fontsize=8)
        ax.set_xlabel("r (mm)")
    axes[0].set_ylabel("z (mm)")
    top.colorbar(im, ax=axes, label="c_s (small-particle concentration)", shrink=0.8)
    fig.suptitle(title + "\n", fontsize=9)  # a blank line keeps it clear of the panel titles
    if measures is not None:
        _measure_row(bottom, measures, c0)
    if note:
        fig.supxlabel(note, fontsize=7)
    return fig


def _measure_row(sub, mv: dict, c0: float):
    """The two measure plots of :func:`snapshots`."""
    a1, a2 = sub.subplots(1, 2)
    a1.plot(mv["surface_m"], mv["surface_fines_centre"], "-",
            label="surface layer, centre-line third")
    a1.plot(mv["surface_m"], mv["surface_fines_wall"], "-", label="surface layer, wall third")
    a1.axhline(c0, color="0.6", lw=0.8)
    a1.set_xlabel("M / M_total")
    a1.set_ylabel("mean c_s")
    a1.set_title("where the coarse goes: the surface layer across the radius", fontsize=8)
    a1.legend(fontsize=7)
    a2.plot(mv["m_mid"], mv["fines_ratio"], "o-", ms=3, label="discharged samples")
    a2.axhline(1.0, color="0.6", lw=0.8)
    for key, colour, name in (("coarse_excess_mean_m", "C0", "coarse"),
                              ("fines_excess_mean_m", "C3", "fines")):
        v = mv.get(key)
        if v is not None and v == v:
            a2.axvline(v, color=colour, ls="--", lw=1.0,
                       label=f"{name} excess, weighted mean M/M_total = {v:.2f}")
    a2.set_xlabel("M / M_total")
    a2.set_ylabel("x_i / x_f")
    a2.set_title("when it leaves: the outflow", fontsize=8)
    a2.legend(fontsize=7)


def geometry_comparison(pairs):
    """x_i/x_f of the axisymmetric and planar balances, per hopper: ``[(scene, axi, planar)]``
    with ``axi``/``planar`` = ``(m, x)``; returns the figure and table rows."""
    fig, axes = plt.subplots(1, len(pairs), figsize=(4.6 * len(pairs), 4.0),
                             constrained_layout=True, squeeze=False)
    rows = []
    for ax, (scene, axi, pla) in zip(axes[0], pairs, strict=True):
        ax.plot(*axi, "o-", ms=3, label="axisymmetric (r-weighted)")
        ax.plot(*pla, "s--", ms=3, label="planar 2-D section (paper)")
        n = min(len(axi[0]), len(pla[0]))
        d = np.abs(np.asarray(axi[1][:n]) - np.asarray(pla[1][:n]))
        rows.append({"scene": scene, "samples": n, "mean_abs_difference": float(d.mean()),
                     "max_abs_difference": float(d.max())})
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_title(f"{scene}: mean |difference| = {d.mean():.3f}", fontsize=9)
        ax.set_xlabel("M / M_total")
        ax.set_ylabel("x_i / x_f")
        ax.legend(fontsize=7)
    return fig, rows
