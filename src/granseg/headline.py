"""Headline numbers of a run: one table of the figures a reader checks first.

:func:`collect` reads the run's summary files (FEM flow summaries, Table 1, the Beverloo study,
the S calibration, the Fig. 10 measures, the ADS verification and work-precision tables) and
returns one row per number: ``quantity, scene, value, unit, source`` (the file it was read
from). Nothing is computed here that the file does not hold, so the table is a faithful index of
the run; :func:`compare` diffs two such tables (a refactor must move no number beyond round-off).

Which numbers each kind of file contributes is stated once, in :data:`JSON_FIELDS` and the
table readers below; a file of an unknown kind is an error.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from .errors import ParameterError

COLUMNS = ("quantity", "scene", "value", "unit", "kind", "source")
#: ``kind`` of a row: a model result, or a measured run time (or a number made from one),
#: which differs between any two runs and is left out of :func:`compare` unless asked.
KINDS = ("result", "timing")

#: File name -> ((key, quantity, unit), ...) of the numbers a JSON summary contributes; a key
#: the file does not hold (e.g. a drum key in a hopper summary) gives no row.
JSON_FIELDS = {
    "summary.json": (
        ("delta0_m", "flowing-layer depth delta0 at the drum centre", "m"),
        ("repose_angle_deg", "dynamic angle of repose", "deg"),
        ("kinematic_residual", "free-surface kinematic residual", "1"),
        ("area_error", "fill area error", "1"),
        ("discharge_rate_kg_s", "steady discharge rate W", "kg s-1"),
        ("flow_mode_index", "flow-mode index (0 funnel, 1 mass flow)", "1"),
        ("mass_balance_error", "FEM mass balance error", "1"),
        ("discharged_fraction", "share of the load discharged", "1"),
        ("stages", "FEM discharge stages", "1"),
        ("elements", "FEM elements", "1"),
        ("wall_time_s", "FEM wall time", "s"),
    ),
    "beverloo.json": (
        ("fitted_exponent", "Beverloo fit: exponent n", "1"),
        ("C_at_exponent_2.5", "Beverloo fit: C at n = 5/2", "1"),
    ),
    "calibration.json": (
        ("S_opt", "calibrated percolation length S", "m"),
        ("error_opt", "calibration misfit at S", "1"),
        ("posterior.median", "posterior median of S", "m"),
        ("posterior.lower", "posterior credible interval of S: lower end", "m"),
        ("posterior.upper", "posterior credible interval of S: upper end", "m"),
    ),
    "calibration_coverage.json": (
        ("fraction", "coverage of the S credible interval over synthetic twins", "1"),
        ("n", "coverage study: synthetic twins", "1"),
    ),
    "fig10_measures.json": tuple(
        (prefix + key, f"Fig. 10{label} {what}", unit)
        for prefix, label in (("", ""), ("grid_check.", " (2x finer ADS grid)"))
        for key, what, unit in (
            ("variance_production_share",
             "where: share of the percolation's variance production in the surface layer", "1"),
            ("band_volume_share", "where: the surface layer's share of the volume", "1"),
            ("surface_fines_centre_mean", "where to: surface-layer c_s on the centre line", "1"),
            ("surface_fines_wall_mean", "where to: surface-layer c_s by the wall", "1"),
            ("fines_excess_mean_m", "when: excess-weighted mean M/M_total of the fines excess",
             "1"),
            ("coarse_excess_mean_m",
             "when: excess-weighted mean M/M_total of the coarse excess", "1"),
            ("coarse_arrival_m", "when: first coarse-enriched sample, M/M_total", "1"),
            ("fines_relative_change", "fines balance (relative change)", "1"),
        )
    ) + (
        ("order_sensitivity.runs", "Fig. 10 order over the S x D grid: runs", "1"),
        ("order_sensitivity.fines_first", "Fig. 10 order over the S x D grid: fines first",
         "1"),
        ("order_sensitivity.coarse_first", "Fig. 10 order over the S x D grid: coarse first",
         "1"),
    ),
}


def _get(d: dict, key: str):
    """``d[a][b]`` for ``key = "a.b"`` (``None`` where a part is missing)."""
    for part in key.split("."):
        if not isinstance(d, dict) or part not in d:
            return None
        d = d[part]
    return d


def _number(v) -> float | None:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    return float(v)


def _scene(path: Path, root: Path | None) -> str:
    """The scene directory a file lies in (``results/<scene>/...``), ``-`` for run-wide files."""
    parts = path.relative_to(root).parts if root is not None else path.parts
    return parts[0] if len(parts) > 2 and parts[0] not in ("tables", "figures",
                                                              "verification") else "-"


def _json_rows(path: Path, scene: str) -> list[dict]:
    d = json.loads(path.read_text())
    fields = JSON_FIELDS.get(path.name)
    if fields is None:
        raise ParameterError(f"headline: no numbers are defined for {path.name!r} ({path})")
    rows = [_row(q, scene, _number(_get(d, k)), u, path,
                 "timing" if k.endswith("wall_time_s") else "result")
            for k, q, u in fields if _number(_get(d, k)) is not None]
    if path.name == "beverloo.json":
        for d0, w, fr in zip(d["outlet_diameters_m"], d["discharge_rates_kg_s"],
                             d.get("orifice_froude", [math.nan] * len(d["outlet_diameters_m"])),
                             strict=True):
            rows.append(_row(f"Beverloo study: W at D0 = {1e3 * d0:g} mm", scene, w,
                             "kg s-1", path))
            rows.append(_row(f"Beverloo study: orifice Froude number at D0 = {1e3 * d0:g} mm",
                             scene, fr, "1", path))
    return rows


def _read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]


def _csv_rows(path: Path, scene: str) -> list[dict]:
    rows = _read_csv(path)
    out = []
    if path.name == "table1.csv":
        for r in rows:
            if r["difference_to_finer"] not in ("", None):
                out.append(_row(f"Table 1: difference to the next finer level, "
                                f"{int(float(r['elements']))} elements", r["scene"],
                                float(r["difference_to_finer"]), "1", path))
    elif path.name == "ads.csv":  # ADS verification: per scheme and case
        seen = {}
        for r in rows:
            seen.setdefault((r["scheme"], r["case"]), []).append(r)
        for (scheme, case), rs in seen.items():
            finest = rs[-1]
            for key, what in (("error", "error on the finest grid"),
                              ("observed_order", "observed order")):
                if finest[key] not in ("", None):
                    out.append(_row(f"ADS verification {case}: {what}", scheme,
                                    float(finest[key]), "1", path))
            masses = [abs(float(r["mass_error"])) for r in rs if r["mass_error"] not in ("", None)]
            if masses:
                out.append(_row(f"ADS verification {case}: largest mass error", scheme,
                                max(masses), "1", path))
    elif path.name == "work_precision_ads_ratio.csv":
        for r in rows:
            out.append(_row(f"ADS error ratio at equal {r['time'].replace('_s', '')} "
                            f"({r['scheme']}, reference {r['reference']}), median", r["case"],
                            float(r["ratio_median"]), "1", path, kind="timing"))
    else:
        raise ParameterError(f"headline: no numbers are defined for {path.name!r} ({path})")
    return out


def _row(quantity, scene, value, unit, path, kind="result") -> dict:
    return {"quantity": quantity, "scene": scene, "value": value, "unit": unit, "kind": kind,
            "source": str(path)}


def collect(paths, root: str | Path | None = None) -> list[dict]:
    """Headline rows of the given summary files (``root``: the results directory, to name each
    file's scene)."""
    root = Path(root) if root is not None else None
    rows = []
    for p in map(Path, paths):
        scene = _scene(p, root)
        rows += _json_rows(p, scene) if p.suffix == ".json" else _csv_rows(p, scene)
    return rows


def read(path: str | Path) -> list[dict]:
    """A headline table written by the pipeline, values as float."""
    rows = _read_csv(Path(path))
    for r in rows:
        r["value"] = float(r["value"]) if r["value"] not in ("", None) else math.nan
    return rows


def compare(old: list[dict], new: list[dict], rtol: float = 1e-9,
            timings: bool = False) -> list[dict]:
    """Rows of ``quantity, scene, old, new, relative change`` that differ by more than ``rtol``
    (relative to the larger magnitude) or are in one table only (the other value NaN); rows of
    kind ``timing`` only with ``timings``."""
    key = lambda r: (r["quantity"], r["scene"])  # noqa: E731
    keep = lambda rows: {key(r): r["value"] for r in rows  # noqa: E731
                         if timings or r.get("kind", "result") != "timing"}
    a, b = keep(old), keep(new)
    out = []
    for k in sorted(set(a) | set(b)):
        va, vb = a.get(k, math.nan), b.get(k, math.nan)
        if math.isnan(va) and math.isnan(vb):
            continue
        scale = max(abs(va), abs(vb))
        rel = abs(va - vb) / scale if scale > 0 else 0.0
        if math.isnan(rel) or rel > rtol:
            out.append({"quantity": k[0], "scene": k[1], "old": va, "new": vb, "relative": rel})
    return out
