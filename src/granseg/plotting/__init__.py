"""Figures of granseg, one module per figure family, all written atomically.

* :mod:`granseg.plotting.profiles` - centre-line profiles, reference data and the grid study;
* :mod:`granseg.plotting.drum` - drum figures (paper Figs. 5, 6, 7);
* :mod:`granseg.plotting.verification` - ADS verification (error vs grid and vs wall time).

Every figure function returns a :class:`matplotlib.figure.Figure`; :func:`save_figure` writes it
to one or more files (format from the extension) through a temporary file renamed into place, so
an interrupted run never leaves a truncated figure. Matplotlib runs on the non-interactive Agg
backend.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from .. import io, metadata  # noqa: E402

_METADATA = {
    "png": lambda: {"Software": metadata.source("figure")},
    "pdf": lambda: {"Creator": metadata.source("figure"), "CreationDate": None},
}


def save_figure(fig, *paths: str | Path, dpi: int = 150) -> list[Path]:
    """Save ``fig`` to each of ``paths`` atomically, then close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    *paths : path-like
        Targets; the extension (``.png``, ``.pdf``, ``.svg``) selects the format.
    dpi : int
        Resolution of raster formats, dots per inch.

    Returns
    -------
    list of Path
        The files written.
    """
    written = []
    try:
        for path in paths:
            path = Path(path)
            fmt = path.suffix.lstrip(".").lower()
            # Creator/Software metadata without a timestamp keeps reruns comparable.
            meta = _METADATA.get(fmt, lambda: None)()
            with io.atomic_path(path) as tmp:
                fig.savefig(tmp, format=fmt, dpi=dpi, metadata=meta)
            written.append(path)
    finally:
        plt.close(fig)
    return written
