"""FEM nodal fields -> the regular flow-field contract grid, and native mesh output (shared).

A FEM snapshot is a triangulation (points ``(n, 2)`` in m, triangles ``(m, 3)``) with nodal
velocity ``(n, 2)`` in m s-1. It is transferred to the contract grid of cell centres by
**piecewise-linear interpolation on the triangles** (as the paper's FEM-to-ADS transfer).
Quadratic (P2) fields are first split onto the 4-fold refined linear triangulation of vertices and
edge midpoints (:func:`snapshot_from_p2`), so the transfer uses every FEM node and stays linear.

``material_fraction`` of a cell is the covered share of the cell, estimated on ``n_sub x n_sub``
sub-points (area-weighted, and r-weighted when axisymmetric). Velocities are the linear interpolant
at the cell centre if it lies in the mesh, else at the centroid of the covered sub-points (partial
cells on the material boundary), and zero in empty cells.

Public API (stable; used by the drum and hopper scenes)
-------------------------------------------------------
``Snapshot(points, triangles, velocity, point_data={})``
``snapshot_from_p2(basis, u)`` -- a P2 vector field of scikit-fem -> refined linear Snapshot
``contract_grid(xmin, xmax, ymin, ymax, dx, dy=None, geometry="planar")`` -> ``(x, y)``
``interpolate_to_grid(snapshot, x, y, geometry="planar", n_sub=4)`` -> dict of arrays ``(ny, nx)``
``flow_fields_dataset(snapshots, x, y, times=None, geometry=..., outlet=None, **attrs)``
``export_flow(path, snapshots, x, y, ...)`` -> path written atomically (``granseg.io.write_netcdf``)
``write_native(path, snapshot)`` -> ``.vtu`` (meshio) with all point data
``write_native_series(path_pvd, snapshots, times)`` -> a ``.pvd`` collection of ``.vtu`` files
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import io as gio
from ..errors import ContractError, ParameterError


@dataclass
class Snapshot:
    """One FEM state on a linear triangulation (SI units)."""

    points: np.ndarray
    triangles: np.ndarray
    velocity: np.ndarray
    point_data: dict = field(default_factory=dict)

    def __post_init__(self):
        self.points = np.asarray(self.points, float)
        self.triangles = np.asarray(self.triangles, np.int64)
        self.velocity = np.asarray(self.velocity, float)
        n = self.points.shape[0]
        if self.points.ndim != 2 or self.points.shape[1] != 2:
            raise ParameterError(f"points must be (n, 2), got shape {self.points.shape}")
        if self.triangles.ndim != 2 or self.triangles.shape[1] != 3:
            raise ParameterError(f"triangles must be (m, 3), got shape {self.triangles.shape}")
        if self.velocity.shape != (n, 2):
            raise ParameterError(f"velocity must be ({n}, 2), got shape {self.velocity.shape}")
        if self.triangles.min() < 0 or self.triangles.max() >= n:
            raise ParameterError("triangles index points outside 0..n-1")


def _p2_refinement(mesh):
    """Vertex + edge-midpoint triangulation of a MeshTri: (points, triangles, edge index map)."""
    nv = mesh.p.shape[1]
    mid = 0.5 * (mesh.p[:, mesh.facets[0]] + mesh.p[:, mesh.facets[1]])
    pts = np.hstack([mesh.p, mid]).T
    t = mesh.t
    # identify the edge of each local pair (i, j) from facet vertex sets
    f = mesh.t2f  # (3, nt) facets of each triangle
    fv = np.sort(mesh.facets[:, f.ravel()].T, axis=1).reshape(3, -1, 2)

    def edge(i, j):
        a = np.sort(np.vstack([t[i], t[j]]).T, axis=1)
        out = np.full(t.shape[1], -1)
        for k in range(3):
            hit = np.all(fv[k] == a, axis=1)
            out[hit] = f[k, hit]
        return out + nv

    e01, e12, e02 = edge(0, 1), edge(1, 2), edge(0, 2)
    tri = np.vstack([
        np.vstack([t[0], e01, e02]).T,
        np.vstack([e01, t[1], e12]).T,
        np.vstack([e02, e12, t[2]]).T,
        np.vstack([e01, e12, e02]).T,
    ])
    return pts, tri


def snapshot_from_p2(basis, u, point_data: dict | None = None, scalars: dict | None = None):
    """Refined linear :class:`Snapshot` of a P2 vector field ``u`` on scikit-fem ``basis``.

    Parameters
    ----------
    basis : skfem.CellBasis
        Basis of ``ElementVector(ElementTriP2())`` on a ``MeshTri``.
    u : array
        DOF vector of the velocity (m s-1).
    point_data : dict, optional
        Extra arrays already given at the refined points ``(n_vertices + n_edges,)``.
    scalars : dict, optional
        ``name -> (scalar_basis, dofs)`` for P1 or P2 scalar fields (e.g. pressure), evaluated at
        the refined points (P1 fields are averaged onto the edge midpoints, which is exact).
    """
    mesh = basis.mesh
    pts, tri = _p2_refinement(mesh)
    nv = mesh.p.shape[1]
    vel = np.zeros((pts.shape[0], 2))
    for c in range(2):
        vel[:nv, c] = u[basis.nodal_dofs[c]]
        vel[nv:, c] = u[basis.facet_dofs[c]]
    pdata = dict(point_data or {})
    for name, (sb, dofs) in (scalars or {}).items():
        vals = np.zeros(pts.shape[0])
        vals[:nv] = dofs[sb.nodal_dofs[0]]
        if sb.facet_dofs.shape[0] > 0:
            vals[nv:] = dofs[sb.facet_dofs[0]]
        else:
            vals[nv:] = 0.5 * (vals[mesh.facets[0]] + vals[mesh.facets[1]])
        pdata[name] = vals
    return Snapshot(pts, tri, vel, pdata)


def contract_grid(xmin, xmax, ymin, ymax, dx, dy=None, geometry="planar"):
    """Cell-centre coordinates covering ``[xmin, xmax] x [ymin, ymax]`` with spacing ``dx, dy`` (m).

    The box is enlarged outward to whole cells. Axisymmetric grids start at ``r = 0`` (the axis is
    the inner face of the first column), so ``x[0] = dx / 2``.
    """
    dy = dx if dy is None else dy
    if not (dx > 0 and dy > 0):
        raise ParameterError(f"grid spacing must be > 0, got dx={dx!r}, dy={dy!r}")
    if not (xmax > xmin and ymax > ymin):
        raise ParameterError(f"empty grid box x=[{xmin!r}, {xmax!r}], y=[{ymin!r}, {ymax!r}]")
    if geometry == "axisymmetric":
        if xmin < -1e-12:
            raise ParameterError(f"axisymmetric grid needs xmin >= 0, got {xmin!r}")
        xmin = 0.0
    nx = int(np.ceil((xmax - xmin) / dx - 1e-9))
    ny = int(np.ceil((ymax - ymin) / dy - 1e-9))
    x = xmin + dx * (np.arange(nx) + 0.5)
    y = ymin + dy * (np.arange(ny) + 0.5)
    return x, y


def _interpolators(snap: Snapshot):
    import matplotlib.tri as mtri

    tri = mtri.Triangulation(snap.points[:, 0], snap.points[:, 1], snap.triangles)
    finder = tri.get_trifinder()
    return tri, finder


def _linear(tri, finder, values, px, py):
    import matplotlib.tri as mtri

    interp = mtri.LinearTriInterpolator(tri, values, trifinder=finder)
    out = interp(px, py)
    return np.ma.filled(out.astype(float), np.nan)


def sampler(snap: Snapshot):
    """``at(values, pts)``: point values ``values`` of ``snap`` (one per point) at the points
    ``pts`` (2, n), linear on the triangles; points outside (or round-off outside) the
    triangulation take the value of the nearest point. The mesh-to-mesh transfer of both scenes
    (a state moved to a remeshed region as a Newton warm start)."""
    from scipy.spatial import cKDTree

    tri, finder = _interpolators(snap)
    tree = cKDTree(snap.points)

    def at(values, pts):
        v = _linear(tri, finder, values, pts[0], pts[1])
        bad = np.isnan(v)
        if np.any(bad):
            _, idx = tree.query(np.asarray(pts)[:, bad].T)
            v[bad] = values[idx]
        return v

    return at


def interpolate_to_grid(snap: Snapshot, x, y, geometry: str = "planar", n_sub: int = 4,
                        fields: tuple[str, ...] = ()):
    """Linear transfer of a snapshot onto the grid of cell centres ``x``, ``y``.

    Returns
    -------
    dict
        ``velocity_x``, ``velocity_y`` (m s-1, 0 outside the material), ``material_fraction``
        (1), plus each name in ``fields`` taken from ``snap.point_data`` (NaN outside), all
        ``(ny, nx)``.
    """
    if geometry not in gio.GEOMETRIES:
        raise ContractError(f"geometry must be one of {gio.GEOMETRIES}, got {geometry!r}")
    if n_sub < 1:
        raise ParameterError(f"n_sub must be >= 1, got {n_sub!r}")
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    dx = gio.check_coordinate("x", x)
    dy = gio.check_coordinate("y", y)
    tri, finder = _interpolators(snap)
    X, Y = np.meshgrid(x, y)
    # sub-points of each cell, offsets in (-1/2, 1/2)
    off = (np.arange(n_sub) + 0.5) / n_sub - 0.5
    ox, oy = np.meshgrid(off * dx, off * dy)
    sx = X[..., None] + ox.ravel()
    sy = Y[..., None] + oy.ravel()
    inside = finder(sx.ravel(), sy.ravel()).reshape(sx.shape) >= 0
    w = np.maximum(sx, 0.0) if geometry == "axisymmetric" else np.ones_like(sx)
    wsum = w.sum(axis=-1)
    frac = np.where(wsum > 0, (w * inside).sum(axis=-1) / np.where(wsum > 0, wsum, 1), 0.0)
    frac = np.clip(frac, 0.0, 1.0)
    # evaluation point: centre if inside, else centroid of covered sub-points
    cin = finder(X.ravel(), Y.ravel()).reshape(X.shape) >= 0
    cnt = inside.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        gx = np.where(cnt > 0, (sx * inside).sum(-1) / np.maximum(cnt, 1), X)
        gy = np.where(cnt > 0, (sy * inside).sum(-1) / np.maximum(cnt, 1), Y)
    ex = np.where(cin, X, gx)
    ey = np.where(cin, Y, gy)
    out = {"material_fraction": frac}
    names = [("velocity_x", snap.velocity[:, 0]), ("velocity_y", snap.velocity[:, 1])]
    names += [(k, np.asarray(snap.point_data[k], float)) for k in fields]
    for name, vals in names:
        v = _linear(tri, finder, vals, ex, ey)
        missing = np.isnan(v) & (frac > 0)
        if np.any(missing):
            # centroid of a non-convex covered part may fall outside: take a covered sub-point
            idx = np.argmax(inside, axis=-1)
            px = np.take_along_axis(sx, idx[..., None], -1)[..., 0]
            py = np.take_along_axis(sy, idx[..., None], -1)[..., 0]
            v2 = _linear(tri, finder, vals, px, py)
            v = np.where(missing, v2, v)
        fill = 0.0 if name.startswith("velocity") else np.nan
        out[name] = np.where(frac > 0, np.nan_to_num(v, nan=fill), fill)
    return out


def flow_fields_dataset(snapshots, x, y, times=None, geometry: str = "planar", outlet=None,
                        periodic_x: bool = False, n_sub: int = 4, title: str = "granseg FEM flow",
                        what: str = "FEM flow field", **attrs):
    """Contract dataset (``granseg.io.flow_dataset``) from one snapshot or a time series.

    ``snapshots`` is a :class:`Snapshot` (steady) or a sequence of them with ``times`` (s); each
    snapshot may have its own mesh. ``attrs`` become global attributes (run parameters).
    """
    if isinstance(snapshots, Snapshot):
        snapshots = [snapshots]
        if times is not None and np.size(times) != 1:
            raise ParameterError("one snapshot needs at most one time")
    snapshots = list(snapshots)
    if times is not None:
        times = np.atleast_1d(np.asarray(times, float))
        if times.size != len(snapshots):
            raise ParameterError(f"{len(snapshots)} snapshots but {times.size} times")
    elif len(snapshots) != 1:
        raise ParameterError("a time series of snapshots needs times")
    grids = [interpolate_to_grid(s, x, y, geometry=geometry, n_sub=n_sub) for s in snapshots]
    stack = {k: np.stack([g[k] for g in grids]) for k in grids[0]}
    if times is None or times.size == 1:
        stack = {k: v[0] for k, v in stack.items()}
        times_arg = None
    else:
        times_arg = times
    return gio.flow_dataset(
        x, y, stack["velocity_x"], stack["velocity_y"], stack["material_fraction"],
        time=times_arg, outlet=outlet, geometry=geometry, periodic_x=periodic_x, title=title,
        what=what, interpolation="piecewise linear on FEM triangles (P2 split 4-fold)",
        material_fraction_subsamples=n_sub, **attrs,
    )


def export_flow(path, snapshots, x, y, **kwargs) -> Path:
    """Write the contract file at ``path`` atomically; see :func:`flow_fields_dataset`."""
    ds = flow_fields_dataset(snapshots, x, y, **kwargs)
    return gio.write_netcdf(ds, path)


def write_native(path, snap: Snapshot) -> Path:
    """Native FEM output: mesh and nodal fields as a VTK ``.vtu`` file (meshio), atomically."""
    import meshio

    path = Path(path)
    pts = np.column_stack([snap.points, np.zeros(len(snap.points))])
    pdata = {"velocity": np.column_stack([snap.velocity, np.zeros(len(snap.points))])}
    pdata.update({k: np.asarray(v, float) for k, v in snap.point_data.items()})
    m = meshio.Mesh(pts, [("triangle", snap.triangles)], point_data=pdata)
    with gio.atomic_path(path) as tmp:
        meshio.write(tmp, m, file_format="vtu")
    return path


def write_native_series(path, snapshots, times) -> Path:
    """A ParaView ``.pvd`` collection at ``path`` with one ``.vtu`` per snapshot beside it."""
    path = Path(path)
    times = np.atleast_1d(np.asarray(times, float))
    snapshots = list(snapshots)
    if times.size != len(snapshots):
        raise ParameterError(f"{len(snapshots)} snapshots but {times.size} times")
    lines = ['<?xml version="1.0"?>', '<VTKFile type="Collection" version="0.1">', "<Collection>"]
    for i, (t, s) in enumerate(zip(times, snapshots, strict=True)):
        name = f"{path.stem}_{i:05d}.vtu"
        write_native(path.parent / name, s)
        lines.append(f'<DataSet timestep="{t:.9g}" file="{name}"/>')
    lines += ["</Collection>", "</VTKFile>", ""]
    return gio.write_text("\n".join(lines), path)


def read_native(path) -> Snapshot:
    """Read a ``.vtu`` written by :func:`write_native` back into a :class:`Snapshot`."""
    import meshio

    m = meshio.read(path)
    tri = m.get_cells_type("triangle")
    pdata = {k: np.asarray(v) for k, v in m.point_data.items() if k != "velocity"}
    return Snapshot(m.points[:, :2], tri, np.asarray(m.point_data["velocity"])[:, :2], pdata)
