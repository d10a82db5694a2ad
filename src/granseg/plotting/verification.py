"""ADS verification figure: error against grid size and against wall time, per scheme and case.

Reads the rows of ``results/verification/ads.csv`` (columns ``scheme, case, grid, error,
observed_order, mass_error, wall_time_s``). The grid is plotted as cells per direction: a numeric
``grid`` is used as is; a text such as ``"64x32"`` gives the geometric mean of its numbers.
"""

from __future__ import annotations

import csv
import re
from collections import defaultdict
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

COLUMNS = ("scheme", "case", "grid", "error", "observed_order", "mass_error", "wall_time_s")


def read_table(path: str | Path) -> list[dict]:
    """Rows of a verification CSV, numbers as float (empty cells as NaN)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if rows:
        missing = [c for c in COLUMNS if c not in rows[0]]
        if missing:
            raise ValueError(f"{path}: missing column {missing[0]!r}")
    for r in rows:
        for key in ("error", "observed_order", "mass_error", "wall_time_s"):
            r[key] = _number(r[key])
    return rows


def _number(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return float("nan")


def grid_size(grid) -> float:
    """Cells per direction of a ``grid`` entry (number, or text like ``"64x32"``)."""
    if isinstance(grid, (int, float, np.integer, np.floating)):
        return float(grid)
    numbers = [float(v) for v in re.findall(r"\d+(?:\.\d+)?", str(grid))]
    if not numbers:
        return float("nan")
    return float(np.prod(numbers) ** (1 / len(numbers)))


def figure_verification(rows):
    """Error vs grid size (a) and vs wall time (b), one line per (scheme, case).

    Parameters
    ----------
    rows : sequence of dict
        Verification rows (see module docstring).

    Returns
    -------
    matplotlib.figure.Figure
    """
    groups = defaultdict(list)
    for r in rows:
        groups[(str(r["scheme"]), str(r["case"]))].append(r)
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 4), layout="constrained")
    for k, ((scheme, case), rs) in enumerate(sorted(groups.items())):
        n = np.array([grid_size(r["grid"]) for r in rs])
        e = np.array([_number(r["error"]) for r in rs])
        w = np.array([_number(r["wall_time_s"]) for r in rs])
        order = np.array([_number(r["observed_order"]) for r in rs])
        ok = np.isfinite(n) & np.isfinite(e) & (e > 0)
        if not ok.any():
            continue
        i = np.argsort(n[ok])
        p = order[np.isfinite(order)]
        label = f"{scheme}: {case}" + (f" (order {p[-1]:.2f})" if p.size else "")
        style = dict(marker="os^vD<>"[k % 7], color=f"C{k % 10}")
        a.loglog(n[ok][i], e[ok][i], label=label, **style)
        good = ok & np.isfinite(w) & (w > 0)
        if good.any():
            j = np.argsort(w[good])
            b.loglog(w[good][j], e[good][j], **style)
    a.set_xlabel("cells per direction")
    a.set_ylabel("error")
    a.set_title("(a) error vs grid", fontsize=10)
    b.set_xlabel("wall time (s)")
    b.set_title("(b) error vs wall time", fontsize=10)
    for ax in (a, b):
        ax.grid(alpha=0.3, which="both")
    if groups:
        a.legend(fontsize=7)
    return fig
