"""Calibration of the percolation length against a reference discharge curve, and the curve CSVs.

Calibration error (paper Fig. 9): the mean absolute difference of ``x_i / x_f`` between a model
curve and a reference curve, the model linearly interpolated at the reference points inside the
model's range of ``M / M_total`` (:func:`mean_abs_difference`); :func:`calibrate` takes the
optimum of a sweep. A synthetic-twin reference is a model curve plus seeded noise
(:func:`add_noise`). Curves are CSV files with ``# key: value`` provenance lines
(:func:`write_curve_csv`, :func:`read_curve_csv`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import io
from ..errors import ContractError, ParameterError

#: Columns of a discharge curve CSV.
CURVE_COLUMNS = ("mass_fraction_discharged", "fines_ratio")




def mean_abs_difference(m, x, ref_m, ref_x) -> float:
    """Mean ``|x_model - x_ref|`` over the reference points inside the model's range of ``m``."""
    m, x, ref_m, ref_x = (np.asarray(a, float) for a in (m, x, ref_m, ref_x))
    inside = (ref_m >= m.min()) & (ref_m <= m.max())
    if not inside.any():
        raise ParameterError("the reference curve does not overlap the model's discharged range "
                             f"[{m.min():.3g}, {m.max():.3g}]")
    return float(np.mean(np.abs(np.interp(ref_m[inside], m, x) - ref_x[inside])))


def calibrate(percolation_lengths, errors) -> dict:
    """Optimum of a sweep: ``{"S_opt", "error_opt", "index", "step"}`` (``step`` = the largest
    spacing of the sweep next to the optimum, m)."""
    s = np.asarray(percolation_lengths, float)
    e = np.asarray(errors, float)
    if s.size != e.size or s.size == 0 or not np.all(np.isfinite(e)):
        raise ParameterError(f"calibration needs finite errors for every S, got {e.tolist()!r}")
    order = np.argsort(s)
    s, e = s[order], e[order]
    i = int(np.argmin(e))
    near = [abs(s[j] - s[i]) for j in (i - 1, i + 1) if 0 <= j < s.size]
    return {"S_opt": float(s[i]), "error_opt": float(e[i]), "index": i,
            "step": float(max(near)) if near else 0.0}


def add_noise(x, noise: float, seed: int) -> np.ndarray:
    """``x`` plus Gaussian noise of standard deviation ``noise`` (seeded, reproducible)."""
    if not np.isfinite(noise) or noise < 0:
        raise ParameterError(f"noise must be a non-negative number, got {noise!r}")
    return np.asarray(x, float) + noise * np.random.default_rng(seed).standard_normal(np.size(x))


def write_curve_csv(path, m, x, header: dict) -> Path:
    """Write a discharge curve with ``# key: value`` provenance lines (``source`` required)."""
    if "source" not in header:
        raise ParameterError("a reference curve needs a 'source' provenance line")
    lines = [f"# {k}: {' '.join(str(v).split())}" for k, v in header.items()]
    lines.append(",".join(CURVE_COLUMNS))
    lines += [f"{a:.8g},{b:.8g}" for a, b in zip(m, x, strict=True)]
    return io.write_text("\n".join(lines) + "\n", path)


def read_curve_csv(path) -> tuple[np.ndarray, np.ndarray, dict]:
    """``(m, x, header)`` of a discharge-curve CSV; a missing ``# source:`` line or bad columns
    raise :class:`ContractError`."""
    header, rows, cols = {}, [], None
    for n, line in enumerate(Path(path).read_text().splitlines(), 1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            k, _, v = s[1:].partition(":")
            header[k.strip()] = v.strip()
        elif cols is None:
            cols = tuple(c.strip() for c in s.split(","))
            if cols != CURVE_COLUMNS:
                raise ContractError(f"{path}: columns {cols!r}, expected {CURVE_COLUMNS!r}")
        else:
            try:
                rows.append([float(v) for v in s.split(",")])
            except ValueError:
                raise ContractError(f"{path}: line {n} is not two numbers: {s!r}") from None
    if "source" not in header:
        raise ContractError(f"{path}: no '# source: ...' provenance line")
    if not rows:
        raise ContractError(f"{path}: no data rows")
    a = np.asarray(rows, float)
    return a[:, 0], a[:, 1], header


def reference_kind(header: dict) -> str:
    """A one-line label of a reference curve for figure legends."""
    if header.get("kind", "").startswith("synthetic"):
        return (f"synthetic twin, S = {float(header['percolation_length_m']) * 1e3:g} mm, "
                f"noise {header.get('noise', '?')}")
    return f"{header.get('kind', 'reference')}: {header['source']}"
