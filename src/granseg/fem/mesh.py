"""gmsh Python-API helpers and the rotating-drum section mesh.

The drum section is the part of the disk of radius ``R`` (m, centre at the origin) below a free
surface given as a polyline of points from the left contact point to the right one, both on the
circle. The surface polyline is kept exactly (one mesh edge per segment), so the mesh's surface
vertices are the surface control points, in order. Element size is ``size_surface`` (m) within
``refine_depth`` of the surface (the flowing layer) and grows to ``size_wall`` in the bed.
Boundaries: ``wall`` (the circle) and ``free_surface``. Linear triangles are returned as a
scikit-fem ``MeshTri``; the flow solver raises them to P2/P1.

A mesh file (:func:`write_mesh_file`, :func:`read_mesh_file`) stores a ``MeshTri`` without loss:
float64 vertex coordinates and the elements in their order, so a solve that reads the file starts
from the same mesh, bit for bit, as one that builds it.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from skfem import MeshTri

from ..errors import ParameterError


@contextlib.contextmanager
def gmsh_session(name: str = "granseg"):
    """An initialised, silent gmsh session that is always finalised."""
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.model.add(name)
        yield gmsh
    finally:
        gmsh.finalize()


def triangles_to_skfem(points: np.ndarray, triangles: np.ndarray) -> MeshTri:
    """A ``MeshTri`` from ``(n, 2)`` points and ``(m, 3)`` triangles, oriented counter-clockwise."""
    p = np.asarray(points, float)
    t = np.asarray(triangles, np.int64).copy()
    a = p[t[:, 1]] - p[t[:, 0]]
    b = p[t[:, 2]] - p[t[:, 0]]
    neg = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] < 0
    t[neg, 1], t[neg, 2] = t[neg, 2].copy(), t[neg, 1].copy()
    return MeshTri(p.T.copy(), t.T.copy())


def _gmsh_triangles(gmsh):
    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = np.full(int(tags.max()) + 1, -1, np.int64)
    index[tags.astype(np.int64)] = np.arange(tags.size)
    pts = coords.reshape(-1, 3)[:, :2]
    etypes, _, enodes = gmsh.model.mesh.getElements(2)
    tri = [index[np.asarray(n, np.int64)].reshape(-1, 3) for et, n in zip(etypes, enodes,
                                                                           strict=True) if et == 2]
    if not tri:
        raise ParameterError("gmsh produced no triangles")
    t = np.vstack(tri)
    used = np.unique(t)
    remap = np.full(pts.shape[0], -1, np.int64)
    remap[used] = np.arange(used.size)
    return pts[used], remap[t], index, remap


@dataclass
class DrumMesh:
    """A meshed drum section.

    Attributes
    ----------
    mesh : MeshTri
    boundaries : dict
        ``wall`` and ``free_surface`` facet indices.
    surface_vertices : array
        Mesh vertex indices of the surface control points, left to right.
    radius : float
        Drum radius (m).
    record : dict, optional
        What the mesh was built from (:func:`read_mesh_file`'s record), for a mesh read from a
        file; a solve checks it against its own parameters.
    """

    mesh: MeshTri
    boundaries: dict
    surface_vertices: np.ndarray
    radius: float
    record: dict | None = None

    @property
    def elements(self) -> int:
        return int(self.mesh.t.shape[1])

    def area(self) -> float:
        """Area of the meshed section (m2)."""
        p, t = self.mesh.p, self.mesh.t
        a = p[:, t[1]] - p[:, t[0]]
        b = p[:, t[2]] - p[:, t[0]]
        return float(0.5 * np.sum(np.abs(a[0] * b[1] - a[1] * b[0])))


def drum_section(radius: float, surface: np.ndarray, size_surface: float,
                 size_wall: float | None = None, refine_depth: float | None = None) -> DrumMesh:
    """Mesh the part of the disk of ``radius`` (m) below the surface polyline ``surface``.

    Parameters
    ----------
    radius : float
        Drum radius R (m).
    surface : array (n, 2)
        Free-surface points (m) from the left contact point to the right one; the end points
        must lie on the circle (they are projected onto it).
    size_surface : float
        Element size (m) near the surface; also the spacing expected between surface points.
    size_wall : float, optional
        Element size (m) deep in the bed (default ``2.5 * size_surface``).
    refine_depth : float, optional
        Depth (m) below the surface meshed at ``size_surface`` (default ``0.3 R``).
    """
    R = float(radius)
    if not R > 0:
        raise ParameterError(f"radius must be > 0, got {radius!r}")
    if not size_surface > 0 or size_surface > R:
        raise ParameterError(f"size_surface must be in (0, R], got {size_surface!r}")
    s = np.asarray(surface, float).copy()
    if s.ndim != 2 or s.shape[1] != 2 or s.shape[0] < 3:
        raise ParameterError(f"surface must be (n >= 3, 2), got shape {s.shape}")
    for k in (0, -1):
        s[k] *= R / np.hypot(*s[k])
    if np.any(np.hypot(s[1:-1, 0], s[1:-1, 1]) >= R):
        raise ParameterError("free-surface points must lie inside the drum")
    hw = 2.5 * size_surface if size_wall is None else float(size_wall)
    depth = 0.3 * R if refine_depth is None else float(refine_depth)
    with gmsh_session("drum") as gmsh:
        geo = gmsh.model.geo
        ptags = [geo.addPoint(x, y, 0.0, size_surface) for x, y in s]
        centre = geo.addPoint(0.0, 0.0, 0.0, hw)
        lines = [geo.addLine(ptags[i], ptags[i + 1]) for i in range(len(ptags) - 1)]
        # wall from the right contact point clockwise (through the bottom) to the left one
        th_r = np.arctan2(s[-1, 1], s[-1, 0])
        th_l = np.arctan2(s[0, 1], s[0, 0])
        span = (th_r - th_l) % (2 * np.pi)
        n_arc = max(3, int(np.ceil(span / (0.6 * np.pi))))
        angles = th_r - span * np.arange(1, n_arc) / n_arc
        apts = [ptags[-1]] + [geo.addPoint(R * np.cos(a), R * np.sin(a), 0.0, hw)
                              for a in angles] + [ptags[0]]
        arcs = [geo.addCircleArc(apts[i], centre, apts[i + 1]) for i in range(len(apts) - 1)]
        loop = geo.addCurveLoop(lines + arcs)
        surf = geo.addPlaneSurface([loop])
        for ln in lines:
            geo.mesh.setTransfiniteCurve(ln, 2)
        geo.synchronize()
        f_dist = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(f_dist, "CurvesList", lines)
        gmsh.model.mesh.field.setNumber(f_dist, "Sampling", 20)
        f_thr = gmsh.model.mesh.field.add("Threshold")
        gmsh.model.mesh.field.setNumber(f_thr, "InField", f_dist)
        gmsh.model.mesh.field.setNumber(f_thr, "SizeMin", size_surface)
        gmsh.model.mesh.field.setNumber(f_thr, "SizeMax", hw)
        gmsh.model.mesh.field.setNumber(f_thr, "DistMin", depth)
        gmsh.model.mesh.field.setNumber(f_thr, "DistMax", depth + 0.3 * R)
        gmsh.model.mesh.field.setAsBackgroundMesh(f_thr)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.Algorithm", 6)
        gmsh.model.addPhysicalGroup(2, [surf], name="material")
        gmsh.model.mesh.generate(2)
        pts, tri, index, remap = _gmsh_triangles(gmsh)
        wall_nodes = set()
        for a in arcs:
            tags, _, _ = gmsh.model.mesh.getNodes(1, a, includeBoundary=True)
            wall_nodes.update(remap[index[tags.astype(np.int64)]].tolist())
        surf_v = []
        for pt in ptags:
            tags, _, _ = gmsh.model.mesh.getNodes(0, pt)
            surf_v.append(int(remap[index[int(tags[0])]]))
    mesh = triangles_to_skfem(pts, tri)
    bf = mesh.boundary_facets()
    ends = mesh.facets[:, bf]
    wn = np.zeros(mesh.p.shape[1], bool)
    wn[list(wall_nodes)] = True
    is_wall = wn[ends[0]] & wn[ends[1]]
    boundaries = {"wall": bf[is_wall], "free_surface": bf[~is_wall]}
    return DrumMesh(mesh, boundaries, np.asarray(surf_v), R)


def annulus(r_inner: float, r_outer: float, size: float) -> tuple[MeshTri, dict]:
    """Mesh of the annulus ``r_inner < r < r_outer`` (m); boundaries ``inner`` and ``outer``."""
    if not 0 < r_inner < r_outer:
        raise ParameterError(f"need 0 < r_inner < r_outer, got {r_inner!r}, {r_outer!r}")
    with gmsh_session("annulus") as gmsh:
        occ = gmsh.model.occ
        d1 = occ.addDisk(0, 0, 0, r_outer, r_outer)
        d0 = occ.addDisk(0, 0, 0, r_inner, r_inner)
        occ.cut([(2, d1)], [(2, d0)])
        occ.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMin", size)
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.model.mesh.generate(2)
        pts, tri, _, _ = _gmsh_triangles(gmsh)
    mesh = triangles_to_skfem(pts, tri)
    bf = mesh.boundary_facets()
    mid = 0.5 * (mesh.p[:, mesh.facets[0, bf]] + mesh.p[:, mesh.facets[1, bf]])
    r = np.hypot(*mid)
    inner = np.abs(r - r_inner) < np.abs(r - r_outer)
    return mesh, {"inner": bf[inner], "outer": bf[~inner]}


def write_mesh_file(path, mesh: MeshTri, boundaries: dict, record: dict, **arrays) -> Path:
    """Store ``mesh`` losslessly as ``.npz`` (atomic): vertices (float64), elements (int64, in
    order), each boundary's facet indices with the facets' vertex pairs, ``record`` (a dict of
    what the mesh was built from, as JSON) and further named ``arrays``."""
    from .. import io as gio

    data = {"p": np.asarray(mesh.p, np.float64), "t": np.asarray(mesh.t, np.int64),
            "record": np.array(json.dumps(record, sort_keys=True))}
    for name, facets in boundaries.items():
        facets = np.asarray(facets, np.int64)
        data[f"boundary/{name}"] = facets
        data[f"boundary_vertices/{name}"] = np.asarray(mesh.facets[:, facets], np.int64)
    for name, value in arrays.items():
        data[f"array/{name}"] = np.asarray(value)
    path = Path(path)
    with gio.atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **data)
    return path


def read_mesh_file(path) -> tuple[MeshTri, dict, dict, dict]:
    """``(mesh, boundaries, record, arrays)`` from a :func:`write_mesh_file` file.

    Raises
    ------
    ParameterError
        If a boundary's facets do not join the vertices stored with them (the file does not
        hold the mesh it was written from).
    """
    # Loading gmsh's library changes the last bits of later floating-point results in the
    # process (the hopper discharge's first pressure field by ~1e-12 Pa, and its later remeshes
    # with it). A solve that builds its starting mesh has loaded gmsh before its first Newton
    # solve; one that reads the mesh loads it here, so the two compute the same numbers.
    import gmsh  # noqa: F401

    with np.load(path, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    mesh = MeshTri(data["p"], data["t"])
    if not (np.array_equal(mesh.p, data["p"]) and np.array_equal(mesh.t, data["t"])):
        raise ParameterError(f"{path}: the stored elements are not in scikit-fem's order")
    boundaries, arrays = {}, {}
    for key, value in data.items():
        if key.startswith("boundary/"):
            name = key.split("/", 1)[1]
            if not np.array_equal(mesh.facets[:, value], data[f"boundary_vertices/{name}"]):
                raise ParameterError(f"{path}: boundary {name!r} does not match its facets")
            boundaries[name] = value
        elif key.startswith("array/"):
            arrays[key.split("/", 1)[1]] = value
    return mesh, boundaries, json.loads(str(data["record"])), arrays
