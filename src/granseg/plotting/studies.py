"""Figures of the work-precision studies and of the stability map.

:func:`figure_work_precision` plots error against wall time: one panel per ADS case (every scheme
a line through its grids, coarsest first; on the lens drum the error against the default-scheme
reference solid, against the paper's-scheme reference dashed, and for the paper's scheme the
reference-free lower bound ``c0 |fines relative change|`` dotted) and a panel of the FEM drum
levels (Table 1 metric, velocity L2 norm and the centre-line c_s error against the finest level,
over the FEM wall time). :func:`figure_stability_map` shows the map as a coloured matrix: one
row per case and value, one column per scheme (or the FEM solver), colour = outcome.
"""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

#: Outcome classes of the stability map, in plotting order, with their colours.
OUTCOMES = {
    "ok": "#4daf4a",
    "clipped": "#ffd92f",
    "inaccurate": "#ff7f00",
    "not converged": "#a6cee3",
    "stopped with error": "#e41a1c",
}


def read_rows(path: str | Path) -> list[dict]:
    """Rows of a study CSV (strings; numbers converted by the figure functions)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _num(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def _series(rows, case, scheme, key="error", time_key="wall_time_s"):
    sel = [r for r in rows if r["case"] == case and r["scheme"] == scheme
           and r.get("role", "study") in ("study", "")]
    sel.sort(key=lambda r: _num(r["resolution"]))
    return np.array([_num(r[time_key]) for r in sel]), np.array([_num(r[key]) for r in sel])


def figure_work_precision(ads_rows: list[dict], fem_rows: list[dict]):
    """Error against wall time for each ADS case and the FEM levels (see the module docstring)."""
    cases = list(dict.fromkeys(r["case"] for r in ads_rows))
    schemes = list(dict.fromkeys(r["scheme"] for r in ads_rows))
    colours = dict(zip(schemes, plt.cm.tab10(np.arange(len(schemes)) % 10), strict=True))
    n = len(cases) + (1 if fem_rows else 0)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 4.0), squeeze=False)
    for ax, case in zip(axes[0], cases, strict=False):
        for s in schemes:
            t, e = _series(ads_rows, case, s)
            if t.size == 0:
                continue
            ax.loglog(t, e, "o-", color=colours[s], label=s, ms=4)
            if case == "lens-drum":
                key = next((k for k in ads_rows[0] if k.startswith("error_vs_")
                            and k != "error_vs_muscl-vanleer"), None)
                if key:
                    t2, e2 = _series(ads_rows, case, s, key=key)
                    ax.loglog(t2, e2, "x--", color=colours[s], ms=4, lw=0.8)
                if s == "liu-lax-wendroff" and "error_lower_bound_conservation" in ads_rows[0]:
                    t3, e3 = _series(ads_rows, case, s, key="error_lower_bound_conservation")
                    ax.loglog(t3, e3, ":", color=colours[s], lw=1.5)
        title = case + (" (solid: vs default ref., dashed: vs paper ref.,\ndotted: paper "
                        "scheme's lower bound c0 |mass change|)" if case == "lens-drum" else "")
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("error")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].legend(fontsize=6)
    if fem_rows:
        ax = axes[0][-1]
        sel = sorted((r for r in fem_rows if r.get("role") == "study"),
                     key=lambda r: -_num(r["resolution"]))
        t = np.array([_num(r["wall_time_s"]) for r in sel])
        for key, lab, m in (("error", "Table 1 surface-velocity metric", "o-"),
                            ("velocity_l2_rel", "velocity field, relative L2", "s-"),
                            ("profile_error", "centre-line c_s (ADS on each level)", "^-")):
            ax.loglog(t, [_num(r[key]) for r in sel], m, label=lab, ms=4)
        for r, ti in zip(sel, t, strict=True):
            ax.annotate(f"h={_num(r['resolution']) * 1e3:g} mm", (ti, _num(r["error"])),
                        fontsize=6)
        ax.set_title("FEM drum levels vs the finest level", fontsize=8)
        ax.set_xlabel("FEM wall time (s)")
        ax.set_ylabel("difference to the finest level")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    return fig


def outcome(row: dict) -> str:
    """Outcome class of a map row (a key of :data:`OUTCOMES`)."""
    mode = row.get("failure_mode", "")
    if mode.endswith("Error"):
        return "stopped with error"
    if mode.startswith("clipping"):
        return "clipped"
    if mode.startswith("inaccurate"):
        return "inaccurate"
    if row.get("converged") == "false":
        return "not converged"
    return "ok"


def figure_stability_map(rows: list[dict]):
    """The stability map as a coloured matrix (case and value x scheme)."""
    labels = list(dict.fromkeys(f"{r['study']}: {r['case']} = {r['value']}" for r in rows))
    cols = list(dict.fromkeys(r["scheme"] for r in rows))
    grid = np.full((len(labels), len(cols)), -1)
    names = list(OUTCOMES)
    for r in rows:
        i = labels.index(f"{r['study']}: {r['case']} = {r['value']}")
        grid[i, cols.index(r["scheme"])] = names.index(outcome(r))
    fig, ax = plt.subplots(figsize=(3.0 + 1.6 * len(cols), 0.9 + 0.19 * len(labels)))
    from matplotlib.colors import ListedColormap

    cmap = ListedColormap(["#ffffff"] + list(OUTCOMES.values()))
    ax.imshow(grid + 1, cmap=cmap, vmin=0, vmax=len(names), aspect="auto",
              interpolation="nearest")
    ax.set_yticks(range(len(labels)))
    ax.set_yticklabels(labels, fontsize=6)
    ax.set_xticks(range(len(cols)))
    ax.set_xticklabels(cols, fontsize=7, rotation=20, ha="right")
    for name, colour in OUTCOMES.items():
        ax.plot([], [], "s", color=colour, label=name)
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("stability map (white: not run)", fontsize=8)
    fig.tight_layout()
    return fig
