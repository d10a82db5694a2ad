"""The paper's scheme: :class:`LaxWendroffScheme`, its stepper and its time-step bound."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from . import lw_kernels
from .lw_numpy import lw_step_numpy
from .problem import Problem


class LaxWendroffScheme:
    """The paper's scheme, eqs. (6)-(20) of Liu, Gonzalez & Wassgren, as published.

    Second-order Taylor (Lax-Wendroff) finite differences on the cell centres as nodes (the
    paper's index ``i`` runs along ``y``, ``j`` along ``x``, as in our ``(ny, nx)`` arrays), eq. (8)
    read with ``(v_y)_ij`` where the paper misprints ``(v_x)_ij``; constant ``D`` so the
    ``Delta D`` terms of eqs. (7)-(8) vanish; the percolation term as the paper's chain-rule
    expansion with the central differences (18)-(20). Interior nodes are material nodes whose
    eight neighbours are material; every other material node (boundary node) copies the value of
    the interior node one grid point inward (the neighbour best aligned with the inward
    direction, i.e. the sum of the offsets to material neighbours), which sets zero
    diffusive boundary fluxes; the segregation flux is zeroed on the boundary by setting
    ``|Delta_y v_x| = 0`` at boundary nodes before eq. (19); finally concentrations are
    clipped to [0, 1]. The scheme is not conservative and
    uses the raw cell-centre velocities (no projection). Planar geometry only: the paper notes
    that its boundary treatment excludes the axisymmetric axis.

    Time-step bound: the von Neumann amplification factor of eq. (6) with the largest
    ``|v_x|``, ``|v_y|`` of the material, ``D`` and the largest percolation speed
    ``S |Delta_y v_x|`` (added to ``|v_y|`` in the first-derivative term, the worst case) is
    evaluated on a 33 x 65 wave-number lattice; the largest ``dt`` with
    ``max |G| <= 1 + dt S max|Delta_y |Delta_y v_x||`` is found by bisection. With ``D = 0`` the
    central percolation term has no von Neumann-stable step; the bound then ignores it and adds
    the Courant condition ``S max|gamma| dt / dy <= 1/2`` (boundedness rests on the clipping).
    """

    uses_projection = False
    #: the paper's eqs. (6)-(20) percolate along gravity only
    directions = ("gravity",)

    def __init__(self, name, *, backend: str, alternative: str, description: str = "",
                 percolation_form: str = "chain"):
        self.name, self.backend, self.description = name, backend, description
        #: the scheme that the errors of :meth:`prepare` suggest for what this one refuses
        self.alternative = alternative
        self.kernel = lw_kernels.lw_step if backend == "numba" else lw_step_numpy
        if percolation_form not in ("chain", "flux") or (
                percolation_form == "flux" and backend != "numba"):
            raise ParameterError(
                f"percolation_form must be 'chain' (eqs. 18-20) or 'flux' (numba backend), "
                f"got {percolation_form!r}"
            )
        #: ``"chain"``: eqs. (18)-(20) as published; ``"flux"``: the labelled variant reading of
        #: "zero segregation flux on the boundary" as a central difference of the flux
        #: ``|Delta_y v_x| c (1 - c)``, zero at boundary nodes (see lw_kernels.lw_step_counted)
        self.percolation_form = percolation_form

    def __repr__(self):
        return f"<ADS scheme {self.name!r}: {self.description}>"

    def prepare(self, problem: Problem):
        if problem.grid.geometry != "planar":
            raise ParameterError(
                f"scheme {self.name!r} supports planar geometry only (paper Sec. 3.2: its "
                "boundary-node treatment excludes the axisymmetric axis); use "
                f"--scheme {self.alternative}"
            )
        if problem.Dc is not None:
            raise ParameterError(
                f"scheme {self.name!r} needs a constant diffusivity (paper eqs. 9-10 drop the "
                "Delta D terms), got a D field; use a scalar diffusivity or "
                f"--scheme {self.alternative}"
            )
        if problem.outlet is not None:
            raise ParameterError(
                f"scheme {self.name!r} has no outlet (the paper: material cannot exit the domain "
                f"by advection); use --scheme {self.alternative}"
            )
        return LWStepper(self, problem)


def lw_stable_dt(ux: float, uy: float, D: float, w: float, a1: float, dx: float, dy: float,
                 S: float) -> tuple[float, str]:
    """Largest stable ``dt`` (s) of eq. (6) by the von Neumann bound (see LaxWendroffScheme).

    ``ux``, ``uy``: largest speeds (m/s); ``D`` (m^2/s); ``w``: largest percolation speed
    ``S |gamma|`` (m/s); ``a1``: largest ``|Delta_y |Delta_y v_x||`` (1/(m s)).
    """
    tx = np.linspace(0.0, np.pi, 33)[None, :]
    ty = np.linspace(-np.pi, np.pi, 65)[:, None]
    sx, cx, sy, cy = np.sin(tx), np.cos(tx), np.sin(ty), np.cos(ty)
    perc = w if D > 0 else 0.0

    def growth(dt):
        nx_, ny_ = ux * dt / dx, uy * dt / dy
        mx, my = D * dt / dx**2, D * dt / dy**2
        sig = perc * dt / dy
        G = (1.0 - (nx_**2 + 2 * mx) * (1 - cx) - (ny_**2 + 2 * my) * (1 - cy)
             - nx_ * ny_ * sx * sy - 1j * (nx_ * sx + (ny_ + sig) * sy))
        return float(np.max(np.abs(G)))

    def ok(dt):
        return growth(dt) <= 1.0 + dt * S * a1 + 1e-12

    scales = [s for s in (dx / ux if ux > 0 else 0, dy / uy if uy > 0 else 0,
                          dx**2 / D if D > 0 else 0, dy / w if w > 0 else 0) if s > 0]
    hi = 4.0 * max(scales) if scales else 1.0
    if ok(hi):
        dt, bound = hi, "none (no transport)"
    else:
        lo = 0.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
        dt, bound = lo, "von Neumann |G| of eq. (6)"
        if dt <= 0.0:
            raise ParameterError(
                "liu-lax-wendroff: no time step satisfies the von Neumann bound for these "
                f"parameters (D={D!r} m2/s, percolation speed {w!r} m/s)"
            )
    if D == 0 and w > 0 and 0.5 * dy / w < dt:
        dt, bound = 0.5 * dy / w, "percolation Courant number S|gamma| dt/dy <= 1/2 (D = 0)"
    return dt, bound


class LWStepper:
    """Stepper of a :class:`LaxWendroffScheme` (paper eqs. 6-20)."""

    def __init__(self, scheme, p: Problem):
        self.scheme, self.p = scheme, p
        g = p.grid
        act = p.active
        ny, nx = g.shape
        self.interior, (self.bi, self.bj, self.si, self.sj) = _lw_nodes(act, g.periodic_x)
        self.B1 = np.empty((p.nt, ny, nx))
        self.A1 = np.empty((p.nt, ny, nx))
        for k in range(p.nt):
            if p.shear == "dvx_dy":
                v = np.pad(p.vx[k], ((1, 1), (0, 0)))
                B = np.abs(v[2:, :] - v[:-2, :]) / (2 * g.dy)  # eq. (18)
            else:
                B = 0.5 * (p.gy[k][1:, :] + p.gy[k][:-1, :])
            # zero segregation flux on the boundary (paper Sec. 3.2): |gamma| vanishes at
            # boundary nodes, so eq. (19) sees the percolation flux drop to zero there
            B = np.where(self.interior, B, 0.0)
            self.B1[k] = B
            Bp = np.pad(B, ((1, 1), (0, 0)))
            self.A1[k] = (Bp[2:, :] - Bp[:-2, :]) / (2 * g.dy)  # eq. (19)
        dts, bound = [], ""
        for k in range(p.nt):
            ux = float(np.max(np.abs(p.vx[k][act]), initial=0.0))
            uy = float(np.max(np.abs(p.vy[k][act]), initial=0.0))
            w = p.S * float(np.max(self.B1[k][act], initial=0.0))
            a1 = float(np.max(np.abs(self.A1[k][act]), initial=0.0))
            dt, bound = lw_stable_dt(ux, uy, p.D, w, a1, g.dx, g.dy, p.S)
            dts.append(dt)
        self.dt_limit = min(dts)
        self.bound = bound
        self.out = np.empty(g.shape)
        #: clipping diagnostics (numba backend): nodes put below 0 / above 1 by eq. (6), summed
        #: over steps, and the number of steps that needed any clipping
        self.clipped_low = self.clipped_high = self.clipped_steps = 0
        self.flux_form = getattr(scheme, "percolation_form", "chain") == "flux"
        self._coef = None  # (dt, coefficients of the kernel after c and interior)

    def step(self, c: np.ndarray, t: float, dt: float) -> float:
        p, g = self.p, self.p.grid
        if p.transient or self._coef is None or self._coef[0] != dt:
            vx, vy = p.at(p.vx, t), p.at(p.vy, t)
            A1, B1 = p.at(self.A1, t), p.at(self.B1, t)
            # a steady field's coefficients at one dt are the same every step: kept
            self._coef = (dt, (vx * (dt / g.dx), vy * (dt / g.dy), p.D * dt / g.dx**2,
                               p.D * dt / g.dy**2, A1, B1, p.S * dt, g.dy, g.periodic_x,
                               self.bi, self.bj, self.si, self.sj, p.active, self.out))
        args = (c, self.interior) + self._coef[1]
        if self.scheme.kernel is lw_kernels.lw_step:
            change, low, high = lw_kernels.lw_step_counted(*args, self.flux_form)
            self.clipped_low += low
            self.clipped_high += high
            self.clipped_steps += (low + high) > 0
        else:
            change = self.scheme.kernel(*args)
        c[...] = self.out
        return change / dt if np.isfinite(change) else float("nan")

    def clip_attrs(self) -> dict:
        """Clipping counts (numba backend; the NumPy form does not count), for the output
        attributes."""
        if self.scheme.kernel is not lw_kernels.lw_step:
            return {}
        return {"clipped_nodes_below_0": int(self.clipped_low),
                "clipped_nodes_above_1": int(self.clipped_high),
                "clipped_steps": int(self.clipped_steps)}


_OFFSETS = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)]


def _lw_nodes(act: np.ndarray, periodic: bool):
    """Interior mask and boundary-copy map (boundary i, j -> source i, j) of the paper's scheme."""
    ny, nx = act.shape
    pad = np.pad(act, ((1, 1), (0, 0)), constant_values=False)
    if periodic:
        pad = np.concatenate([pad[:, -1:], pad, pad[:, :1]], axis=1)
    else:
        pad = np.pad(pad, ((0, 0), (1, 1)), constant_values=False)
    nb = {o: pad[1 + o[0]: 1 + o[0] + ny, 1 + o[1]: 1 + o[1] + nx] for o in _OFFSETS}
    interior = act.copy()
    for o in _OFFSETS:
        interior &= nb[o]
    bi, bj, si, sj = [], [], [], []
    for i, j in zip(*np.nonzero(act & ~interior), strict=True):
        ni = sum(o[0] for o in _OFFSETS if nb[o][i, j])
        nj = sum(o[1] for o in _OFFSETS if nb[o][i, j])
        best, score = None, -np.inf
        for o in _OFFSETS:
            ti, tj = i + o[0], j + o[1]
            if periodic:
                tj %= nx
            if not (0 <= ti < ny and 0 <= tj < nx) or not interior[ti, tj]:
                continue
            s = (o[0] * ni + o[1] * nj) / np.hypot(*o)
            if s > score:
                best, score = (ti, tj), s
        if best is not None:
            bi.append(i)
            bj.append(j)
            si.append(best[0])
            sj.append(best[1])
    arr = [np.asarray(v, np.int64) for v in (bi, bj, si, sj)]
    return interior, arr
