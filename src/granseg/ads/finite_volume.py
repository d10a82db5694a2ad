"""The finite-volume schemes: :class:`FiniteVolumeScheme` and its steppers.

:class:`FVStepper` steps a fixed material volume (steady or transient flow with material that
does not move) with the fused compiled kernel :func:`granseg.ads.fv_kernels.fv_step_fused`;
:class:`FVVariableStepper` steps the material and fines volumes of a transient field whose
material moves (a discharging hopper), with the cut-cell corrections of
:mod:`granseg.ads.cut_cell`.
"""

from __future__ import annotations

import numba
import numpy as np

from . import fv_kernels, moving_kernels
from .cut_cell import HostCache, merge_thin, redistribute
from .grid import Grid
from .problem import Problem

#: Most bytes of the rings of :func:`fv_kernels.fv_step_fused` (all stages together).
RING_BYTES = 1 << 21


def ring_rows(nx: int, ny: int, stages: int) -> int:
    """Rows of the rings that carry a stage's rows to the next in
    :func:`fv_kernels.fv_step_fused` (rows of ``nx`` cells, a grid of ``ny`` rows): a power of
    two, twice the rows a stage steps per call; the next stage reads the last ``block + 2``.

    As many as a whole sweep needs (one call per stage and step) while the rings of the
    ``stages - 1`` intermediate stages fit in :data:`RING_BYTES`, and at least 16. A call passes
    some 30 arrays, each counted in and out atomically: with 16-64 rows per call instead, the
    step took 6-12 % longer on the 96^2 and 192^2 lens drums; on 500^2 the ring size made no
    difference beyond the noise [measured, one core, same process].
    """
    need = 2 * (int(ny) + 2 * int(stages) + 2)
    fit = RING_BYTES // (8 * max(int(nx), 1) * max(int(stages) - 1, 1))
    rows = min(1 << (need - 1).bit_length(), 1 << max(fit.bit_length() - 1, 0))
    return max(16, rows)


class FiniteVolumeScheme:
    """Conservative finite-volume scheme on projected, exactly divergence-free face fluxes.

    Advection: upwind face values (``order=1``) or MUSCL face reconstruction with a slope limiter
    (``order=2``; van Leer 1979, J. Comput. Phys. 32, 101; minmod / MC as in LeVeque, *Finite
    Volume Methods for Hyperbolic Problems*, 2002, ch. 6). Percolation: the two-point flux
    ``W c_above (1 - c_below)`` with ``W = S |gamma|_face A >= 0`` (a monotone flux for
    ``f(c) = S |gamma| c (1 - c)``, cf. Gray & Thornton 2005), using limited reconstructions of
    ``c_above`` and ``c_below`` at the face when ``order=2``. Diffusion: central two-point flux
    ``D A (c_R - c_L) / h``. Time: forward Euler (``stages=1``) or the optimal s-stage
    second-order strong-stability-preserving Runge-Kutta method SSPRK(s,2) (Spiteri & Ruuth
    2002, SIAM J. Numer. Anal. 40, 469; s = 2 is the Heun form of Shu & Osher 1988, J. Comput.
    Phys. 77, 439), whose SSP coefficient s - 1 allows ``s - 1`` times the forward-Euler step
    for ``s`` right-hand sides. Transient fields with moving material use SSPRK(2,2).

    Stability and boundedness bound (per forward-Euler stage; SSPRK(s,2) steps are convex
    combinations of such stages): with limited face
    values the update is a positive combination of neighbour differences, so
    ``c`` stays in [0, 1] without clipping if, in every material cell,
    ``dt <= m / (a sum|F| + sum K + b max(W_top, W_bottom))`` with ``a = 1, b = 2`` (MUSCL) or
    ``a = 1/2, b = 1`` (upwind), times the SSP coefficient ``s - 1`` of SSPRK(s,2);
    ``m`` is the cell volume, ``F`` the face volume fluxes, ``K``
    the diffusive conductances ``D A / h``, ``W`` the percolation conductances. With a
    diffusivity field, ``K`` of each face is ``D_face A / h`` with ``D_face`` the harmonic mean
    of its two cells (:meth:`granseg.ads.grid.Grid.face_conductances`), so the bound uses the
    local ``D``.
    With the ``shear_normal`` direction the x-faces carry a signed percolation conductance
    ``Wx`` too (fines from the donor, ``W c_donor (1 - c_receiver)``), and the bound adds
    ``b (|Wx_left| + |Wx_right|)`` (a cell may give to both x-neighbours) to the W term.
    """

    uses_projection = True
    #: percolation directions the scheme supports (:data:`granseg.ads.grid.DIRECTIONS`): the
    #: ``shear_normal`` x-face percolation is the y-face flux transposed (same face values)
    directions = ("gravity", "shear_normal")

    def __init__(self, name, *, order: int, stages: int, limiter: str = "vanleer",
                 description: str = ""):
        self.name, self.order, self.stages = name, order, stages
        self.limiter = limiter
        self.lim = fv_kernels.LIMITERS[limiter]
        self.description = description

    def __repr__(self):
        return f"<ADS scheme {self.name!r}: {self.description}>"

    def prepare(self, problem: Problem):
        if problem.transient:
            return FVVariableStepper(self, problem)
        return FVStepper(self, problem)


def _cell_sum(grid: Grid, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
    """Sum over the four faces of each cell of face quantities ``fx``, ``fy`` (>= 0)."""
    return fx[:, :-1] + fx[:, 1:] + fy[:-1, :] + fy[1:, :]


class FVStepper:
    """Stepper of a :class:`FiniteVolumeScheme`."""

    #: bounded without clipping: :func:`~granseg.ads.stepping.march` checks [0, 1] after every step
    check_bounds = True

    def __init__(self, scheme, p: Problem):
        self.scheme, self.p = scheme, p
        g = p.grid
        ox, oy = g.open_faces(p.active)
        #: face conductances per flow sample when a time-varying D field is given, else None
        self.Kx_t = self.Ky_t = None
        if p.Dc is None:
            self.Kx = np.where(ox, p.D * g.Ax / g.dx, 0.0)
            self.Ky = np.where(oy, p.D * g.Ay / g.dy, 0.0)
        else:
            kx, ky = zip(*(g.face_conductances(d, ox, oy) for d in p.Dc), strict=True)
            if len(kx) == 1:
                self.Kx, self.Ky = kx[0], ky[0]
            else:
                # Kx, Ky: the largest conductance of each face over the samples, which bounds
                # the linear interpolation in time (used by the stability bound)
                self.Kx_t, self.Ky_t = np.array(kx), np.array(ky)
                self.Kx, self.Ky = self.Kx_t.max(axis=0), self.Ky_t.max(axis=0)
        self.Wy = p.S * p.gy * g.Ay[None]
        #: signed x-face percolation conductances (shear_normal direction) or None
        self.Wx = None if p.gx is None else p.S * p.gx * g.Ax[None]
        self.no_wx = np.zeros((0, 0))
        self.act = p.active.astype(np.uint8)
        self.invm = np.where(p.active, 1.0 / g.V, 0.0)
        self.zero_sink = np.zeros(g.shape)
        self.no_sink = np.zeros((0, 0))
        self._fused_setup(ox, oy)
        a, b = (1.0, 2.0) if scheme.order == 2 else (0.5, 1.0)
        dts = []
        if p.parts is not None:  # transient: the fluxes of every interval, at both ends
            samples = [(fa[0] + g_[0], fa[1] + g_[1]) for fa, _, g_, _ in p.parts.values()]
            samples += [(fb[0] + g_[0], fb[1] + g_[1]) for _, fb, g_, _ in p.parts.values()]
        else:
            samples = list(zip(p.Fx, p.Fy, strict=True))
        wx_all = None if self.Wx is None else np.abs(self.Wx).max(axis=0)
        for k, (fx_k, fy_k) in enumerate(samples):
            kw = min(k, p.nt - 1) if p.parts is None else 0
            absF = _cell_sum(g, np.abs(fx_k), np.abs(fy_k))
            K = _cell_sum(g, self.Kx, self.Ky)
            Wk = self.Wy[kw] if p.parts is None else self.Wy.max(axis=0)
            W = np.maximum(Wk[:-1, :], Wk[1:, :])
            if self.Wx is not None:
                # a cell can be the donor of both x-faces: their sum
                wx_k = np.abs(self.Wx[kw]) if p.parts is None else wx_all
                W = W + wx_k[:, :-1] + wx_k[:, 1:]
            rate = a * absF + K + b * W
            with np.errstate(divide="ignore"):
                lim = np.where(p.active & (rate > 0), g.V / np.where(rate > 0, rate, 1.0), np.inf)
            dts.append(float(lim.min()))
        # SSPRK(s,2) has SSP coefficient s - 1 (forward Euler and the transient stepper: 1)
        ssp = scheme.stages - 1 if scheme.stages >= 2 and p.parts is None else 1
        self.dt_limit = ssp * min(dts)
        self.bound = (
            f"{'MUSCL' if scheme.order == 2 else 'upwind'} boundedness bound "
            f"dt <= {ssp} V / ({a:g} sum|F| + sum D A/h + {b:g} max S|gamma| A)"
        )

    def _fused_setup(self, ox: np.ndarray, oy: np.ndarray) -> None:
        """Compact data and work buffers of :func:`fv_kernels.fv_step_fused`, allocated once."""
        p, g = self.p, self.p.grid
        ny, nx = g.shape
        self.ox8, self.oy8 = ox.astype(np.uint8), oy.astype(np.uint8)
        # the cell volume and the face areas vary with the column only (both geometries), so
        # one row of 1/V and of D A / h serves every row (the kernel applies the open masks)
        self.invv = np.ascontiguousarray(1.0 / g.V[0])
        if p.Dc is None:
            self.kx = np.ascontiguousarray((p.D * g.Ax / g.dx)[:1])
            self.ky = np.ascontiguousarray((p.D * g.Ay / g.dy)[:1])
        else:
            self.kx, self.ky = self.Kx, self.Ky
        s = self.scheme.stages
        self.rings = np.zeros((max(s - 1, 1), ring_rows(nx, ny, s), nx))
        self.sx = np.zeros(nx)
        self.sy = np.zeros((s, 2, nx))
        self.fb = np.zeros(nx + 1)
        self.dqx = np.zeros((s, 2, nx))
        self.fyrow = np.zeros((s, 2, nx))
        self.frow = np.zeros((4, nx + 1))
        #: ``(min, max)`` of the material concentrations after the last step
        self.last_bounds = None
        self._args = (None, None)  # the kernel's arguments after c (see step)
        self.out = np.zeros(3)  # rate and bounds of the last step of fv_step_fused
        self.set_tiles(numba.get_num_threads())

    def set_tiles(self, n: int, rows_per_stage: int = 8) -> int:
        """Step in up to ``n`` row tiles, in parallel on numba's threads
        (:func:`fv_kernels.fv_step_tiled`; the same bits as one sweep), each with about as many
        material cells and at least ``rows_per_stage`` rows per stage (a tile recomputes two
        rows per stage beyond each of its edges); forward Euler and transient fields with
        moving material take one sweep. Returns the number of tiles used."""
        p, s = self.p, self.scheme.stages
        ny, nx = p.grid.shape
        n = max(1, min(int(n), ny // (rows_per_stage * s)))
        if s < 2 or p.parts is not None:
            n = 1
        self.tiles = n
        if n > 1:
            cum = np.cumsum(p.active.sum(axis=1))
            cuts = np.searchsorted(cum, cum[-1] * np.arange(1, n) / n)
            self.bounds = np.unique(np.concatenate([[0], cuts, [ny]])).astype(np.int64)
            self.tiles = t = self.bounds.size - 1
            self.tile_bufs = tuple(np.zeros((t,) + a.shape) for a in (
                self.rings, self.sx, self.sy, self.fb, self.dqx, self.fyrow, self.frow))
            self.c0 = np.zeros((ny, nx))
            self.res = np.zeros((t, 3))
        #: :meth:`steps` takes several steps in one call (a steady field in one sweep: the
        #: kernel's arguments are the same every step at one dt)
        self.multistep = not p.transient and self.tiles == 1
        return self.tiles

    def conductances(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Diffusive face conductances ``(Kx, Ky)`` at time ``t`` (linear between samples)."""
        if self.Kx_t is None:
            return self.Kx, self.Ky
        return self.p.at(self.Kx_t, t), self.p.at(self.Ky_t, t)

    def _kernel_args(self, t: float, dt: float) -> tuple:
        p = self.p
        args = self._args if not p.transient and self._args[-2] == dt else None
        if args is None:
            tm = t + 0.5 * dt  # coefficients frozen at the midpoint keep SSPRK(s,2) 2nd order
            # the bracketing samples and the weight go to the kernel, which interpolates rows
            k0, k1, a = p.weights(tm)
            wx0, wx1 = ((self.no_wx, self.no_wx) if self.Wx is None
                        else (self.Wx[k0], self.Wx[k1]))
            # a steady field's arguments at one dt are the same every step: kept
            self._args = args = (
                self.act, self.ox8, self.oy8, p.Fx[k0], p.Fx[k1], p.Fy[k0], p.Fy[k1],
                self.Wy[k0], self.Wy[k1], wx0, wx1, a, self.kx, self.ky, self.invv,
                p.grid.periodic_x, self.scheme.order, self.scheme.lim, dt, self.scheme.stages)
        return args

    def step(self, c: np.ndarray, t: float, dt: float) -> float:
        if self.tiles == 1:
            return self._fused(c, t, dt, 1, -1.0, np.inf)[1]
        rings, sx, sy, fb, dqx, fyrow, frow = self.tile_bufs
        rate, lo, hi = fv_kernels.fv_step_tiled(c, self.c0, self.bounds, rings,
                                                *self._kernel_args(t, dt), sx, sy, fb, dqx,
                                                fyrow, frow, self.res)
        self.last_bounds = (lo, hi)
        return rate

    def steps(self, c: np.ndarray, t: float, dt: float, n: int, tol: float = -1.0,
              btol: float = np.inf) -> tuple[int, float]:
        """Up to ``n`` steps of ``dt`` from ``t``, in one kernel call if :attr:`multistep`
        (else one :meth:`step`), the same bits as ``n`` calls of :meth:`step`; stops after a
        step whose rate ``max |dc/dt|`` is not finite or ``<= tol``, or whose bounds leave
        ``[-btol, 1 + btol]``. Returns the steps taken and the rate of the last one (its bounds
        in ``last_bounds``)."""
        if not self.multistep:
            return 1, self.step(c, t, dt)
        return self._fused(c, t, dt, n, tol, btol)

    def _fused(self, c, t, dt, n, tol, btol) -> tuple[int, float]:
        k = fv_kernels.fv_step_fused(c, n, tol, btol, self.out, self.rings,
                                     *self._kernel_args(t, dt), self.sx, self.sy, self.fb,
                                     self.dqx, self.fyrow, self.frow)
        rate, lo, hi = self.out.tolist()
        self.last_bounds = (lo, hi)
        return k, rate


class FVVariableStepper(FVStepper):
    """Finite-volume stepper for transient fields: material volume ``m`` and fines volume ``q``.

    ``dm/dt = -div F - s`` and ``dq/dt = -div(F c_face) + exchange - s c`` with the fluxes of
    :func:`granseg.ads.problem._volume_change`; ``c = q / m``. Diffusive and percolation
    conductances are scaled by the smaller fill ``m / V`` of the two cells of a face. Species in
    the vessel plus discharged stay equal to the initial amounts to round-off. ``discharged_m``,
    ``discharged_q`` accumulate the volumes that left through outlet cells.
    """

    check_bounds = False  # c = q / m in nearly empty cells is not covered by the bound

    def __init__(self, scheme, p: Problem):
        super().__init__(scheme, p)
        g = p.grid
        ny, nx = g.shape
        self.m = np.where(p.active, p.m0, 0.0)
        self.q = None
        self.mfloor = 1e-12 * g.V
        self.work = [np.empty(g.shape) for _ in range(5)]
        # buffers of :meth:`step`, allocated once: face fluxes at both ends of a step, the
        # fill-scaled exchange conductances, the fill and the cells holding material
        self.Fx01 = np.empty((2, ny, nx + 1))
        self.Fy01 = np.empty((2, ny + 1, nx))
        self.Kxf = np.empty((ny, nx + 1))
        self.Kyf = np.empty((ny + 1, nx))
        self.Wy01 = np.empty((2, ny + 1, nx))
        self.fill = np.empty(g.shape)
        self.act_now = np.empty(g.shape, np.uint8)
        self.V = np.ascontiguousarray(g.V)
        self.lo, self.hi = material_spans(p, self.m)  # the cells the step can change
        self.hosts = HostCache()
        self.discharged_m = 0.0
        self.discharged_q = 0.0
        #: fines volume moved by :func:`redistribute` (sum of |excess|, m^3 or m^2)
        self.redistributed = 0.0
        #: fines volume moved by :func:`merge_thin` (sum of |change|, m^3 or m^2)
        self.merged = 0.0

    def fluxes(self, t: float, k: int):
        p = self.p
        (ax, ay), (bx, by), (gx, gy), sink = p.parts[k]
        ts = p.times
        a = 0.0 if not 0 <= k < ts.size - 1 else (t - ts[k]) / (ts[k + 1] - ts[k])
        return (1 - a) * ax + a * bx + gx, (1 - a) * ay + a * by + gy, sink

    def _start(self, c: np.ndarray) -> None:
        if self.q is None:
            self.q = c * self.m
            self.work[0][...] = c  # concentrations kept by cells that empty

    def _weight(self, t: float, k: int) -> float:
        """Weight of the end sample of interval ``k`` at time ``t`` (0 outside the samples)."""
        ts = self.p.times
        return 0.0 if not 0 <= k < ts.size - 1 else (t - ts[k]) / (ts[k + 1] - ts[k])

    def step(self, c: np.ndarray, t: float, dt: float) -> float:
        """:meth:`step_reference` with compiled, allocation-free face data and concentration
        update and the nearest half-full cells reused while they do not change (the same
        result to the last bit, tested)."""
        p, g = self.p, self.p.grid
        self._start(c)
        k = p.interval(t + 0.5 * dt)  # steps never straddle sample times (see solve)
        (ax, ay), (bx, by), (gx, gy), sink = p.parts[k]
        Fx, Fy = self.Fx01, self.Fy01
        a0, a1 = self._weight(t, k), self._weight(t + dt, k)
        moving_kernels.interpolate_faces(ax, bx, gx, a0, a1, Fx[0], Fx[1])
        moving_kernels.interpolate_faces(ay, by, gy, a0, a1, Fy[0], Fy[1])
        Kx, Ky = self.conductances(t + 0.5 * dt)  # a D field's conductances at the midpoint
        k0, k1, w0 = p.weights(t)
        l0, l1, w1 = p.weights(t + dt)
        moving_kernels.variable_exchange(
            self.m, self.act, self.V, self.mfloor, Kx, Ky, self.Wy, k0, k1, w0, l0, l1, w1,
            g.periodic_x, self.fill, self.Kxf, self.Kyf, self.Wy01[0], self.Wy01[1],
            self.act_now)
        cw, dq, q1, m1, c1 = self.work
        wx0, wx1 = self._x_percolation(self.fill, t, dt)
        fv_kernels.fv_step_variable(
            self.q, self.m, self.act_now, Fx[0], Fy[0], Fx[1], Fy[1], sink, sink, self.Kxf,
            self.Kyf, self.Wy01[0], self.Wy01[1], wx0, wx1, g.periodic_x, self.scheme.order,
            self.scheme.lim, dt, cw, dq, q1, m1, c1, self.mfloor, self.lo, self.hi,
        )
        om, oq = moving_kernels.discharged(sink, cw, sink, c1, dt, self.lo, self.hi)
        self.discharged_m += om
        self.discharged_q += oq
        self.merged += merge_thin(self.q, self.m, p.active, self.mfloor, g.V,
                                  hosts=self.hosts)
        # merging moved fines only: its half-full mask is the one of these m
        self.redistributed += redistribute(self.q, self.m, p.active, self.mfloor, g.V,
                                           hosts=self.hosts, half=self.hosts.work[0])
        return moving_kernels.variable_concentration(self.q, self.m, self.mfloor, self.act, c, dt)

    def _x_percolation(self, fill: np.ndarray, t: float, dt: float):
        """x-face percolation conductances at the start and the end of a step, scaled like
        ``Kx`` by the smaller fill of the two cells (empty arrays for the paper's direction)."""
        if self.Wx is None:
            return self.no_wx, self.no_wx
        fx = np.ones(self.Wx.shape[1:])
        fx[:, 1:-1] = np.minimum(fill[:, :-1], fill[:, 1:])
        if self.p.grid.periodic_x:
            fx[:, 0] = fx[:, -1] = np.minimum(fill[:, -1], fill[:, 0])
        return self.p.at(self.Wx, t) * fx, self.p.at(self.Wx, t + dt) * fx

    def step_reference(self, c: np.ndarray, t: float, dt: float) -> float:
        """The step in NumPy around :func:`fv_kernels.fv_step_variable` (new arrays every step,
        the nearest half-full cells searched anew): the plain form :meth:`step` agrees with
        bit for bit, kept for the tests and ``benchmarks/run.py --hopper``."""
        p, g = self.p, self.p.grid
        self._start(c)
        k = p.interval(t + 0.5 * dt)  # steps never straddle sample times (see solve)
        Fx0, Fy0, s0 = self.fluxes(t, k)
        Fx1, Fy1, s1 = self.fluxes(t + dt, k)
        fill = np.where(p.active, self.m / g.V, 0.0)
        fx = np.ones_like(self.Kx)
        fx[:, 1:-1] = np.minimum(fill[:, :-1], fill[:, 1:])
        if g.periodic_x:
            fx[:, 0] = fx[:, -1] = np.minimum(fill[:, -1], fill[:, 0])
        fy = np.ones_like(self.Ky)
        fy[1:-1, :] = np.minimum(fill[:-1, :], fill[1:, :])
        Wy0, Wy1 = p.at(self.Wy, t) * fy, p.at(self.Wy, t + dt) * fy
        old = c.copy()
        cw, dq, q1, m1, c1 = self.work
        # MUSCL stencils reach only cells holding material now: an emptied cell's kept
        # concentration must not shape its neighbours' face values
        act_now = (self.act.astype(bool) & (self.m > self.mfloor)).astype(np.uint8)
        Kx, Ky = self.conductances(t + 0.5 * dt)  # a D field's conductances at the midpoint
        wx0, wx1 = self._x_percolation(fill, t, dt)
        spans = moving_kernels.full_spans(*g.shape)
        fv_kernels.fv_step_variable(
            self.q, self.m, act_now, Fx0, Fy0, Fx1, Fy1, s0, s1, Kx * fx, Ky * fy,
            Wy0, Wy1, wx0, wx1, g.periodic_x, self.scheme.order, self.scheme.lim, dt, cw, dq,
            q1, m1, c1, self.mfloor, *spans,
        )
        om, oq = moving_kernels.discharged(s0, cw, s1, c1, dt, *spans)
        self.discharged_m += om
        self.discharged_q += oq
        self.merged += merge_thin(self.q, self.m, p.active, self.mfloor, g.V)
        self.redistributed += redistribute(self.q, self.m, p.active, self.mfloor, g.V)
        c[...] = np.where(self.m > self.mfloor, self.q / np.where(self.m > 0, self.m, 1.0), 0.0)
        d = np.abs(c - old)[p.active]
        return float(d.max(initial=0.0)) / dt if np.all(np.isfinite(d)) else float("nan")


def material_spans(p: Problem, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Row spans ``lo, hi`` of the cells a moving-material step can change: the material
    cells, the cells holding material at the start and every cell beside a face that carries
    flux (or has an outlet sink) in any interval of the flow. Outside the spans every cell keeps
    ``m = q = +0`` and every face stays closed (its conductances are scaled by the zero fill):
    stepping them would write back the same bits. A periodic grid, or a cell outside holding
    anything but ``+0``, takes the whole rows."""
    ny, nx = m.shape
    live = p.active.astype(bool) | (m != 0)
    for (ax, ay), (bx, by), (gx, gy), sink in p.parts.values():
        fx = (ax != 0) | (bx != 0) | (gx != 0)
        fy = (ay != 0) | (by != 0) | (gy != 0)
        live |= fx[:, :-1] | fx[:, 1:] | fy[:-1] | fy[1:] | (sink != 0)
    if p.grid.periodic_x or np.signbit(m[~live]).any():
        return moving_kernels.full_spans(ny, nx)
    lo, hi = np.zeros(ny, np.int64), np.zeros(ny, np.int64)
    for i in range(ny):
        j = np.flatnonzero(live[i])
        if j.size:
            lo[i], hi[i] = j[0], j[-1] + 1
    return lo, hi

