"""Shared helpers of the studies: timing, the paper-scheme variant, CSV output."""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np

from .. import io as gio
from ..ads import schemes as _schemes
from ..ads.lax_wendroff import LaxWendroffScheme
from ..ads.verification import warm_up  # noqa: F401 (the studies' warm-up)

#: The labelled variant of the paper's scheme: the percolation term as a central difference of
#: the flux ``|Delta_y v_x| c (1 - c)``, zero at boundary nodes (an alternative reading of "zero
#: segregation flux on the boundary"; not the paper's eqs. 18-20).
LW_FLUX_VARIANT = LaxWendroffScheme(
    "liu-lax-wendroff-fluxbc (variant)", backend="numba", percolation_form="flux",
    alternative=_schemes.DEFAULT_SCHEME,
    description="paper eqs. (6)-(17), percolation as a central flux difference with zero flux "
    "at boundary nodes (variant reading, not as published)",
)


def scheme_names(include_variant: bool = True) -> list:
    """Every registered scheme name, plus the labelled variant object."""
    names = list(_schemes.SCHEMES)
    return names + ([LW_FLUX_VARIANT] if include_variant else [])


def label(scheme) -> str:
    """Printable name of a scheme name or scheme object."""
    return scheme if isinstance(scheme, str) else scheme.name


class Timer:
    """Wall and CPU seconds of a ``with`` block (``wall_s``, ``cpu_s``)."""

    def __enter__(self):
        self.w0, self.c0 = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc):
        self.wall_s = time.perf_counter() - self.w0
        self.cpu_s = time.process_time() - self.c0
        return False


def _fmt(v):
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (float, np.floating)):
        return "" if np.isnan(v) else f"{float(v):.6g}"
    if v is None:
        return ""
    return str(v)


def write_csv(rows: list[dict], path, columns: list[str] | None = None) -> Path:
    """Rows as CSV (atomic, :func:`granseg.io.write_csv`), columns in first-seen order unless
    given; floats to 6 significant digits (``inf`` kept), NaN and None as empty cells, booleans
    true/false."""
    if columns is None:
        columns = []
        for r in rows:
            columns += [k for k in r if k not in columns]
    return gio.write_csv([{k: _fmt(r.get(k)) for k in columns} for r in rows], path, columns)


def read_csv(path) -> list[dict]:
    """Rows of a CSV written by :func:`write_csv` (strings; empty cells as '')."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
