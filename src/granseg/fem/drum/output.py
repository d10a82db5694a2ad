"""Outputs of a drum run: the contract flow file on the ADS grid, the native mesh and fields,
``summary.json``, the Fig. 4 data and the initial mesh."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ... import io as gio
from .. import export
from ..mesh import DrumMesh, read_mesh_file, write_mesh_file
from .measures import figure4_data, summary
from .params import DrumParameters
from .solve import DrumSolution, solve_drum, starting_mesh


def write_outputs(sol: DrumSolution, fields_path=None, native_path=None, summary_path=None,
                  grid_spacing: float = 0.625e-3, n_sub: int = 4) -> dict:
    """Write the contract file, the native ``.vtu`` and ``summary.json`` (any may be None).

    The contract grid covers the drum's bounding box ``[-R, R]^2`` (lab frame, gravity -y) with
    square cells of ``grid_spacing`` (m).
    """
    summ = summary(sol)
    R = sol.params.radius
    if fields_path is not None:
        x, y = export.contract_grid(-R, R, -R, R, grid_spacing)
        attrs = {k: v for k, v in asdict(sol.params).items()}
        attrs.update(sol.params.make_rheology().describe())
        attrs.update(scene="drum", frame="lab", rotation="counter-clockwise",
                     delta0_m=summ["delta0_m"], repose_angle_deg=summ["repose_angle_deg"],
                     kinematic_residual=summ["kinematic_residual"], elements=summ["elements"])
        export.export_flow(fields_path, sol.snapshot(), x, y, geometry="planar", n_sub=n_sub,
                           title="granseg FEM flow: rotating drum (steady)",
                           what="steady drum flow, Taylor-Hood P2/P1, regularised viscoplastic",
                           **attrs)
    if native_path is not None:
        export.write_native(native_path, sol.snapshot())
    if summary_path is not None:
        gio.write_json(summ, summary_path)
    return summ


def run(params: DrumParameters, fields_path, native_path, summary_path,
        grid_spacing: float = 0.625e-3, verbose: bool = False) -> dict:
    """Solve the drum flow and write ``fields.nc``, the native ``.vtu`` and ``summary.json``."""
    sol = solve_drum(params, verbose=verbose)
    return write_outputs(sol, fields_path, native_path, summary_path, grid_spacing=grid_spacing)


def write_figure4(sol: DrumSolution, path, n_stations: int = 41,
                  delta0_reference: float = 14.8e-3) -> Path:
    """Fig. 4 data as CSV (atomic): x (m), FEM surface streamwise speed and the two lens-model
    curves (m s-1); the header records both delta0 values (m)."""
    d = figure4_data(sol, n_stations, delta0_reference)
    lines = [f"# delta0_fem_m={d['delta0_fem_m']:.6g}, delta0_reference_m="
             f"{d['delta0_reference_m']:.6g}, half_length_m={d['half_length_m']:.6g}",
             "x_m,u_s_fem_m_s,u_s_lens_fem_delta0_m_s,u_s_lens_reference_m_s"]
    for row in zip(d["x_m"], d["u_s_fem_m_s"], d["u_s_lens_fem_delta0_m_s"],
                   d["u_s_lens_reference_m_s"], strict=True):
        lines.append(",".join(f"{v:.6g}" for v in row))
    return gio.write_text("\n".join(lines) + "\n", path)


def write_initial_mesh(params: DrumParameters, path, npz_path) -> dict:
    """The mesh the drum solve starts from (:func:`granseg.fem.drum.starting_mesh`: the
    straight initial surface at the first solve's size, the warm start's when there is one),
    as ``.vtu`` at ``path`` (to view) and losslessly at ``npz_path`` (the file the solve reads,
    :func:`read_initial_mesh`); returns its element count, area and surface element size.

    The solve moves and regenerates the mesh as the free surface evolves.
    """
    dm = starting_mesh(params)
    pts = dm.mesh.p.T
    export.write_native(path, export.Snapshot(pts, dm.mesh.t.T, np.zeros_like(pts)))
    write_mesh_file(npz_path, dm.mesh, dm.boundaries, dm.record,
                    surface_vertices=dm.surface_vertices, radius=dm.radius)
    return {"elements": dm.elements, "area_m2": dm.area(),
            "mesh_size_surface_m": dm.record["size_surface"]}


def read_initial_mesh(path) -> DrumMesh:
    """The :class:`~granseg.fem.mesh.DrumMesh` of a :func:`write_initial_mesh` file, with its
    record (``solve_drum`` checks the record against its parameters)."""
    mesh, boundaries, record, arrays = read_mesh_file(path)
    return DrumMesh(mesh, boundaries, arrays["surface_vertices"], float(arrays["radius"]),
                    record=record)


def export_fields(native_path, summary_path, fields_path, grid_spacing: float = 0.625e-3,
                  n_sub: int = 4) -> Path:
    """Contract file from a solved run's native ``.vtu`` and ``summary.json`` (the
    ``export_fields`` step when solving and exporting are separate)."""
    snap = export.read_native(native_path)
    summ = json.loads(Path(summary_path).read_text())
    R = float(summ["parameters"]["radius"])
    x, y = export.contract_grid(-R, R, -R, R, grid_spacing)
    attrs = {k: v for k, v in summ["parameters"].items() if v is not None}
    attrs.update(summ["rheology"])
    attrs.update(scene="drum", frame="lab", rotation="counter-clockwise",
                 delta0_m=summ["delta0_m"], repose_angle_deg=summ["repose_angle_deg"],
                 kinematic_residual=summ["kinematic_residual"], elements=summ["elements"])
    attrs = {k: (str(v) if isinstance(v, float) and not np.isfinite(v) else v)
             for k, v in attrs.items()}
    return export.export_flow(fields_path, snap, x, y, geometry="planar", n_sub=n_sub,
                              title="granseg FEM flow: rotating drum (steady)",
                              what="steady drum flow, Taylor-Hood P2/P1, regularised viscoplastic",
                              **attrs)
