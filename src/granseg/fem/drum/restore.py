"""A stored drum run read back (:func:`restore_drum`): the converged state of ``solve_flow`` as a
:class:`~granseg.fem.drum.DrumSolution`, for checks that re-solve on its mesh and surface."""

from __future__ import annotations

import json
from dataclasses import fields as dc_fields
from pathlib import Path

import numpy as np
from skfem import MeshTri

from ...errors import ParameterError
from .. import export
from ..mesh import DrumMesh
from .params import DrumParameters
from .solve import DrumSolution, flow_problem


def restore_drum(native_path, summary_path) -> DrumSolution:
    """The converged drum state from ``solve_flow``'s ``native.vtu`` and ``summary.json``.

    ``native.vtu`` holds the P2 velocity and the P1 pressure on the vertex + edge-midpoint
    refinement of the FEM mesh (:func:`granseg.fem.export.snapshot_from_p2`): the parent triangles
    and every DOF are recovered exactly, the wall is the boundary on the circle and the free
    surface the rest. The problem is rebuilt with the run's final parameters (``summary.json``).
    """
    snap = export.read_native(native_path)
    summ = json.loads(Path(summary_path).read_text())
    known = {f.name for f in dc_fields(DrumParameters)}
    kw = {k: (float(v) if isinstance(v, str) and v in ("inf", "-inf", "nan") else v)
          for k, v in summ["parameters"].items() if k in known}
    params = DrumParameters(**kw)
    tri = snap.triangles
    if tri.shape[0] % 4:
        raise ParameterError(f"{native_path}: {tri.shape[0]} triangles is not a 4-fold "
                             f"refinement of a P2 mesh")
    nt = tri.shape[0] // 4
    t = np.vstack([tri[:nt, 0], tri[nt:2 * nt, 1], tri[2 * nt:3 * nt, 2]])
    nv = int(t.max()) + 1
    # midpoint of each parent edge, keyed by its sorted vertex pair
    pairs = {(0, 1): tri[:nt, 1], (0, 2): tri[:nt, 2], (1, 2): tri[nt:2 * nt, 2]}
    key_to_mid = {}
    for (a, b), mid in pairs.items():
        lo, hi = np.minimum(t[a], t[b]), np.maximum(t[a], t[b])
        key_to_mid.update(zip((lo * nv + hi).tolist(), mid.tolist(), strict=True))
    mesh = MeshTri(snap.points[:nv].T.copy(), t.copy())
    f = mesh.facets
    fkey = (np.minimum(f[0], f[1]) * nv + np.maximum(f[0], f[1])).tolist()
    mid_of_facet = np.array([key_to_mid[k] for k in fkey])
    R = float(params.radius)
    bf = mesh.boundary_facets()
    on_circle = np.abs(np.hypot(mesh.p[0], mesh.p[1]) - R) < 1e-7 * R
    ends = f[:, bf]
    is_wall = on_circle[ends[0]] & on_circle[ends[1]]
    boundaries = {"wall": bf[is_wall], "free_surface": bf[~is_wall]}
    sv = _chain(f[:, bf[~is_wall]])
    if mesh.p[0, sv[0]] > mesh.p[0, sv[-1]]:
        sv = sv[::-1]
    dm = DrumMesh(mesh, boundaries, sv, R)
    problem = flow_problem(params, dm, params.regularisation)
    b = problem.ubasis
    u = np.zeros(b.N)
    for c in range(2):
        u[b.nodal_dofs[c]] = snap.velocity[:nv, c]
        u[b.facet_dofs[c]] = snap.velocity[mid_of_facet, c]
    pvec = np.zeros(problem.pbasis.N)
    pvec[problem.pbasis.nodal_dofs[0]] = np.asarray(snap.point_data["pressure"], float)[:nv]
    history = {"restored_from": str(native_path), "surface_steps": summ.get("surface_steps"),
               "newton_total": summ.get("newton_iterations_total"),
               "lambda": summ.get("regularisation_steps_s-1"),
               "kinematic_residual": summ.get("kinematic_residual_history")}
    return DrumSolution(params, dm, problem, u, pvec, history,
                           float(summ.get("wall_time_s", 0.0)))


def _chain(edges: np.ndarray) -> np.ndarray:
    """Vertices of a simple open path given by its edges (2, m), in path order."""
    nbr = {}
    for a, b in edges.T.tolist():
        nbr.setdefault(a, []).append(b)
        nbr.setdefault(b, []).append(a)
    ends = [v for v, n in nbr.items() if len(n) == 1]
    if len(ends) != 2 or any(len(n) > 2 for n in nbr.values()):
        raise ParameterError("free-surface edges do not form one open path")
    path = [ends[0]]
    prev = None
    while len(path) < len(nbr):
        nxt = [v for v in nbr[path[-1]] if v != prev]
        prev = path[-1]
        path.append(nxt[0])
    return np.asarray(path)
