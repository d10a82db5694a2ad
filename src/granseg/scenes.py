"""Scenes as data: any number of drum and hopper scenes, their defaults, checks and run tables.

A scene is an entry of ``scenes:`` in the configuration with a ``kind`` (``drum`` or ``hopper``)
and its geometry. Every key a scene leaves out is taken from the scene named for its kind in
``scene_defaults`` (the paper's drum and 55 deg hopper), except the keys of the paper's studies
(sweeps, grid study, elastic check, calibration, reference data, Table 1 levels, Beverloo
outlets), so a new scene runs only its mesh, flow, export, ADS and report. Which scene plays
which part in the paper's studies is named in the ``paper:`` block; the workflow names none.

* :func:`resolve` - the configuration with every scene completed from its defaults;
* :func:`check` - geometry that cannot work and role errors, one line naming the key;
* :func:`load` - merge, resolve, schema and checks, as the workflow does (tests, CLI);
* :func:`runs_of_drum` - a drum scene's ADS runs (the paper's whole table, or the baseline only);
* :func:`hopper_run` - the ADS run of a hopper scene's report;
* :func:`cylinder_height` - height of the cone-cylinder junction of a hopper geometry;
* :func:`report_parameters` - a scene's parameters with their sources, for its report.
"""

from __future__ import annotations

import collections.abc
import copy
import math
from pathlib import Path

import yaml

from . import config as gconfig
from .errors import ParameterError

KINDS = ("drum", "hopper")
# Keys a scene takes from the default scene of its kind when it leaves them out.
INHERITED = {
    "drum": ("rotation_rate", "gravity", "material", "particles", "segregation", "flow", "ads",
             "figures"),
    "hopper": ("gravity", "material", "particles", "segregation", "flow", "ads"),
}
# Keys of flow.fem that configure a study (Table 1, Beverloo, the drum's eta_min calibration
# against the paper's DEM), never inherited.
FEM_STUDY_KEYS = ("mesh_levels", "table1_points", "beverloo", "viscosity_min_calibration")
# Largest cone half-angle the hopper mesh accepts (granseg.fem.hopper_mesh.HopperGeometry), deg.
MAX_HALF_ANGLE = 89.0
# Fill fractions the FEM drum accepts (granseg.fem.drum.DrumParameters), 1.
DRUM_FILL_RANGE = (0.05, 0.95)


def fill_defaults(scene: collections.abc.Mapping, base: collections.abc.Mapping) -> dict:
    """``scene`` with every key it lacks taken from ``base``, recursively; lists replace whole.

    Unlike :func:`granseg.config.merge` the scene's own key order is kept, so a complete scene
    comes back equal *and* identically ordered (its rule params do not change).
    """
    out = {}
    for key, value in scene.items():
        if isinstance(value, collections.abc.Mapping) and isinstance(base.get(key),
                                                                     collections.abc.Mapping):
            out[key] = fill_defaults(value, base[key])
        else:
            out[key] = copy.deepcopy(value)
    for key, value in base.items():
        if key not in out:
            out[key] = copy.deepcopy(value)
    return out


def inherited(base: dict, kind: str) -> dict:
    """The part of the default scene ``base`` that another scene of ``kind`` inherits."""
    out = {k: copy.deepcopy(base[k]) for k in INHERITED[kind] if k in base}
    fem = out.get("flow", {}).get("fem")
    if fem is not None:
        out["flow"]["fem"] = {k: v for k, v in fem.items() if k not in FEM_STUDY_KEYS}
    return out


def resolve(cfg: dict) -> dict:
    """A copy of ``cfg`` in which every scene is completed from the default scene of its kind.

    Raises
    ------
    ParameterError
        A scene without a valid ``kind``, or a ``scene_defaults`` entry naming no scene of that
        kind.
    """
    out = copy.deepcopy(cfg)
    scenes = cfg.get("scenes") or {}
    defaults = cfg.get("scene_defaults") or {}
    for kind, name in defaults.items():
        if name not in scenes or scenes[name].get("kind") != kind:
            raise ParameterError(f"config scene_defaults.{kind}={name!r}: no scene of kind "
                                 f"{kind!r} has that name")
    for name, scene in scenes.items():
        kind = scene.get("kind") if isinstance(scene, collections.abc.Mapping) else None
        if kind not in KINDS:
            raise ParameterError(f"config scenes.{name}.kind={kind!r}: expected one of {KINDS}")
        base = defaults.get(kind)
        if base is None or base == name:
            continue
        out["scenes"][name] = fill_defaults(scene, inherited(scenes[base], kind))
    return out


def load(*overrides: str | Path, base: str | Path = gconfig.CONFIG) -> dict:
    """The configuration as the workflow sees it: ``base`` with the override files merged over
    it (:func:`granseg.config.merge`), scenes resolved, schema-validated and checked."""
    cfg = yaml.safe_load(Path(base).read_text())
    for path in overrides:
        cfg = gconfig.merge(cfg, yaml.safe_load(Path(path).read_text()) or {})
    cfg = gconfig.validate(resolve(cfg))
    check(cfg)
    return cfg


# --------------------------------------------------------------------------------------------
# Checks
# --------------------------------------------------------------------------------------------


def cylinder_height(geometry: dict) -> float | None:
    """Height (m) above the outlet at which the cone meets a vertical cylinder, or None.

    From ``cylinder_height`` (0 or null = a purely conical vessel) or, when that is absent,
    ``cylinder_diameter`` (the cone widens from the outlet until it is this wide).
    """
    zc = geometry.get("cylinder_height")
    if zc:
        return float(zc)
    dc = geometry.get("cylinder_diameter")
    if not dc:
        return None
    t = math.tan(math.radians(geometry["half_angle"]))
    return (float(dc) - float(geometry["outlet_diameter"])) / (2.0 * t)


def check_hopper_geometry(name: str, g: dict) -> None:
    """One-line :class:`ParameterError` naming the key for a hopper geometry that cannot work."""
    key = f"config scenes.{name}.geometry"
    theta = g["half_angle"]
    if not 0.0 < theta < MAX_HALF_ANGLE:
        raise ParameterError(
            f"{key}.half_angle={theta!r} deg: a cone half-angle from the vertical must lie in "
            f"(0, {MAX_HALF_ANGLE:g}) deg (90 deg is a flat bottom)")
    d0 = g["outlet_diameter"]
    dc = g.get("cylinder_diameter")
    if dc is not None:
        if g.get("cylinder_height"):
            raise ParameterError(f"{key}: give cylinder_height or cylinder_diameter, not both")
        if not d0 < dc:
            raise ParameterError(
                f"{key}.outlet_diameter={d0!r} m is wider than the cone it opens (the cone "
                f"widens to {key}.cylinder_diameter={dc!r} m)")
    top = g.get("height")
    zc = cylinder_height(g)
    if top is not None:
        if g["fill_height"] > top:
            raise ParameterError(
                f"{key}.fill_height={g['fill_height']!r} m is above the vessel "
                f"({key}.height={top!r} m)")
        if zc is not None and zc >= top:
            raise ParameterError(
                f"{key}.cylinder_height={zc:.6g} m: the cone meets the cylinder at or above the "
                f"top of the vessel ({key}.height={top!r} m)")


def check_drum_geometry(name: str, g: dict) -> None:
    """One-line :class:`ParameterError` naming the key for a drum geometry that cannot work."""
    f = g["fill_fraction"]
    key = f"config scenes.{name}.geometry.fill_fraction={f!r}"
    if not 0.0 < f < 1.0:
        raise ParameterError(f"{key}: a drum fill fraction must lie in (0, 1) (1 is a drum "
                             f"filled to the top, 0 an empty one)")
    lo, hi = DRUM_FILL_RANGE
    if not lo <= f <= hi:
        raise ParameterError(f"{key}: the FEM drum needs a fill fraction in [{lo:g}, {hi:g}] "
                             f"(a free surface chord long enough to mesh)")


def check(cfg: dict) -> None:
    """Every scene's geometry, particles and ADS settings, and the roles of ``paper:``.

    Raises
    ------
    ParameterError
        One line naming the offending key.
    """
    scenes = cfg["scenes"]
    for name, s in scenes.items():
        if s["kind"] == "hopper":
            check_hopper_geometry(name, s["geometry"])
        else:
            check_drum_geometry(name, s["geometry"])
            ads = s["ads"]
            if ads.get("steady_solver") == "implicit" and ads.get("steady_tol") is None:
                raise ParameterError(f"config scenes.{name}.ads.steady_solver: 'implicit' needs "
                                     f"scenes.{name}.ads.steady_tol (1/s), got null")
            if s["segregation"]["percolation_length"] == "calibrated":
                raise ParameterError(f"config scenes.{name}.segregation.percolation_length: "
                                     f"'calibrated' is for hoppers (the S calibration is a "
                                     f"hopper's)")
        d = s["particles"]
        if d["d_small"] >= d["d_large"]:
            raise ParameterError(f"config scenes.{name}.particles: d_small = {d['d_small']!r} m "
                                 f"is not below d_large = {d['d_large']!r} m")
    roles = cfg["paper"]

    def role(key, kind, needs=()):
        name = roles.get(key)
        if name is None:
            return
        if name not in scenes or scenes[name]["kind"] != kind:
            raise ParameterError(f"config paper.{key}={name!r}: no {kind} scene has that name")
        for k in needs:
            if k not in scenes[name]:
                raise ParameterError(f"config paper.{key}={name!r}: the paper's studies need "
                                     f"scenes.{name}.{k}")

    role("drum_scene", "drum", ("sweeps", "convergence", "reference"))
    for i, name in enumerate(roles.get("hopper_scenes") or []):
        if name not in scenes or scenes[name]["kind"] != "hopper":
            raise ParameterError(f"config paper.hopper_scenes[{i}]={name!r}: no hopper scene "
                                 f"has that name")
        if scenes[name]["segregation"]["percolation_length"] == "calibrated":
            raise ParameterError(f"config scenes.{name}.segregation.percolation_length: a hopper "
                                 f"of the paper's studies needs a number (m)")
    for key in ("calibration_scene", "prediction_scene"):
        role(key, "hopper")
        if roles.get(key) is not None and roles[key] not in (roles.get("hopper_scenes") or []):
            raise ParameterError(f"config paper.{key}={roles[key]!r} is not one of "
                                 f"paper.hopper_scenes")
    for i, name in enumerate(cfg.get("report_scenes") or []):
        if name not in scenes or scenes[name]["flow"]["source"] != "fem":
            raise ParameterError(f"config report_scenes[{i}]={name!r}: no scene with a FEM flow "
                                 f"has that name")
    cal = roles.get("calibration_scene")
    for name, s in scenes.items():
        if (s["kind"] == "hopper" and s["segregation"]["percolation_length"] == "calibrated"
                and cal is None):
            raise ParameterError(f"config scenes.{name}.segregation.percolation_length: "
                                 f"'calibrated' needs paper.calibration_scene")


# --------------------------------------------------------------------------------------------
# Run tables
# --------------------------------------------------------------------------------------------


def runs_of_drum(cfg: dict, name: str, studies: bool = False) -> dict[str, dict]:
    """ADS runs of drum scene ``name`` by label (:func:`granseg.config.drum_runs`).

    ``studies``: the paper's whole table (baseline, Fig. 7 sweeps, grid study, Fig. 5 run);
    otherwise the baseline run at the scene's D and S only, which its report reads.
    """
    scene = cfg["scenes"][name]
    if studies:
        return gconfig.drum_runs({"scenes": {"drum": scene}})
    bare = {**scene, "sweeps": {"diffusivity": [], "percolation_length": []},
            "convergence": {"grid_factors": []}}
    runs = gconfig.drum_runs({"scenes": {"drum": bare}})
    return {label: {**run, "roles": ["baseline"]} for label, run in runs.items()
            if "baseline" in run["roles"]}


def hopper_run(cfg: dict, name: str) -> dict:
    """The ADS run of hopper scene ``name``'s report: its S (a number, or ``"calibrated"``),
    the first of its fines fractions and the configured balance (``hopper_segregation.geometry``).
    """
    seg = cfg["scenes"][name]["segregation"]
    return {"S": seg["percolation_length"], "c0": seg["fines_fractions"][0],
            "geometry": cfg["hopper_segregation"]["geometry"]}


# --------------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------------

# (quantity, key path in the scene, unit, factor to the unit shown) of a report's table
_REPORT_ROWS = {
    "hopper": (
        ("cone half-angle", "geometry.half_angle", "deg", 1.0),
        ("outlet diameter D0", "geometry.outlet_diameter", "mm", 1e3),
        ("cone-cylinder junction", "geometry.cylinder_height", "mm", 1e3),
        ("cylinder diameter", "geometry.cylinder_diameter", "mm", 1e3),
        ("vessel height", "geometry.height", "mm", 1e3),
        ("fill height", "geometry.fill_height", "mm", 1e3),
    ),
    "drum": (
        ("drum radius R0", "geometry.radius", "mm", 1e3),
        ("fill fraction", "geometry.fill_fraction", "1", 1.0),
        ("rotation rate omega", "rotation_rate", "rad/s", 1.0),
    ),
}
_COMMON_ROWS = (
    ("gravity", "gravity", "m/s2", 1.0),
    ("bulk density", "material.density", "kg/m3", 1.0),
    ("friction angle", "material.friction_angle", "deg", 1.0),
    ("wall friction", "material.wall_friction", "1", 1.0),
    ("d_small", "particles.d_small", "mm", 1e3),
    ("d_large", "particles.d_large", "mm", 1e3),
    ("diffusivity D", "segregation.diffusivity", "mm2/s", 1e6),
    ("percolation length S", "segregation.percolation_length", "mm", 1e3),
)
_NUMERICS = {
    "hopper": (
        ("initial fines x_f", "segregation.fines_fractions", "1", 1.0),
        ("FEM element size", "flow.fem.mesh_size", "mm", 1e3),
        ("FEM viscosity floor", "flow.fem.viscosity_min", "Pa s", 1.0),
        ("FEM regularisation", "flow.fem.regularisation", "1/s", 1.0),
        ("FEM stop: mass left", "flow.fem.stop_mass_fraction", "1", 1.0),
        ("ADS cell size", "flow.fem.grid_dx", "mm", 1e3),
        ("ADS scheme", "ads.scheme", "", 1.0),
    ),
    "drum": (
        ("initial fines c0", "segregation.initial_fines", "1", 1.0),
        ("FEM element size", "flow.fem.size_surface", "mm", 1e3),
        ("FEM viscosity floor", "flow.fem.viscosity_min", "Pa s", 1.0),
        ("FEM regularisation", "flow.fem.regularisation", "1/s", 1.0),
        ("ADS cells nx", "ads.nx", "", 1.0),
        ("ADS cells ny", "ads.ny", "", 1.0),
        ("ADS scheme", "ads.scheme", "", 1.0),
        ("ADS steady solver", "ads.steady_solver", "", 1.0),
    ),
}
_MISSING = object()


def _get(d: dict, path: str):
    for k in path.split("."):
        if not isinstance(d, collections.abc.Mapping) or k not in d:
            return _MISSING
        d = d[k]
    return d


def report_parameters(cfg: dict, name: str) -> list[dict]:
    """Rows ``quantity, value, source`` of scene ``name``'s report.

    Sources: ``paper`` (or ``assumed``, for the dimensions the paper does not give, see
    geometry.note) for the scenes of the paper's studies; for another scene ``configured`` or
    ``default = scenes.<default scene>`` where its value is the default scene's.
    """
    scene = cfg["scenes"][name]
    kind = scene["kind"]
    base = (cfg.get("scene_defaults") or {}).get(kind)
    roles = cfg.get("paper") or {}
    paper = name == base or name in [roles.get("drum_scene"), *(roles.get("hopper_scenes") or [])]
    assumed = scene["geometry"].get("assumed", False)
    rows = []
    for quantity, path, unit, factor in _REPORT_ROWS[kind] + _COMMON_ROWS + _NUMERICS[kind]:
        value = _get(scene, path)
        if value is _MISSING:
            continue
        if paper:
            source = ("assumed (geometry.note)" if assumed and path in (
                "geometry.outlet_diameter", "geometry.cylinder_height") else "paper")
            if path.startswith(("flow.", "ads.")):
                source = "numerics"
        elif base is not None and _get(cfg["scenes"][base], path) == value:
            source = f"default = scenes.{base}"
        else:
            source = "configured"
        if path == "segregation.percolation_length" and value == "calibrated":
            text, source = "calibrated", f"S sweep of scenes.{roles.get('calibration_scene')}"
        elif path == "segregation.fines_fractions":
            text = f"{value[0]:g}"
        elif path == "segregation.diffusivity" and kind == "hopper" and (
                cfg["hopper_segregation"]["diffusivity"]["model"] != "config"):
            text, source = "shear model", "hopper_segregation.diffusivity"
        elif value is None or (path == "geometry.cylinder_height" and not value):
            text = "none" if path != "ads.scheme" else "default"
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            text = f"{value * factor:.4g} {unit}".strip()
        else:
            text = str(value)
        rows.append({"quantity": quantity, "value": text, "source": source})
    return rows
