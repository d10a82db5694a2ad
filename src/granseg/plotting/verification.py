"""ADS verification figure: error against grid size and against wall time, per scheme and case.

Reads the rows of ``results/verification/ads.csv`` (columns ``scheme, case, grid, error,
observed_order, mass_error, wall_time_s``). The grid is plotted as the number of cells along the
refined direction: a numeric ``grid`` is used as is; a text such as ``"64x2"`` gives its largest
number (a 1-D case run on a 64 x 2 grid counts as 64 cells).
"""

from __future__ import annotations

import csv
import re
from collections import defaultdict
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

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
    """Cells along the refined direction of a ``grid`` entry (number, or text like ``"64x2"``)."""
    if isinstance(grid, (int, float, np.integer, np.floating)):
        return float(grid)
    numbers = [float(v) for v in re.findall(r"\d+(?:\.\d+)?", str(grid))]
    if not numbers:
        return float("nan")
    return max(numbers)


def figure_verification(rows):
    """Error vs grid size (top row) and vs wall time (bottom row), one column per case.

    Cases run on a single grid (exactness or conservation checks, no order to observe) are
    listed in a note under the figure with their largest error; the numbers are in the table.
    Wall times are as recorded: a scheme's first case may include its JIT compilation.

    Parameters
    ----------
    rows : sequence of dict
        Verification rows (see module docstring).

    Returns
    -------
    matplotlib.figure.Figure
    """
    by_case = defaultdict(lambda: defaultdict(list))
    for r in rows:
        by_case[str(r["case"])][str(r["scheme"])].append(r)
    refined = [c for c, sch in by_case.items() if max(len(v) for v in sch.values()) > 1]
    single = [c for c in by_case if c not in refined]
    schemes = sorted({str(r["scheme"]) for r in rows})
    style = {name: dict(marker="os^vD<>"[k % 7], color=f"C{k % 10}")
             for k, name in enumerate(schemes)}
    ncol = max(len(refined), 1)
    fig, axes = plt.subplots(2, ncol, figsize=(3.6 * ncol, 6.4), squeeze=False,
                             layout="constrained")
    for j, case in enumerate(refined):
        top, bottom = axes[0, j], axes[1, j]
        for scheme, rs in sorted(by_case[case].items()):
            n = np.array([grid_size(r["grid"]) for r in rs])
            e = np.array([_number(r["error"]) for r in rs])
            w = np.array([_number(r["wall_time_s"]) for r in rs])
            p = np.array([_number(r["observed_order"]) for r in rs])
            ok = np.isfinite(n) & np.isfinite(e) & (e > 0)
            if not ok.any():
                continue
            i = np.argsort(n[ok])
            p = p[np.isfinite(p)]
            top.loglog(n[ok][i], e[ok][i], label=f"{scheme}" + (f" ({p[0]:.2f})" if p.size else ""),
                       **style[scheme])
            good = ok & np.isfinite(w) & (w > 0)
            if good.any():  # joined in grid order, like the top row
                k = np.argsort(n[good])
                bottom.loglog(w[good][k], e[good][k], **style[scheme])
        top.set_title(case, fontsize=10)
        top.set_xlabel("cells along the refined direction", fontsize=8)
        bottom.set_xlabel("wall time (s)", fontsize=8)
        top.legend(fontsize=6, title="scheme (observed order)", title_fontsize=6)
        sizes = sorted({grid_size(r["grid"]) for rs in by_case[case].values() for r in rs})
        top.xaxis.set_major_locator(FixedLocator(sizes))
        top.xaxis.set_major_formatter(ScalarFormatter())
        for ax in (top, bottom):
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.grid(alpha=0.3, which="both")
            ax.tick_params(labelsize=7)
    axes[0, 0].set_ylabel("error")
    axes[1, 0].set_ylabel("error")
    if single:
        worst = {c: max(_number(r["error"]) for rs in by_case[c].values() for r in rs)
                 for c in single}
        note = "; ".join(f"{c}: max error {v:.1e}" for c, v in worst.items())
        fig.text(0.5, -0.01, f"single-grid cases - {note}", ha="center", va="top", fontsize=7)
    return fig
