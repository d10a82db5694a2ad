"""Figures of the FEM flow: surface velocity (paper Fig. 4), mesh study (Table 1), run summary.

The FEM drum flow (:mod:`granseg.fem.drum`) is a steady plane solution of the regularised
viscoplastic equations with a computed free surface. These functions only draw what the pipeline
has already computed and written (CSV and ``summary.json``); they compute nothing physical
except the lens-model curves, which are the closed-form thin-layer surface speed
``u_s(x) = omega L^2 / delta0^2 * delta0 sqrt(1 - x^2 / L^2)`` (``facts.md`` section 1).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import matplotlib.pyplot as plt
import matplotlib.ticker as mticker
import numpy as np

from . import save_figure

NO_DEM = "DEM surface velocity (Schlick et al. 2015): data not available"


def read_surface_velocity(path) -> dict:
    """Read the Fig. 4 CSV of :func:`granseg.fem.drum.write_figure4`.

    Returns the columns as arrays (SI units) and the header values ``delta0_fem_m``,
    ``delta0_reference_m`` and ``half_length_m`` (m).
    """
    lines = Path(path).read_text().splitlines()
    head = {}
    for item in lines[0].lstrip("# ").split(","):
        key, value = item.strip().split("=")
        head[key] = float(value)
    rows = list(csv.DictReader(lines[1:]))
    cols = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    return {**cols, **head}


def figure_04(data: dict, eta_min: float):
    """Streamwise surface velocity against streamwise position: FEM and the lens model.

    Parameters
    ----------
    data : dict
        From :func:`read_surface_velocity`.
    eta_min : float
        Viscosity floor of the FEM run, Pa s (stated on the figure: it sets delta0).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(6.0, 4.0), layout="constrained")
    x = data["x_m"] * 1e3
    d_fem, d_ref = data["delta0_fem_m"] * 1e3, data["delta0_reference_m"] * 1e3
    ax.plot(x, data["u_s_fem_m_s"], "o-", ms=3, label=f"FEM (delta0 = {d_fem:.1f} mm)")
    ax.plot(x, data["u_s_lens_fem_delta0_m_s"], "--",
            label=f"lens model, delta0 = {d_fem:.1f} mm (FEM)")
    ax.plot(x, data["u_s_lens_reference_m_s"], ":",
            label=f"lens model, delta0 = {d_ref:.1f} mm (DEM)")
    ax.set_xlabel("streamwise position x (mm), 0 at the surface midpoint")
    ax.set_ylabel("streamwise surface velocity (m/s)")
    ax.set_ylim(bottom=0.0)
    ax.set_title(f"Drum free-surface velocity (FEM eta_min = {eta_min:g} Pa s)", fontsize=10)
    ax.legend(fontsize=8, loc="lower center")
    ax.text(0.02, 0.98, NO_DEM, transform=ax.transAxes, va="top", fontsize=7, color="0.3")
    return fig


def read_table(path) -> list[dict]:
    """Rows of a CSV as dicts of strings."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def table_figure(rows: list[dict], columns: list[tuple[str, str]], title: str):
    """A table rendered as a figure (for the report).

    Parameters
    ----------
    rows : list of dict
        Table rows (values formatted as they are).
    columns : list of (key, heading)
        Which entries to show, with their column headings (units in the heading).
    title : str
        Figure title.
    """
    cells = [[str(r.get(k, "")) if r.get(k, "") != "" else "-" for k, _ in columns] for r in rows]
    heads = [h for _, h in columns]
    chars = [max(len(x) for x in [h] + [c[j] for c in cells]) + 2 for j, h in enumerate(heads)]
    width = 0.075 * sum(chars) + 0.3
    fig, ax = plt.subplots(figsize=(width, 0.3 * len(rows) + 0.9), layout="constrained")
    ax.set_axis_off()
    table = ax.table(cellText=cells, colLabels=heads, loc="center", cellLoc="center",
                     colWidths=[c / sum(chars) for c in chars])
    table.auto_set_font_size(False)
    table.set_fontsize(8)
    table.scale(1.0, 1.3)
    ax.set_title(title, fontsize=9)
    return fig


def _fmt(v, spec):
    return "" if v is None or v == "" else format(float(v), spec)


#: Columns of ``results/tables/table1.csv`` (SI units; ``difference_to_finer`` as a fraction,
#: blank on the finest level; ``delta0_m`` for the drum, ``discharge_rate_kg_s`` for hoppers).
TABLE_01_FIELDS = ["scene", "element_size_m", "elements", "wall_time_s", "difference_to_finer",
                   "compared", "delta0_m", "discharge_rate_kg_s"]


def table_01_rows(rows: list[dict]) -> list[dict]:
    """Table 1 rows formatted for :func:`table_figure` (sizes in mm, difference in %)."""
    out = []
    for r in rows:
        out.append({
            "scene": r["scene"], "size": _fmt(float(r["element_size_m"]) * 1e3, ".2f"),
            "elements": r["elements"], "wall": _fmt(r["wall_time_s"], ".0f"),
            "diff": "" if r["difference_to_finer"] == "" else
            _fmt(float(r["difference_to_finer"]) * 100, ".2f"),
            "delta0": "" if r["delta0_m"] == "" else _fmt(float(r["delta0_m"]) * 1e3, ".2f"),
            "W": _fmt(r["discharge_rate_kg_s"], ".3f"),
        })
    return out


TABLE_01_COLUMNS = [("scene", "scene"), ("size", "element size (mm)"), ("elements", "elements"),
                    ("wall", "wall time (s)"), ("diff", "diff. to finer (%)"),
                    ("delta0", "delta0 (mm)"), ("W", "W open outlet (kg/s)")]


SUMMARY_KEYS = [
    ("delta0_m", "max. flowing-layer thickness delta0", 1e3, "mm", ".2f"),
    ("delta_centre_m", "layer thickness at the surface midpoint", 1e3, "mm", ".2f"),
    ("repose_angle_deg", "dynamic angle of repose", 1.0, "deg", ".1f"),
    ("kinematic_residual", "kinematic residual max|u.n| / max|u|", 100.0, "%", ".2f"),
    ("area_error", "material area error", 100.0, "%", ".3f"),
    ("peak_surface_speed_m_s", "peak surface speed", 1.0, "m/s", ".3f"),
    ("centre_surface_speed_m_s", "surface speed at the midpoint", 1.0, "m/s", ".3f"),
    ("elements", "elements (triangles)", 1.0, "1", ".0f"),
    ("wall_time_s", "solver wall time", 1.0, "s", ".0f"),
    ("newton_iterations_total", "Newton iterations (total)", 1.0, "1", ".0f"),
    ("surface_steps", "free-surface steps", 1.0, "1", ".0f"),
]


def summary_rows(summary_path) -> list[dict]:
    """The main figures of a drum ``summary.json`` as display rows (quantity, value, unit),
    with the numerical parameters that set them (lambda, eta_min, element size)."""
    s = json.loads(Path(summary_path).read_text())
    rows = []
    for key, name, scale, unit, spec in SUMMARY_KEYS:
        if key in s and isinstance(s[key], int | float):
            rows.append({"quantity": name, "value": format(s[key] * scale, spec), "unit": unit})
    p = s.get("parameters", {})
    for key, name, unit in (("regularisation", "regularisation lambda", "1/s"),
                            ("viscosity_min", "viscosity floor eta_min (sets delta0)", "Pa s"),
                            ("size_surface", "element size in the layer", "m")):
        if key in p:
            rows.append({"quantity": name, "value": format(float(p[key]), "g"), "unit": unit})
    return rows


SUMMARY_COLUMNS = [("quantity", "quantity"), ("value", "value"), ("unit", "unit")]


def beverloo_figure(studies: list[dict], ratios: list[dict] | None = None):
    """(a) Steady-phase FEM discharge rate W against ``D0 - k d`` for each hopper study
    (records of :func:`granseg.studies.beverloo.beverloo_study`), log-log, with Beverloo's law at
    C = 0.58 and its ±30 % band (the acceptance band), Hagen's free-fall arch (mean orifice speed
    √(g D0) over the whole orifice at bulk density, Fr = 1), and each study's fitted exponent,
    C at exponent 5/2 and orifice Froude number Fr = W / (ρ π D0²/4 √(g D0)).
    (b) Fr of each study against D0 beside the correlations of
    :func:`granseg.discharge.correlations` recorded in the study (Beverloo with and without
    k d, Rose & Tanaka's band, Brown & Richards, Johanson in mass flow) and, with ``ratios``
    (:func:`granseg.discharge.compare_rates`), the model's rate ratio against their range."""
    with_fr = any("correlations_froude" in s for s in studies)
    fig, axes = plt.subplots(1, 2 if with_fr else 1, figsize=(11.5 if with_fr else 6.4, 5.4),
                             constrained_layout=True, squeeze=False)
    ax = axes[0, 0]
    lo = hi = None
    for s in studies:
        a = np.asarray(s["outlet_diameters_m"]) - s["beverloo_k"] * s["particle_diameter_m"]
        w = np.asarray(s["discharge_rates_kg_s"])
        ref = np.asarray(s["beverloo_reference_kg_s"])
        fr = s.get("orifice_froude")
        ax.loglog(a * 1e3, w, "o-",
                  label=(f"{s['scene']} FEM ({s.get('rheology', '')}): exponent "
                         f"{s['fitted_exponent']:.2f}, C(5/2) = "
                         f"{s['C_at_exponent_2.5']:.2f}"
                         + (f", Fr = {min(fr):.2f}-{max(fr):.2f}" if fr else "")))
        lo = a.min() if lo is None else min(lo, a.min())
        hi = a.max() if hi is None else max(hi, a.max())
        scale = ref / (s["beverloo_C_reference"] * a**2.5)  # rho sqrt(g), kg m-5/2 s-1
    if studies:
        aa = np.geomspace(lo, hi, 20)
        c0 = studies[0]["beverloo_C_reference"]
        wb = c0 * float(np.mean(scale)) * aa**2.5
        ax.loglog(aa * 1e3, wb, "k--", label=f"Beverloo, C = {c0:g}, k = "
                  f"{studies[0]['beverloo_k']:g}")
        ax.fill_between(aa * 1e3, 0.7 * wb, 1.3 * wb, color="0.85", label="Beverloo ±30 %")
        # Hagen's free-fall arch (Fr = 1): W = rho pi/4 D0^2 sqrt(g D0), D0 = a + k d
        k, d = studies[0]["beverloo_k"], studies[0]["particle_diameter_m"]
        d0 = aa + k * d
        wf = float(np.mean(scale)) * np.pi / 4 * d0**2.5
        ax.loglog(aa * 1e3, wf, "k:", label="free-fall arch, Fr = 1 (full orifice, no dilation)")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(mticker.ScalarFormatter())
        axis.set_minor_formatter(mticker.FormatStrFormatter("%g"))
    ax.set_xlabel("D0 - k d (mm)")
    ax.set_ylabel("steady discharge rate W (kg/s)")
    ax.set_title("(a) Hopper discharge rate against outlet size", fontsize=10)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14))
    if with_fr:
        _froude_panel(axes[0, 1], studies, ratios or [])
    return fig


def _froude_panel(ax, studies, ratios):
    """Orifice Froude numbers of the studies and of the correlations: Beverloo's (no angle
    dependence) in black over all outlets, the cone anchors in each hopper's colour."""
    d_all = sorted({d for s in studies for d in s["outlet_diameters_m"]})
    for key, ls, name in (("beverloo", "--", "Beverloo, k = 1.5 (flat bottom)"),
                          ("beverloo_k0", "-.", "Beverloo, k = 0")):
        vals = {d: v for s in studies for d, v in zip(s["outlet_diameters_m"],
                                                      s["correlations_froude"][key],
                                                      strict=True)}
        ax.plot(np.asarray(d_all) * 1e3, [vals[d] for d in d_all], ls=ls, color="k", lw=1.0,
                label=name)
    for i, s in enumerate(studies):
        colour = f"C{i}"
        d0 = np.asarray(s["outlet_diameters_m"]) * 1e3
        ax.plot(d0, s["orifice_froude"], "o-", color=colour,
                label=f"{s['scene']} FEM ({s.get('half_angle_deg', '?'):g} deg, "
                      f"{'/'.join(sorted(set(s.get('flow_modes', []))))} flow)")
        corr = s["correlations_froude"]
        ax.plot(d0, corr["brown_richards"], ls=":", color=colour, lw=1.4,
                label=f"Brown & Richards ({s['scene']})")
        if all(v is not None for v in corr["johanson"]):
            ax.plot(d0, corr["johanson"], ls=(0, (5, 2, 1, 2)), color=colour, lw=1.2,
                    label=f"Johanson, mass flow ({s['scene']})")
        rt = np.asarray(corr["rose_tanaka"])
        if np.any(rt[:, 1] > rt[:, 0]):
            ax.fill_between(d0, rt[:, 0], rt[:, 1], color=colour, alpha=0.15,
                            label=f"Rose & Tanaka ({s['scene']})")
    ax.axhline(1.0, color="k", lw=0.8, ls=":")
    lines = []
    for r in ratios:
        mr = r["model_ratio"]
        lo, hi = r["correlations"]["range"]
        lines.append(f"W({r['half_angles_deg'][0]:g} deg) / W({r['half_angles_deg'][1]:g} deg):"
                     f" model {min(mr):.2f}-{max(mr):.2f}, correlations {lo:.2f}-{hi:.2f}")
    if lines:
        ax.text(0.02, 0.98, "\n".join(lines), transform=ax.transAxes, fontsize=7, va="top")
    ax.set_xlabel("outlet diameter D0 (mm)")
    ax.set_ylabel("orifice Froude number W / (rho pi D0^2/4 sqrt(g D0))")
    ax.set_title("(b) Orifice Froude number against the correlations", fontsize=10)
    ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.0, 0.5))


def hopper_speed(res, path, stages=None) -> Path:
    """PNG of the velocity magnitude on the FEM mesh of a hopper discharge
    (:class:`granseg.fem.hopper.DischargeResult`) at selected stages, mirrored about the axis."""
    import matplotlib
    import matplotlib.tri as mtri

    cfg = res.config
    n = len(res.snapshots)
    stages = [0, n // 2, n - 1] if stages is None else stages
    stages = sorted(set(s for s in stages if 0 <= s < n))
    fig, axes = plt.subplots(1, len(stages), figsize=(3.6 * len(stages) + 1.0, 3.4),
                             squeeze=False, layout="constrained")
    vmax = max(float(np.max(np.hypot(*res.snapshots[s].velocity.T))) for s in stages)
    for ax, s in zip(axes[0], stages, strict=True):
        snap = res.snapshots[s]
        speed = np.hypot(snap.velocity[:, 0], snap.velocity[:, 1])
        norm = matplotlib.colors.LogNorm(vmin=max(vmax * 1e-4, 1e-9), vmax=vmax)
        for sign in (1, -1):
            tri = mtri.Triangulation(sign * snap.points[:, 0], snap.points[:, 1], snap.triangles)
            cs = ax.tripcolor(tri, np.maximum(speed, vmax * 1e-4), shading="gouraud", norm=norm,
                              cmap="viridis")
        ax.set_aspect("equal")
        ax.set_title(f"t = {res.times[s]:.2f} s, W = {res.rates[s]:.3f} kg/s", fontsize=9)
        ax.set_xlabel("r (m)")
    axes[0][0].set_ylabel("z (m)")
    fig.colorbar(cs, ax=axes[0].tolist(), label="|u| (m/s)", shrink=0.8)
    fig.suptitle(f"{cfg.half_angle_deg:g}° hopper, D0 = {cfg.outlet_diameter * 1e3:g} mm "
                 f"(assumed), index = {res.index[0]:.3f}", fontsize=10)
    return save_figure(fig, path, dpi=130)[0]
