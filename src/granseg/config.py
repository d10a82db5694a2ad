"""Pipeline configuration: loading, validation, run tables and run records.

The workflow reads ``config/config.yaml`` (optionally merged with an override such as
``config/test.yaml``) and validates it against ``workflow/schemas/config.schema.yaml``. This module
holds the few pieces of logic the rules share, so the ``.smk`` files only wire:

* :func:`load` / :func:`validate` - the same merge and schema check outside Snakemake (tests, CLI);
* :func:`drum_runs` - the table of ADS runs (baseline, Fig. 7 sweeps, grid study) by label;
* :func:`write_run_record` - the sibling YAML recording the resolved parameters of a result;
* :func:`log_to` - send Python logging of a workflow script to its ``log:`` file.
"""

from __future__ import annotations

import collections.abc
import copy
import logging
from pathlib import Path

import yaml

from . import io, metadata
from .errors import ParameterError

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "config" / "config.yaml"
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def merge(base: dict, override: collections.abc.Mapping) -> dict:
    """Recursively merge ``override`` into a copy of ``base``; lists are replaced (as Snakemake)."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, collections.abc.Mapping) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def load(*overrides: str | Path, base: str | Path = CONFIG) -> dict:
    """The configuration of ``base`` with each override file merged over it, validated."""
    cfg = yaml.safe_load(Path(base).read_text())
    for path in overrides:
        cfg = merge(cfg, yaml.safe_load(Path(path).read_text()) or {})
    validate(cfg)
    return cfg


def validate(cfg: dict, schema: str | Path = SCHEMA) -> dict:
    """Check ``cfg`` against the JSON schema and the cross-key rules; return it.

    Raises
    ------
    ParameterError
        One line naming the key path and the offending value.
    """
    import jsonschema

    spec = yaml.safe_load(Path(schema).read_text())
    validator = jsonschema.Draft202012Validator(spec)
    errors = sorted(validator.iter_errors(cfg), key=lambda e: list(e.absolute_path))
    if errors:
        err = jsonschema.exceptions.best_match(errors)
        where = ".".join(str(p) for p in err.absolute_path) or "(top level)"
        raise ParameterError(f"config {where}: {err.message}")
    check_consistency(cfg)
    return cfg


def check_consistency(cfg: dict) -> None:
    """Rules a JSON schema cannot state: relations between keys. Raises :class:`ParameterError`."""
    drum = cfg["scenes"]["drum"]
    t_end = drum["ads"]["t_end"]
    late = [t for t in drum["figures"]["snapshot_times"] if t > t_end]
    if late:
        raise ParameterError(
            f"config scenes.drum.figures.snapshot_times: {late[0]!r} s is after "
            f"scenes.drum.ads.t_end = {t_end!r} s"
        )
    ads = drum["ads"]
    if ads.get("steady_solver") == "implicit" and ads.get("steady_tol") is None:
        raise ParameterError(
            "config scenes.drum.ads.steady_solver: 'implicit' needs scenes.drum.ads.steady_tol "
            "(1/s), got null"
        )
    d = drum["particles"]
    if d["d_small"] >= d["d_large"]:
        raise ParameterError(
            f"config scenes.drum.particles: d_small = {d['d_small']!r} m is not below "
            f"d_large = {d['d_large']!r} m"
        )


# --------------------------------------------------------------------------------------------
# Run tables
# --------------------------------------------------------------------------------------------


def run_label(diffusivity: float, percolation_length: float, grid_factor: float = 1.0) -> str:
    """Directory label of an ADS run: D in mm2 s-1, S in mm, and the grid factor if not 1.

    >>> run_label(16.1e-6, 0.29e-3)
    'D16.1_S0.29'
    >>> run_label(16.1e-6, 0.29e-3, 0.5)
    'D16.1_S0.29_g0.5'
    """
    label = f"D{diffusivity * 1e6:.6g}_S{percolation_length * 1e3:.6g}"
    if grid_factor != 1.0:
        label += f"_g{grid_factor:.6g}"
    return label


def grid_label(grid_factor: float) -> str:
    """Directory label of a flow field on a scaled ADS grid, e.g. ``g0.5``."""
    return f"g{grid_factor:.6g}"


def drum_runs(cfg: dict) -> dict[str, dict]:
    """All drum ADS runs by label: the baseline, the Fig. 7 sweeps, the grid study, Fig. 5.

    Each value holds ``diffusivity`` (m2 s-1), ``percolation_length`` (m), ``grid_factor``,
    ``steady_solver`` (``explicit`` or ``implicit``, see ``ads.steady_solver``), ``snapshot_run``
    (True for a separate time-stepped Fig. 5 run) and the roles the
    run plays (``baseline``, ``sweep_D``, ``sweep_S``, ``grid``, ``snapshots``). A run that
    appears in several roles (the baseline is usually in both sweeps) is computed once. The Fig. 5
    run (``snapshots``) must be time-stepped: it is the baseline itself when the steady runs are
    time-stepped on the main grid, otherwise a separate run labelled ``..._transient`` on the
    grid scaled by ``figures.snapshot_grid_factor``.
    """
    drum = cfg["scenes"]["drum"]
    D0 = drum["segregation"]["diffusivity"]
    S0 = drum["segregation"]["percolation_length"]
    solver = drum["ads"].get("steady_solver", "explicit")
    f_snap = float(drum["figures"].get("snapshot_grid_factor", 1.0))
    entries = [(D0, S0, 1.0, "baseline")]
    entries += [(D, S0, 1.0, "sweep_D") for D in drum["sweeps"]["diffusivity"]]
    entries += [(D0, S, 1.0, "sweep_S") for S in drum["sweeps"]["percolation_length"]]
    entries += [(D0, S0, f, "grid") for f in drum["convergence"]["grid_factors"]]
    entries += [(D0, S0, f_snap, "snapshots")]
    separate = solver != "explicit" or f_snap != 1.0
    runs: dict[str, dict] = {}
    for D, S, f, role in entries:
        label = run_label(D, S, f)
        transient = role == "snapshots" and separate
        if transient:
            label += "_transient"
        run = runs.setdefault(
            label,
            {"diffusivity": float(D), "percolation_length": float(S), "grid_factor": float(f),
             "steady_solver": "explicit" if transient else solver, "snapshot_run": transient,
             "roles": []},
        )
        if role not in run["roles"]:
            run["roles"].append(role)
    return runs


def runs_with_role(runs: dict[str, dict], role: str) -> list[str]:
    """Labels of the runs that play ``role``, in configuration order."""
    return [label for label, run in runs.items() if role in run["roles"]]


def scaled_grid(ads: dict, grid_factor: float) -> tuple[int, int]:
    """``(nx, ny)`` of the ADS grid scaled by ``grid_factor`` (at least 4 cells each way)."""
    return (max(4, round(ads["nx"] * grid_factor)), max(4, round(ads["ny"] * grid_factor)))


def output_times(drum: dict) -> list[float]:
    """Output instants of a drum run: the Fig. 5 snapshot times and ``t_end``, sorted, in s."""
    times = {float(t) for t in drum["figures"]["snapshot_times"]}
    return sorted(times | {float(drum["ads"]["t_end"])})


def run_settings(drum: dict, run: dict) -> dict:
    """Time integration of one drum run (from :func:`drum_runs`): ``t_end`` (s),
    ``output_times`` (s), ``steady_tol`` (1/s or None) and ``steady_solver``.

    The separate Fig. 5 run marches to the last snapshot time with no steady stop; an implicit
    steady run stores the initial state and the steady state (labelled ``t_end``); an explicit run
    stores the snapshot times and ``t_end`` and may stop once steady.
    """
    ads = drum["ads"]
    if run.get("snapshot_run"):
        t_end = float(max(drum["figures"]["snapshot_times"]))
        times = sorted({float(t) for t in drum["figures"]["snapshot_times"]} | {t_end})
        return {"t_end": t_end, "output_times": times, "steady_tol": None,
                "steady_solver": "explicit"}
    if run["steady_solver"] == "implicit":
        t_end = float(ads["t_end"])
        return {"t_end": t_end, "output_times": [0.0, t_end], "steady_tol": ads["steady_tol"],
                "steady_solver": "implicit"}
    return {"t_end": float(ads["t_end"]), "output_times": output_times(drum),
            "steady_tol": ads.get("steady_tol"), "steady_solver": "explicit"}


# --------------------------------------------------------------------------------------------
# Provenance and logging for workflow scripts
# --------------------------------------------------------------------------------------------


def _plain(value):
    """YAML-safe copy of ``value`` (Snakemake's Namedlist and numpy scalars become builtins)."""
    if isinstance(value, collections.abc.Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "item") and callable(value.item):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    return value


def write_run_record(path: str | Path, *, params: dict, inputs=(), outputs=()) -> Path:
    """Write the YAML record of a result: resolved parameters, inputs with checksums, provenance.

    Parameters
    ----------
    path : path-like
        The ``.yaml`` file to write (atomically).
    params : dict
        The resolved parameters the result was made with (SI units, as in the configuration).
    inputs, outputs : sequence of path-like
        Files read and written; inputs are recorded with their SHA-256.
    """
    record = {
        "source": metadata.source("workflow"),
        "git_revision": metadata.git_revision(),
        "params": _plain(dict(params)),
        "inputs": {str(p): metadata.sha256(p) for p in inputs if Path(p).is_file()},
        "outputs": [str(p) for p in outputs],
    }
    return io.write_text(yaml.safe_dump(record, sort_keys=False), path)


def log_to(path: str | Path, verbose: bool = False) -> logging.Logger:
    """Route Python logging (and warnings) of a workflow script to its ``log:`` file.

    granseg's own loggers log at INFO; those of the libraries it calls (scikit-fem announces
    every basis and assembly at INFO) only at WARNING unless ``verbose`` (config key
    ``verbose``), so a job's log holds its progress lines and what went wrong.
    """
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    logging.basicConfig(
        filename=str(path), filemode="w", level=logging.INFO if verbose else logging.WARNING,
        force=True, format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )
    logging.getLogger("granseg").setLevel(logging.INFO)
    logging.captureWarnings(True)
    return logging.getLogger("granseg.workflow")
