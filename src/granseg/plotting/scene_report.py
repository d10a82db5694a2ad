"""One-page report of a scene (results/<scene>/report.png and .pdf).

A page answers "will my blend segregate in my hopper (or drum)?" from the scene's own outputs:
the geometry, the flow (speed map; a hopper's flow mode and discharge rate against the
correlation it is closest to, :mod:`granseg.discharge`; a drum's flowing-layer depth δ0 and
repose angle), the segregation outcome (a hopper's x_i/x_f vs M/M_total and a snapshot of c_s; a
drum's steady c_s and its centre-line profile), the parameters with their sources, and the
run's error and time figures (FEM mass balance or kinematic residual, ADS fines balance, wall
times from the jobs' benchmark files).

:func:`hopper_page` and :func:`drum_page` return a :class:`matplotlib.figure.Figure`;
:func:`read_benchmarks` reads the wall times.
"""

from __future__ import annotations

import csv
import math
import textwrap
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.patches import Circle

from .. import discharge
from .profiles import centre_line, centre_line_path, field_at

PAGE = (8.27, 11.69)  # in, A4 portrait
CMAP = "viridis"


def read_benchmarks(paths: dict) -> dict:
    """Wall time (s) of each job from its Snakemake benchmark file ``{job: path}``; a missing
    file is left out (a job whose output was already there)."""
    out = {}
    for job, path in paths.items():
        p = Path(path)
        if not p.is_file():
            continue
        with p.open() as fh:
            rows = list(csv.DictReader(fh, delimiter="\t"))
        if rows:
            out[job] = float(rows[0]["s"])
    return out


def _flow_speed(flow: xr.Dataset, time_index: int = 0):
    """``(x, y, speed)`` of a contract flow file, speed masked outside the material."""
    ds = flow.isel(time=time_index) if "time" in flow.dims else flow
    speed = np.hypot(ds["velocity_x"].values, ds["velocity_y"].values)
    if "material_fraction" in ds:
        speed = np.where(ds["material_fraction"].values > 0.5, speed, np.nan)
    return ds["x"].values, ds["y"].values, np.ma.masked_invalid(speed)


def _text(ax, title: str, lines: list[str], size: float = 6.5, width: int = 56) -> None:
    ax.set_axis_off()
    ax.set_title(title, fontsize=9, loc="left")
    wrapped = [w for line in lines for w in (textwrap.wrap(line, width,
                                                           subsequent_indent="   ") or [""])]
    ax.text(0.0, 1.0, "\n".join(wrapped), va="top", ha="left", fontsize=size,
            family="monospace", transform=ax.transAxes)


def _parameters(ax, rows: list[dict]) -> None:
    """The parameters table: quantity, value, source."""
    lines = [f"{r['quantity'][:24]:<24} {r['value']:>13}  {r['source']}" for r in rows]
    _text(ax, "Parameters (value, source)", lines, size=6.0, width=72)


def _page(title: str, subtitle: str):
    fig = plt.figure(figsize=PAGE, layout="constrained")
    fig.suptitle(f"{title}\n{subtitle}", fontsize=11)
    grid = fig.add_gridspec(3, 2, height_ratios=[1.15, 1.0, 1.05])
    return fig, grid


def _check_lines(errors: list[tuple[str, float]], times: dict) -> list[str]:
    lines = [f"{name}: {value:.3g}" for name, value in errors]
    if times:
        lines += [f"wall time {job}: {s:.1f} s" for job, s in times.items()]
        lines.append(f"wall time, all jobs: {sum(times.values()):.0f} s")
    return lines


# --------------------------------------------------------------------------------------------
# Hopper
# --------------------------------------------------------------------------------------------


def _hopper_outline(ax, g: dict, zc: float | None, top: float) -> None:
    """Vessel wall, outlet and fill line of a hopper section (mm), mirrored about the axis."""
    t = math.tan(math.radians(g["half_angle"]))
    r0 = 0.5 * g["outlet_diameter"]
    z = np.linspace(0.0, top, 200)
    rw = r0 + np.minimum(z, zc if zc else top) * t
    for s in (-1, 1):
        ax.plot(s * rw * 1e3, z * 1e3, "k-", lw=1.4)
    h = g["fill_height"]
    rh = r0 + min(h, zc if zc else h) * t
    ax.plot([-rh * 1e3, rh * 1e3], [h * 1e3, h * 1e3], color="tab:brown", lw=1.0, ls="--")
    ax.plot([-r0 * 1e3, r0 * 1e3], [0, 0], color="tab:red", lw=2.5)
    ax.set_aspect("equal")
    ax.set_xlabel("r (mm)")
    ax.set_ylabel("z above the outlet (mm)")


def hopper_page(*, name: str, geometry: dict, cylinder_height: float | None, summary: dict,
                flow: xr.Dataset, samples: tuple, concentration: xr.Dataset,
                parameters: list[dict], density: float, gravity: float, particle_diameter: float,
                times: dict):
    """The one-page report of a hopper scene.

    Parameters
    ----------
    name : str
        Scene name.
    geometry : dict
        ``scenes.<name>.geometry`` (half_angle deg, outlet_diameter m, fill_height m, optional
        height m).
    cylinder_height : float or None
        Height of the cone-cylinder junction above the outlet, m.
    summary : dict
        The FEM discharge summary (``flow/summary.json``).
    flow : xarray.Dataset
        The exported flow (``flow/fields.nc``; r along x, z along y).
    samples : tuple
        ``(m, x, header)`` of the report run's discharged samples (x_i/x_f vs M/M_total).
    concentration : xarray.Dataset
        The report run's ADS result (snapshot of c_s at mid-discharge).
    parameters : list of dict
        Rows ``quantity, value, source``.
    density, gravity, particle_diameter : float
        Bulk density (kg m-3), gravity (m s-2) and the large-particle diameter (m) of the
        Beverloo comparison.
    times : dict
        Wall time (s) by job.
    """
    g = geometry
    top = g.get("height") or 1.15 * g["fill_height"]
    W = float(summary["discharge_rate_kg_s"])
    mode = summary.get("flow_mode", "?")
    cmp = discharge.compare(W, D0=g["outlet_diameter"], d=particle_diameter, density=density,
                            gravity=gravity, half_angle_deg=g["half_angle"],
                            mass_flow=mode == "mass")
    best = cmp["closest"]
    m, x, header = samples
    xf = float(header.get("initial_fines", concentration.attrs.get("initial_fines", np.nan)))
    fig, grid = _page(f"Scene {name}: conical hopper, {g['half_angle']:g} deg half-angle",
                      f"{mode} flow, W = {W:.3g} kg/s = {W / best['W_kg_s']:.2f} x "
                      f"{best['name']}; outflow x_i/x_f from {np.min(x):.2f} to "
                      f"{np.max(x):.2f}")
    ax = fig.add_subplot(grid[0, 0])
    _hopper_outline(ax, g, cylinder_height, top)
    zc_text = (f", cylinder from z = {cylinder_height * 1e3:.0f} mm" if cylinder_height
               else ", no cylinder")
    ax.set_title(f"Geometry (red: outlet; dashed: fill at {g['fill_height'] * 1e3:g} mm)\n"
                 f"theta = {g['half_angle']:g} deg, D0 = {g['outlet_diameter'] * 1e3:g} mm"
                 f"{zc_text}", fontsize=8)

    ax = fig.add_subplot(grid[0, 1])
    r, z, speed = _flow_speed(flow, 0)
    rr = np.concatenate([-r[::-1], r])
    im = ax.pcolormesh(rr * 1e3, z * 1e3, np.ma.concatenate([speed[:, ::-1], speed], axis=1),
                       cmap="magma", shading="auto", rasterized=True)
    _hopper_outline(ax, g, cylinder_height, top)
    fig.colorbar(im, ax=ax, shrink=0.8, label="speed (m/s)")
    ax.set_title("Flow: speed at the opening (FEM)", fontsize=9)

    ax = fig.add_subplot(grid[1, 0])
    ax.plot(m, x, "-", marker=".", color="tab:blue")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("M / M_total (discharged share of the load)")
    ax.set_ylabel("x_i / x_f")
    ax.set_xlim(0, 1)
    ax.set_title(f"Segregation: discharged samples, x_f = {xf:g}", fontsize=9)

    ax = fig.add_subplot(grid[1, 1])
    mf = concentration["discharged_mass_fraction"].values
    k = int(np.argmin(np.abs(mf - 0.5)))
    c = concentration["concentration_small"].values[k]
    rc, zc_ = concentration.x.values, concentration.y.values
    im = ax.pcolormesh(np.concatenate([-rc[::-1], rc]) * 1e3, zc_ * 1e3,
                       np.concatenate([c[:, ::-1], c], axis=1), cmap=CMAP, vmin=0,
                       vmax=max(2 * xf, float(np.nanmax(c))), shading="auto", rasterized=True)
    _hopper_outline(ax, g, cylinder_height, top)
    fig.colorbar(im, ax=ax, shrink=0.8, label="c_s")
    ax.set_title(f"c_s at M/M_total = {mf[k]:.2f} (t = {float(concentration.time[k]):.2f} s)",
                 fontsize=9)

    jenike = summary.get("jenike_critical_half_angle_deg")
    jtext = (", ".join(f"{v:.1f}" for v in jenike.values()) if isinstance(jenike, dict)
             else f"{jenike}")
    flow_lines = [
        f"flow mode: {mode} (index {summary.get('flow_mode_index', float('nan')):.2f}; Jenike "
        f"critical half-angle {jtext} deg)",
        f"discharge rate W = {W:.4g} kg/s, orifice Froude number Fr = {cmp['froude']:.3f}",
        "correlations (Fr; W / W_corr):",
        *[f"  {row['name']}: Fr = {row['froude']:.3f}; {row['ratio']:.2f}"
          for row in cmp["rows"]],
        f"closest: {best['name']} (sources: granseg.discharge; formulae as commonly quoted)",
        f"discharged {summary.get('discharged_fraction', float('nan')):.1%} of the load in "
        f"{summary.get('discharge_time_s', float('nan')):.2f} s ({summary.get('end_reason', '')})",
        "",
        "Errors",
        *_check_lines([("FEM mass balance error", float(summary["mass_balance_error"])),
                       ("ADS fines balance (relative change)",
                        float(header.get("fines_relative_change", "nan")))], {}),
        "",
        "Times",
        *_check_lines([], times),
    ]
    _text(fig.add_subplot(grid[2, 0]), "Flow, errors and times", flow_lines)
    _parameters(fig.add_subplot(grid[2, 1]), parameters)
    return fig


# --------------------------------------------------------------------------------------------
# Drum
# --------------------------------------------------------------------------------------------


def _chord_offset(radius: float, fill: float) -> float:
    """Height c of the chord (above the centre) that leaves ``fill`` of the disk below it."""
    lo, hi = -radius, radius
    for _ in range(80):
        c = 0.5 * (lo + hi)
        a = radius**2 * math.acos(-c / radius) + c * math.sqrt(radius**2 - c**2)
        lo, hi = (c, hi) if a < fill * math.pi * radius**2 else (lo, c)
    return 0.5 * (lo + hi)


def _drum_outline(ax, radius: float) -> None:
    R = radius * 1e3
    ax.add_patch(Circle((0, 0), R, fill=False, color="k", lw=1.2))
    ax.set_xlim(-1.05 * R, 1.05 * R)
    ax.set_ylim(-1.05 * R, 1.05 * R)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")


def drum_page(*, name: str, geometry: dict, rotation_rate: float, summary: dict,
              flow: xr.Dataset, concentration: xr.Dataset, parameters: list[dict],
              times: dict):
    """The one-page report of a drum scene.

    Parameters
    ----------
    name : str
        Scene name.
    geometry : dict
        ``scenes.<name>.geometry`` (radius m, fill_fraction 1).
    rotation_rate : float
        omega, rad/s.
    summary : dict
        The FEM flow summary (``flow/summary.json``: delta0_m, repose_angle_deg, ...).
    flow : xarray.Dataset
        The exported flow on the ADS grid (``flow/fields.nc``).
    concentration : xarray.Dataset
        The baseline ADS run (steady state last).
    parameters : list of dict
        Rows ``quantity, value, source``.
    times : dict
        Wall time (s) by job.
    """
    R, f = geometry["radius"], geometry["fill_fraction"]
    d0, angle = float(summary["delta0_m"]), float(summary["repose_angle_deg"])
    z, c, t = centre_line(concentration, R)
    c0 = float(concentration.attrs.get("initial_fines", np.nan))
    fig, grid = _page(f"Scene {name}: rotating drum, R = {R * 1e3:g} mm, {f:.0%} full, "
                      f"omega = {rotation_rate:g} rad/s",
                      f"delta0 = {d0 * 1e3:.1f} mm, repose angle {angle:.1f} deg; steady "
                      f"centre-line c_s from {np.min(c):.2f} to {np.max(c):.2f}")
    ax = fig.add_subplot(grid[0, 0])
    _drum_outline(ax, R)
    h = _chord_offset(R, f)
    half = math.sqrt(R**2 - h**2)
    xs = np.linspace(-half, half, 200)
    ax.fill_between(xs * 1e3, -np.sqrt(np.maximum(R**2 - xs**2, 0.0)) * 1e3, h * 1e3,
                    color="tan", alpha=0.5, lw=0)
    ax.plot([-half * 1e3, half * 1e3], [h * 1e3, h * 1e3], color="tab:brown", ls="--")
    ax.add_patch(Circle((0, 0), R * 1e3, fill=False, color="k", lw=1.2))
    ax.set_title(f"Geometry: fill {f:.0%} at rest (dashed), counter-clockwise rotation",
                 fontsize=9)

    ax = fig.add_subplot(grid[0, 1])
    x, y, speed = _flow_speed(flow)
    im = ax.pcolormesh(x * 1e3, y * 1e3, speed, cmap="magma", shading="nearest",
                       rasterized=True)
    _drum_outline(ax, R)
    fig.colorbar(im, ax=ax, shrink=0.8, label="speed (m/s)")
    ax.set_title("Flow: steady speed (FEM, on the ADS grid)", fontsize=9)

    ax = fig.add_subplot(grid[1, 0])
    ax.plot(c, z, "-", color="tab:blue")
    ax.axvline(c0, color="0.6", lw=0.8, label=f"well mixed, c_s = {c0:g}")
    ax.set_xlabel("c_s (small-particle concentration)")
    ax.set_ylabel("depth below the surface / R0 (centre line)")
    ax.set_xlim(0, 1)
    ax.legend(fontsize=7)
    ax.set_title(f"Segregation: steady centre line (t = {t:g} s)", fontsize=9)

    ax = fig.add_subplot(grid[1, 1])
    tt, cc = field_at(concentration, None)
    im = ax.pcolormesh(concentration["x"].values * 1e3, concentration["y"].values * 1e3,
                       np.ma.masked_invalid(cc), cmap=CMAP, vmin=0, vmax=1, shading="nearest",
                       rasterized=True)
    path = centre_line_path(concentration, R, tt) * 1e3
    ax.plot(path[:, 0], path[:, 1], "w--", lw=1.0)
    _drum_outline(ax, R)
    fig.colorbar(im, ax=ax, shrink=0.8, label="c_s")
    ax.set_title("Snapshot: steady c_s (dashed: centre line)", fontsize=9)

    lines = [
        f"flowing-layer depth delta0 = {d0 * 1e3:.2f} mm (delta0 / R = {d0 / R:.3f})",
        f"dynamic angle of repose = {angle:.2f} deg",
        f"peak surface speed = {float(summary.get('peak_surface_speed_m_s', np.nan)):.3g} m/s"
        f" (omega R = {rotation_rate * R:.3g} m/s)",
        f"FEM elements: {summary.get('elements', '?')}",
        "",
        "Errors",
        *_check_lines([("FEM kinematic residual (surface)", float(summary["kinematic_residual"])),
                       ("FEM fill area error", float(summary["area_error"])),
                       ("ADS fines balance (relative change)",
                        float(concentration.attrs.get("fines_relative_change", np.nan)))], {}),
        "",
        "Times",
        *_check_lines([], times),
    ]
    _text(fig.add_subplot(grid[2, 0]), "Flow, errors and times", lines)
    _parameters(fig.add_subplot(grid[2, 1]), parameters)
    return fig


# --------------------------------------------------------------------------------------------
# From the scene's files
# --------------------------------------------------------------------------------------------


def page(kind: str, inputs: dict, params: dict):
    """The report of a scene of ``kind`` from its files and the report rule's params.

    ``inputs``: ``summary`` (flow/summary.json), ``flow`` (flow/fields.nc), ``concentration``
    (the ADS result) and, for a hopper, ``samples`` (its discharge-curve CSV). ``params``:
    ``name``, ``geometry``, ``parameters``, ``benchmarks`` and, for a hopper,
    ``cylinder_height``, ``density``, ``gravity``, ``particle_diameter``; for a drum
    ``rotation_rate``.
    """
    import json

    from .. import hopper_ads, io

    summary = json.loads(Path(inputs["summary"]).read_text())
    times = read_benchmarks(params["benchmarks"])
    with io.open_dataset(inputs["flow"]) as flow, io.open_dataset(inputs["concentration"]) as c:
        flow, c = flow.load(), c.load()
    common = {"name": params["name"], "geometry": params["geometry"], "summary": summary,
              "flow": flow, "concentration": c, "parameters": params["parameters"],
              "times": times}
    if kind == "hopper":
        return hopper_page(**common, cylinder_height=params["cylinder_height"],
                           samples=hopper_ads.read_curve_csv(inputs["samples"]),
                           density=params["density"], gravity=params["gravity"],
                           particle_diameter=params["particle_diameter"])
    return drum_page(**common, rotation_rate=params["rotation_rate"])
