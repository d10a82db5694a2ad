"""Outputs of a hopper discharge: the contract flow file on the ADS grid, native meshes, the run
summary and ``discharge.csv``, and the stored run (:func:`save_result`, :func:`load_result`)."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ... import io as gio
from ...errors import ParameterError
from .. import export
from ..hopper_mesh import (
    axisym_volume,
    surface_is_cut,
)
from ..mesh import read_mesh_file, write_mesh_file
from .config import MASS_FLOW_INDEX, HopperConfig, jenike_critical_angle
from .solve import DischargeResult, starting_mesh, starting_mesh_record


def contract_axes(cfg: HopperConfig):
    """Cell centres (x = r, y = z) of the export grid covering the initial fill (m)."""
    g = cfg.geometry
    rmax = float(g.wall_radius(cfg.fill_height))
    return export.contract_grid(0.0, rmax, 0.0, cfg.fill_height, cfg.grid_dx,
                                geometry="axisymmetric")


def outlet_mask(cfg: HopperConfig, x, y) -> np.ndarray:
    """Outlet cells (ny, nx): the bottom row of cells inside the orifice radius."""
    mask = np.zeros((y.size, x.size), bool)
    dx = x[1] - x[0]
    mask[0, (x + 0.5 * dx) <= cfg.geometry.outlet_radius + 1e-12] = True
    return mask


def _first_cut_stage(res: DischargeResult):
    """Index of the first stage whose region is cut at the outlet plane (None if none is)."""
    cut = [i for i, sf in enumerate(res.surfaces) if surface_is_cut(np.asarray(sf))]
    return cut[0] if cut else None


def summary(res: DischargeResult, scene: str | None = None) -> dict:
    """The run's figures (SI units) for ``summary.json``."""
    cfg = res.config
    idx = np.asarray(res.index, float)
    idx = idx[np.isfinite(idx)]
    return {
        "scene": scene,
        "discharge_rate_kg_s": res.steady_rate(),
        "flow_mode_index": float(res.index[0]),
        "flow_mode_index_median": float(np.median(idx)) if idx.size else float("nan"),
        "flow_mode": "mass" if res.index[0] > MASS_FLOW_INDEX else "funnel",
        "jenike_critical_half_angle_deg": {
            str(d): jenike_critical_angle(cfg.wall_friction, d) for d in (25.0, 35.0, 50.0)
        },
        "mass_balance_error": res.mass_balance_error(),
        "initial_mass_kg": res.initial_mass,
        "final_vessel_mass_kg": res.vessel_mass[-1],
        "discharged_mass_kg": res.discharged_mass[-1],
        "discharge_time_s": res.times[-1],
        "final_mass_fraction": res.vessel_mass[-1] / res.initial_mass,
        "discharged_fraction": res.discharged_mass[-1] / res.initial_mass,
        "cut_stage": _first_cut_stage(res),
        "end_reason": res.end_reason,
        "stages": len(res.times),
        "elements": int(res.elements[0]),
        "elements_last": int(res.elements[-1]),
        "newton_iterations_total": int(np.sum(res.iterations)),
        "settled_max_speed_m_s": res.settle_velocity,
        "wall_time_s": res.wall_time_s,
        "assumed": cfg.assumed,
        "config": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(cfg).items()},
    }


def write_outputs(res: DischargeResult, fields_path, scene: str | None = None) -> dict:
    """Write the contract file ``fields_path`` and, beside it, native output (``native/*.vtu``
    + ``.pvd``), ``summary.json``, ``discharge.csv`` (W(t), masses) and ``speed.png``."""
    cfg = res.config
    fields_path = Path(fields_path)
    out = fields_path.parent
    x, y = contract_axes(cfg)
    mask = outlet_mask(cfg, x, y)
    summ = summary(res, scene)
    attrs = cfg.attrs()
    attrs.update({k: v for k, v in cfg.material().describe().items() if v is not None})
    attrs.update(discharge_rate_kg_s=summ["discharge_rate_kg_s"],
                 flow_mode_index=summ["flow_mode_index"],
                 mass_balance_error=summ["mass_balance_error"],
                 method="quasi-static stages (steady Navier-Stokes, regularised Drucker-Prager, "
                        "Coulomb wall) with kinematic free-surface update")
    attrs = {k: (int(v) if isinstance(v, bool) else v) for k, v in attrs.items()}
    times = np.asarray(res.times)
    # stages evenly spread in time for the contract file (the ADS interpolates linearly)
    pick = np.unique(np.searchsorted(times, np.linspace(0.0, times[-1],
                                                         max(cfg.export_samples, 1))))
    pick = np.unique(np.clip(np.append(pick, times.size - 1), 0, times.size - 1))
    attrs["stages_exported"] = int(pick.size)
    if pick.size == 1:
        export.export_flow(fields_path, res.snapshots[0], x, y, geometry="axisymmetric",
                           outlet=mask, title=f"granseg FEM hopper flow ({scene})", **attrs)
    else:
        export.export_flow(fields_path, [res.snapshots[i] for i in pick], x, y,
                           times=times[pick], geometry="axisymmetric", outlet=mask,
                           title=f"granseg FEM hopper flow ({scene})", **attrs)
    export.write_native_series(out / "native" / "flow.pvd", res.snapshots, times)
    rows = ["time_s,discharge_rate_kg_s,vessel_mass_kg,discharged_mass_kg,flow_mode_index,"
            "elements"]
    for i in range(times.size):
        rows.append(f"{times[i]:.6g},{res.rates[i]:.6g},{res.vessel_mass[i]:.6g},"
                    f"{res.discharged_mass[i]:.6g},{res.index[i]:.6g},{res.elements[i]}")
    gio.write_text("\n".join(rows) + "\n", out / "discharge.csv")
    from ...plotting.fem import hopper_speed

    hopper_speed(res, out / "speed.png")
    gio.write_json(summ, out / "summary.json")
    return summ


def write_mesh(cfg: HopperConfig, path) -> Path:
    """The mesh the discharge starts from (:func:`granseg.fem.hopper.starting_mesh`, the flat
    initial fill) for the mesh step: ``.vtu`` at ``path`` (to view), the lossless ``.npz``
    beside it (the file the discharge reads, :func:`read_mesh`) and a ``.json`` record (element
    and node counts, the boundaries' facets, volume, configuration)."""
    import meshio

    path = Path(path)
    mesh = starting_mesh(cfg)
    pts = np.column_stack([mesh.p.T, np.zeros(mesh.p.shape[1])])
    m = meshio.Mesh(pts, [("triangle", mesh.t.T)])
    with gio.atomic_path(path) as tmp:
        meshio.write(tmp, m, file_format="vtu")
    write_mesh_file(path.with_suffix(".npz"), mesh, mesh.boundaries, starting_mesh_record(cfg))
    info = {"elements": int(mesh.nelements), "nodes": int(mesh.p.shape[1]),
            "boundaries": {k: mesh.facets[:, v].T.tolist() for k, v in mesh.boundaries.items()},
            "volume_m3": axisym_volume(mesh), "assumed": cfg.assumed,
            "config": {k: (list(v) if isinstance(v, tuple) else v)
                       for k, v in asdict(cfg).items()}}
    gio.write_text(json.dumps(info) + "\n", path.with_suffix(".json"))
    return path


def read_mesh(path, cfg: HopperConfig):
    """The starting mesh stored by :func:`write_mesh` (its ``.npz``), with ``mesh.boundaries``.

    Raises
    ------
    ParameterError
        If the file's record is not ``cfg``'s :func:`granseg.fem.hopper.starting_mesh_record`
        (a mesh of another hopper or size).
    """
    mesh, boundaries, record, _ = read_mesh_file(path)
    if record != starting_mesh_record(cfg):
        raise ParameterError(f"{path} holds the mesh of {record}, the run starts from "
                             f"{starting_mesh_record(cfg)}")
    return mesh.with_boundaries(boundaries)


def save_result(res: DischargeResult, path) -> Path:
    """Store a discharge run (series and every stage's snapshot) as ``.npz`` (solve_flow)."""
    path = Path(path)
    arrays = {
        "config": np.array(json.dumps(asdict(res.config))),
        "times": np.asarray(res.times), "rates": np.asarray(res.rates),
        "vessel_mass": np.asarray(res.vessel_mass),
        "discharged_mass": np.asarray(res.discharged_mass),
        "elements": np.asarray(res.elements), "iterations": np.asarray(res.iterations),
        "index": np.asarray(res.index), "outlet_speed": np.asarray(res.outlet_speed),
        "settle_velocity": np.asarray(res.settle_velocity),
        "wall_time_s": np.asarray(res.wall_time_s),
        "end_reason": np.array(res.end_reason),
    }
    for i, (snap, surf) in enumerate(zip(res.snapshots, res.surfaces, strict=True)):
        arrays[f"s{i}_points"] = snap.points
        arrays[f"s{i}_triangles"] = snap.triangles
        arrays[f"s{i}_velocity"] = snap.velocity
        arrays[f"s{i}_pressure"] = np.asarray(snap.point_data.get("pressure", []))
        arrays[f"s{i}_surface"] = surf
    with gio.atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
    return path


def load_result(path) -> DischargeResult:
    """Read a run written by :func:`save_result` (export_fields)."""
    with np.load(path, allow_pickle=False) as z:
        cdict = json.loads(str(z["config"]))
        cdict["steady_window"] = tuple(cdict["steady_window"])
        res = DischargeResult(HopperConfig(**cdict))
        for k in ("times", "rates", "vessel_mass", "discharged_mass", "elements", "iterations",
                  "index"):
            setattr(res, k, z[k].tolist())
        res.outlet_speed = list(z["outlet_speed"])
        res.settle_velocity = float(z["settle_velocity"])
        res.wall_time_s = float(z["wall_time_s"])
        res.end_reason = str(z["end_reason"]) if "end_reason" in z else ""
        for i in range(len(res.times)):
            pdata = {"pressure": z[f"s{i}_pressure"]} if z[f"s{i}_pressure"].size else {}
            res.snapshots.append(export.Snapshot(z[f"s{i}_points"], z[f"s{i}_triangles"],
                                                 z[f"s{i}_velocity"], pdata))
            res.surfaces.append(z[f"s{i}_surface"])
    return res
