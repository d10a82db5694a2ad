"""Finite-volume grid, material mask, face fluxes and their discrete divergence-free projection.

The ADS equation is solved in conservative form on the contract's regular grid of cell centres
(``ny`` rows along ``y``, ``nx`` columns along ``x``). Cell ``(i, j)`` has volume
``V = dx dy`` (planar, per metre of depth) or ``V = 2 pi r_j dr dz`` (axisymmetric, ``x = r``).
Face arrays:

* x-faces ``(ny, nx + 1)``: face ``j`` is the left face of column ``j`` at ``x_j - dx/2``; area
  ``dy`` (planar) or ``2 pi r_face dz`` (axisymmetric; zero on the axis ``r = 0``). With periodic
  ``x`` face ``0`` joins column ``nx - 1`` to column ``0`` and face ``nx`` duplicates it.
* y-faces ``(ny + 1, nx)``: face ``i`` is the bottom face of row ``i``; area ``dx`` or
  ``2 pi r_j dr``.

A face is *open* when both cells beside it are material cells (``material_fraction`` at or above
the threshold); walls, the axis and faces touching non-material cells are closed: every flux
(advective, diffusive, percolation) through them is zero. Face volume fluxes ``F = A u_face``
(m^3/s, or m^2/s planar) use the mean of the two cell-centre velocities. Since interpolated or
coarse-grained fields are only approximately divergence-free, :class:`Projector` corrects them by
``F <- F - w (phi_R - phi_L)``, ``w = A / h``, with ``phi`` from the graph-Laplacian system
``L phi = target - div F`` on the material cells (one cell pinned per connected component),
factorised once (:func:`granseg.sparse.factorize_spd`: Cholesky by PARDISO, planar; SuperLU for
the ill-conditioned r-weighted axisymmetric system) and reused for every flow sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph

from ..sparse import factorize_spd

SHEAR_DEFINITIONS = ("dvx_dy", "magnitude")
#: Directions of the percolation flux: along gravity (paper eq. 5) or along the gravity
#: component normal to the local shear plane (Gray & Thornton 2005; Fan et al. 2014)
DIRECTIONS = ("gravity", "shear_normal")
#: How the outputs describe each direction
DIRECTION_DEFINITIONS = {
    "gravity": "along gravity (paper eq. 5): S gamma c (1 - c) on y-faces, none on x-faces",
    "shear_normal": "along the gravity component normal to the local shear plane, "
                    "S gamma c (1 - c) (g . n) n, n normal to the face velocity (Gray & Thornton "
                    "2005; Fan et al. 2014); gravity's direction where the face speed <= 1e-6 "
                    "of the largest",
}
#: Face speed, as a share of the sample's largest material speed, at or below which a face
#: has no streamline direction and ``shear_normal`` falls back to gravity's direction
SPEED_FLOOR = 1e-6


@dataclass
class Grid:
    """Geometry of the regular cell-centred grid (lengths in m)."""

    x: np.ndarray
    y: np.ndarray
    geometry: str = "planar"
    periodic_x: bool = False

    def __post_init__(self):
        self.x = np.asarray(self.x, float)
        self.y = np.asarray(self.y, float)
        self.nx, self.ny = self.x.size, self.y.size
        self.dx = float((self.x[-1] - self.x[0]) / (self.nx - 1))
        self.dy = float((self.y[-1] - self.y[0]) / (self.ny - 1))
        ny, nx, dx, dy = self.ny, self.nx, self.dx, self.dy
        if self.geometry == "axisymmetric":
            r_face = self.x[0] - dx / 2 + dx * np.arange(nx + 1)
            r_face[0] = 0.0 if abs(r_face[0]) < 1e-9 * dx else r_face[0]
            self.V = np.broadcast_to(2 * np.pi * self.x * dx * dy, (ny, nx)).copy()
            self.Ax = np.broadcast_to(2 * np.pi * r_face * dy, (ny, nx + 1)).copy()
            self.Ay = np.broadcast_to(2 * np.pi * self.x * dx, (ny + 1, nx)).copy()
        else:
            self.V = np.full((ny, nx), dx * dy)
            self.Ax = np.full((ny, nx + 1), dy)
            self.Ay = np.full((ny + 1, nx), dx)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.ny, self.nx)

    def open_faces(self, active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Boolean masks of open x-faces ``(ny, nx+1)`` and y-faces ``(ny+1, nx)``."""
        ox = np.zeros((self.ny, self.nx + 1), bool)
        ox[:, 1:-1] = active[:, :-1] & active[:, 1:]
        if self.periodic_x:
            ox[:, 0] = ox[:, -1] = active[:, -1] & active[:, 0]
        ox &= self.Ax > 0
        oy = np.zeros((self.ny + 1, self.nx), bool)
        oy[1:-1, :] = active[:-1, :] & active[1:, :]
        return ox, oy

    def face_fluxes(self, vx, vy, ox, oy) -> tuple[np.ndarray, np.ndarray]:
        """Face volume fluxes from cell-centre velocities (m/s), zero on closed faces."""
        ux = np.zeros((self.ny, self.nx + 1))
        ux[:, 1:-1] = 0.5 * (vx[:, :-1] + vx[:, 1:])
        if self.periodic_x:
            ux[:, 0] = ux[:, -1] = 0.5 * (vx[:, -1] + vx[:, 0])
        uy = np.zeros((self.ny + 1, self.nx))
        uy[1:-1, :] = 0.5 * (vy[:-1, :] + vy[1:, :])
        return np.where(ox, ux * self.Ax, 0.0), np.where(oy, uy * self.Ay, 0.0)

    def face_conductances(self, D, ox, oy) -> tuple[np.ndarray, np.ndarray]:
        """Diffusive conductances ``K = D_face A / h`` of x- and y-faces from a cell field ``D``.

        ``D`` (ny, nx) is the diffusivity of each cell (m^2/s, finite and >= 0 on material
        cells); the result is in m^3/s (axisymmetric) or m^2/s (planar), zero on closed faces.
        ``D_face`` is the harmonic mean ``2 D_L D_R / (D_L + D_R)`` of the two cells (0 when both
        are 0): the two half cells of a face in series, ``(c_R - c_L) / (h / (2 D_L) +
        h / (2 D_R))``, carry the same flux, so the discrete flux is continuous and exact for a
        piecewise-constant ``D`` with jumps on faces in 1-D, and second order for a smooth ``D``
        (where it differs from the arithmetic mean by ``O(h^2)``). A cell with ``D = 0`` passes
        no diffusive flux, as a non-conducting layer in series would; the arithmetic mean would
        let a stagnant (``D = 0``) cell exchange at half its neighbour's rate.
        """
        D = np.asarray(D, float)

        def hmean(a, b):
            s = a + b
            with np.errstate(invalid="ignore", divide="ignore"):
                return np.where(s > 0, 2.0 * a * b / np.where(s > 0, s, 1.0), 0.0)

        dx_f = np.zeros((self.ny, self.nx + 1))
        dx_f[:, 1:-1] = hmean(D[:, :-1], D[:, 1:])
        if self.periodic_x:
            dx_f[:, 0] = dx_f[:, -1] = hmean(D[:, -1], D[:, 0])
        dy_f = np.zeros((self.ny + 1, self.nx))
        dy_f[1:-1, :] = hmean(D[:-1, :], D[1:, :])
        return (np.where(ox, dx_f * self.Ax / self.dx, 0.0),
                np.where(oy, dy_f * self.Ay / self.dy, 0.0))

    @staticmethod
    def divergence(Fx, Fy) -> np.ndarray:
        """Net outflow of each cell, ``sum of outward face fluxes`` (volume per second)."""
        return Fx[:, 1:] - Fx[:, :-1] + Fy[1:, :] - Fy[:-1, :]

    def face_shear(self, vx, vy, active, oy, definition: str) -> np.ndarray:
        """Shear rate (1/s) at y-faces, zero on closed faces.

        ``"dvx_dy"``: ``|dv_x/dy|`` (paper eq. 3) by the two-point difference across the face.
        ``"magnitude"``: ``sqrt(2 D:D)`` with ``D`` the strain-rate tensor; planar
        ``2 D:D = 2 u_x^2 + 2 v_y^2 + (u_y + v_x)^2``, axisymmetric adds ``2 (u_r / r)^2``.
        Derivatives normal to the face are two-point differences; tangential ones are the mean of
        the two cells' central (one-sided at the material edge) differences.
        """
        g = np.zeros((self.ny + 1, self.nx))
        uy = (vx[1:, :] - vx[:-1, :]) / self.dy
        if definition == "dvx_dy":
            g[1:-1, :] = np.abs(uy)
        elif definition == "magnitude":
            vyy = (vy[1:, :] - vy[:-1, :]) / self.dy
            ux_c = self._ddx(vx, active)
            vx_c = self._ddx(vy, active)
            uxf = 0.5 * (ux_c[1:, :] + ux_c[:-1, :])
            vxf = 0.5 * (vx_c[1:, :] + vx_c[:-1, :])
            s = 2 * uxf**2 + 2 * vyy**2 + (uy + vxf) ** 2
            if self.geometry == "axisymmetric":
                hoop = 0.5 * (vx[1:, :] + vx[:-1, :]) / self.x[None, :]
                s = s + 2 * hoop**2
            g[1:-1, :] = np.sqrt(s)
        else:
            raise ValueError(definition)
        return np.where(oy, g, 0.0)

    def face_shear_x(self, vx, vy, active, ox, definition: str) -> np.ndarray:
        """Shear rate (1/s) at x-faces, zero on closed faces: :meth:`face_shear` transposed.

        ``"dvx_dy"``: ``|dv_x/dy|``, the mean of the two cells' central (one-sided at the
        material edge) y-differences. ``"magnitude"``: ``sqrt(2 D:D)`` with the derivatives
        normal to the face (``d/dx``) two-point differences across it, the tangential ones
        (``d/dy``) the mean of the two cells' central differences, and the axisymmetric hoop
        term ``u_r / r`` from the face mean of ``u_r`` and the face radius (the axis face is
        closed).
        """
        nx = self.nx
        if self.periodic_x:
            jl, jr = np.r_[nx - 1, np.arange(nx)], np.r_[np.arange(nx), 0]
        else:
            jl, jr = np.r_[0, np.arange(nx - 1), nx - 1], np.r_[0, np.arange(1, nx), nx - 1]
        uy_c = self._ddy(vx, active)
        uyf = 0.5 * (uy_c[:, jl] + uy_c[:, jr])
        if definition == "dvx_dy":
            g = np.abs(uyf)
        elif definition == "magnitude":
            uxx = (vx[:, jr] - vx[:, jl]) / self.dx
            vxx = (vy[:, jr] - vy[:, jl]) / self.dx
            vy_c = self._ddy(vy, active)
            vyf = 0.5 * (vy_c[:, jl] + vy_c[:, jr])
            s = 2 * uxx**2 + 2 * vyf**2 + (uyf + vxx) ** 2
            if self.geometry == "axisymmetric":
                r_face = self.x[0] - self.dx / 2 + self.dx * np.arange(nx + 1)
                with np.errstate(divide="ignore", invalid="ignore"):
                    hoop = np.where(np.abs(r_face) > 1e-9 * self.dx,
                                    0.5 * (vx[:, jl] + vx[:, jr]) / r_face[None, :], 0.0)
                s = s + 2 * hoop**2
            g = np.sqrt(s)
        else:
            raise ValueError(definition)
        return np.where(ox, g, 0.0)

    def face_percolation(self, vx, vy, active, ox, oy, shear: str,
                         direction: str) -> tuple[np.ndarray | None, np.ndarray]:
        """Percolation rates ``(gx, gy)`` (1/s) of x- and y-faces: the fines' percolation flux
        through a face is ``S g A c (1 - c)`` (upwinded), positive rightward (x) / downward (y).

        ``"gravity"`` (paper eq. 5): ``gy`` = :meth:`face_shear`, ``gx`` None (no x-face
        percolation). ``"shear_normal"`` (Gray & Thornton 2005, Proc. R. Soc. A 461, 1447;
        Fan et al. 2014, J. Fluid Mech. 741, 252): the segregation velocity of the fines is
        ``w = S gamma (1 - c) (g_hat . n) n`` with ``n`` the unit normal of the local shear
        plane, normal to the streamline, ``n = (-u_y, u_x) / |u|`` (``u`` the face velocity,
        the mean of the two cells' as in :meth:`face_fluxes`; the sign of ``n`` does not
        matter) and ``g_hat = (0, -1)``: ``(g_hat . n) n = (u_x u_y, -u_x^2) / |u|^2``. So
        ``gy = gamma_y u_x^2 / |u|^2 >= 0`` (never upward) and ``gx = gamma_x u_x u_y / |u|^2``
        (signed), ``gamma`` the ``shear`` measure at each face (:meth:`face_shear`,
        :meth:`face_shear_x`). A horizontal stream (``u_y = 0``) gives the paper's flux exactly;
        a vertical one (``u_x = 0``) none. Where ``|u|`` is at most :data:`SPEED_FLOOR` times
        the largest material cell speed (no streamline direction, e.g. a stagnant zone, where
        ``gamma`` vanishes too) the paper's direction is used: the flux is then continuous with
        the paper's model where the flow stops, rather than switched off by a direction that
        round-off sets.
        """
        gy = self.face_shear(vx, vy, active, oy, shear)
        if direction == "gravity":
            return None, gy
        if direction != "shear_normal":
            raise ValueError(direction)
        speed = np.sqrt(vx**2 + vy**2)
        floor2 = (SPEED_FLOOR * float(speed[active].max(initial=0.0))) ** 2
        # y-faces: rows i - 1 and i
        uxy = np.zeros((self.ny + 1, self.nx))
        uyy = np.zeros((self.ny + 1, self.nx))
        uxy[1:-1] = 0.5 * (vx[:-1] + vx[1:])
        uyy[1:-1] = 0.5 * (vy[:-1] + vy[1:])
        s2 = uxy**2 + uyy**2
        moving = s2 > floor2
        fy = np.where(moving, uxy**2 / np.where(moving, s2, 1.0), 1.0)
        # x-faces: columns j - 1 and j (periodic face 0 joins nx - 1 and 0)
        nx = self.nx
        if self.periodic_x:
            jl, jr = np.r_[nx - 1, np.arange(nx)], np.r_[np.arange(nx), 0]
        else:
            jl, jr = np.r_[0, np.arange(nx - 1), nx - 1], np.r_[0, np.arange(1, nx), nx - 1]
        uxx = 0.5 * (vx[:, jl] + vx[:, jr])
        uyx = 0.5 * (vy[:, jl] + vy[:, jr])
        s2 = uxx**2 + uyx**2
        moving = s2 > floor2
        fx = np.where(moving, uxx * uyx / np.where(moving, s2, 1.0), 0.0)
        gx = self.face_shear_x(vx, vy, active, ox, shear) * fx
        return np.where(ox, gx, 0.0), np.where(oy, gy * fy, 0.0)

    def _ddx(self, f, active) -> np.ndarray:
        """x-derivative at cell centres: central between material neighbours, else one-sided."""
        return self._dd(f, active, 1, self.dx, self.periodic_x)

    def _ddy(self, f, active) -> np.ndarray:
        """y-derivative at cell centres: central between material neighbours, else one-sided."""
        return self._dd(f, active, 0, self.dy, False)

    @staticmethod
    def _dd(f, active, axis: int, h: float, periodic: bool) -> np.ndarray:
        """Derivative along ``axis`` of a cell field (spacing ``h``): central where both
        neighbours are material, one-sided where one is, zero where none is."""
        f = np.moveaxis(f, axis, -1)
        active = np.moveaxis(active, axis, -1)
        if periodic:
            fl, fr = np.roll(f, 1, axis=-1), np.roll(f, -1, axis=-1)
            al, ar = np.roll(active, 1, axis=-1), np.roll(active, -1, axis=-1)
        else:
            fl = np.concatenate([f[:, :1], f[:, :-1]], axis=-1)
            fr = np.concatenate([f[:, 1:], f[:, -1:]], axis=-1)
            al = np.concatenate([np.zeros_like(active[:, :1]), active[:, :-1]], axis=-1)
            ar = np.concatenate([active[:, 1:], np.zeros_like(active[:, :1])], axis=-1)
        d = np.zeros_like(f)
        both, left, right = al & ar, al & ~ar, ar & ~al
        d[both] = ((fr - fl) / (2 * h))[both]
        d[left] = ((f - fl) / h)[left]
        d[right] = ((fr - f) / h)[right]
        return np.moveaxis(d, -1, axis)


class Projector:
    """Make face fluxes exactly (discretely) divergence-free, or match a target divergence.

    Parameters
    ----------
    grid : Grid
    active : (ny, nx) bool
        Material cells.
    ox, oy : bool arrays
        Open faces (see :meth:`Grid.open_faces`).

    Notes
    -----
    The weights ``w = A / h`` make the correction a discrete gradient of ``phi`` times the face
    area. The graph Laplacian is singular with one constant mode per connected component of the
    material; pinning one cell per component removes it. The sum of ``div F`` over a component is
    zero to round-off for fluxes that vanish on closed faces, so the pinned equation holds too.
    """

    def __init__(self, grid: Grid, active: np.ndarray, ox: np.ndarray, oy: np.ndarray):
        self.grid, self.ox, self.oy = grid, ox, oy
        ny, nx = grid.shape
        self.index = np.full((ny, nx), -1, np.int64)
        self.index[active] = np.arange(int(active.sum()))
        n = int(active.sum())
        self.n = n
        self.wx = np.where(ox, grid.Ax / grid.dx, 0.0)
        self.wy = np.where(oy, grid.Ay / grid.dy, 0.0)
        # x-faces: left cell column jf - 1 (column nx - 1 for the periodic face 0), right column jf
        ia, ja = np.nonzero(ox[:, 1:-1])
        pa = [self.index[ia, ja]]
        pb = [self.index[ia, ja + 1]]
        pw = [self.wx[ia, ja + 1]]
        if grid.periodic_x:
            ip = np.nonzero(ox[:, 0])[0]
            pa.append(self.index[ip, nx - 1])
            pb.append(self.index[ip, 0])
            pw.append(self.wx[ip, 0])
        ii, jc = np.nonzero(oy[1:-1, :])
        pa.append(self.index[ii, jc])
        pb.append(self.index[ii + 1, jc])
        pw.append(self.wy[ii + 1, jc])
        a, b, w = np.concatenate(pa), np.concatenate(pb), np.concatenate(pw)
        rows = np.concatenate([a, b, a, b])
        cols = np.concatenate([a, b, b, a])
        vals = np.concatenate([w, w, -w, -w])
        L = sp.coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()
        ncomp, labels = csgraph.connected_components(L, directed=False)
        self.ncomp, self.labels = ncomp, labels
        first = np.unique(labels, return_index=True)[1]
        keep = np.ones(n, bool)
        keep[first] = False
        self.keep = keep
        self.L = L
        Lr = L[keep][:, keep].tocsc()
        self.Lr = Lr
        # SuperLU for the r-weighted axisymmetric system: ill-conditioned (weights ~ r, zero
        # on the axis), where PARDISO's solution, of the same residual, leaves more divergence
        # per cell volume by the axis: the closed-vessel verification's max |c - 0.5| on 48 x 48
        # (muscl-vanleer) 8e-12 to 3e-11 with PARDISO's orderings and pivotings, 1.4e-13 with
        # SuperLU; planar, PARDISO's 2.9e-15 against 3.8e-15 [measured]
        method = "superlu" if grid.geometry == "axisymmetric" else "pardiso"
        self.lu = factorize_spd(Lr, method) if Lr.shape[0] > 0 else None

    def project(self, Fx, Fy, target=None):
        """Return corrected ``(Fx, Fy)`` whose divergence equals ``target`` (default 0).

        ``target`` (ny, nx) is shifted per connected component to zero sum (a closed component
        cannot change its volume); the shift is not reported here.
        """
        grid = self.grid
        div = grid.divergence(Fx, Fy)
        act = self.index >= 0
        rhs = -div[act]
        if target is not None:
            t = np.asarray(target, float)[act]
            sums = np.bincount(self.labels, weights=t, minlength=self.ncomp)
            counts = np.bincount(self.labels, minlength=self.ncomp)
            rhs = rhs + t - (sums / counts)[self.labels]
        phi_c = np.zeros(self.n)
        if self.lu is not None:
            b = rhs[self.keep]
            x = self.lu.solve(b)
            for _ in range(3):  # iterative refinement: the r-weighted system is ill-conditioned
                x += self.lu.solve(b - self.Lr @ x)
            phi_c[self.keep] = x
        phi = np.zeros(grid.shape)
        phi[act] = phi_c
        Fx = Fx.copy()
        Fy = Fy.copy()
        nx = grid.nx
        if grid.periodic_x:
            dphi = phi - np.roll(phi, 1, axis=1)  # phi_j - phi_{j-1}, column 0 wraps
            Fx[:, :nx] -= self.wx[:, :nx] * dphi
            Fx[:, nx] = Fx[:, 0]
        else:
            Fx[:, 1:-1] -= self.wx[:, 1:-1] * (phi[:, 1:] - phi[:, :-1])
        Fy[1:-1, :] -= self.wy[1:-1, :] * (phi[1:, :] - phi[:-1, :])
        Fx = np.where(self.ox, Fx, 0.0)
        Fy = np.where(self.oy, Fy, 0.0)
        return Fx, Fy
