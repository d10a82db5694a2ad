"""The discrete problem, the per-scheme steppers and the time-marching generator.

:class:`Problem` gathers what every scheme needs: grid, material mask, projected face fluxes,
face shear rates and raw cell velocities at each flow sample time, ``D`` (a number, or a cell
field ``Dc`` per sample) and ``S``. Flow quantities, and the face conductances of a ``D`` field,
are linearly interpolated in time between samples and clamped outside the sampled range.
:func:`march` is a generator that advances a stepper and yields ``(t, steps, rate)``
after each step, landing exactly on requested stop times; callers decide what to record.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import StabilityError
from . import kernels
from .grid import Grid


@dataclass
class Problem:
    """Discrete ADS problem (SI units; arrays indexed ``[sample, y, x]``)."""

    grid: Grid
    active: np.ndarray
    times: np.ndarray
    Fx: np.ndarray
    Fy: np.ndarray
    gy: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    D: float
    S: float
    shear: str
    outlet: np.ndarray | None = None
    sink: np.ndarray | None = None
    m0: np.ndarray | None = None
    parts: dict | None = None
    #: cell diffusivity field ``(1 or nt, ny, nx)`` (m^2/s, 0 outside material) or None (``D``)
    Dc: np.ndarray | None = None

    @property
    def transient(self) -> bool:
        return self.times.size > 1

    def interval(self, t: float) -> int:
        """Sample interval holding ``t``: ``k`` for ``[t_k, t_k+1)``, -1 before, nt-1 after."""
        ts = self.times
        if t < ts[0]:
            return -1
        if t >= ts[-1]:
            return ts.size - 1
        return int(np.searchsorted(ts, t, side="right") - 1)

    @property
    def nt(self) -> int:
        return self.times.size

    def weights(self, t: float) -> tuple[int, int, float]:
        """Samples ``k0, k1`` and weight ``a`` of ``k1`` for time ``t`` (clamped)."""
        return time_weights(self.times, t)

    def at(self, arr: np.ndarray, t: float) -> np.ndarray:
        return at_time(arr, self.times, t)


def time_weights(ts: np.ndarray, t: float) -> tuple[int, int, float]:
    """Samples ``k0, k1`` of the sample times ``ts`` around ``t`` and the weight ``a`` of
    ``k1`` (linear in time, clamped to the first and last sample)."""
    if ts.size == 1 or t <= ts[0]:
        return 0, 0, 0.0
    if t >= ts[-1]:
        return ts.size - 1, ts.size - 1, 0.0
    k = int(np.searchsorted(ts, t, side="right") - 1)
    return k, k + 1, float((t - ts[k]) / (ts[k + 1] - ts[k]))


def at_time(arr: np.ndarray, ts: np.ndarray, t: float) -> np.ndarray:
    """``arr`` (samples along its first axis, at times ``ts``) linearly interpolated at ``t``."""
    k0, k1, a = time_weights(ts, t)
    if a == 0.0:
        return arr[k0]
    return (1.0 - a) * arr[k0] + a * arr[k1]


def _cell_sum(grid: Grid, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
    """Sum over the four faces of each cell of face quantities ``fx``, ``fy`` (>= 0)."""
    return fx[:, :-1] + fx[:, 1:] + fy[:-1, :] + fy[1:, :]


class FVStepper:
    """Stepper of a :class:`~granseg.ads.schemes.FiniteVolumeScheme`."""

    #: bounded without clipping: :func:`march` checks [0, 1] after every step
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
        for k, (fx_k, fy_k) in enumerate(samples):
            kw = min(k, p.nt - 1) if p.parts is None else 0
            absF = _cell_sum(g, np.abs(fx_k), np.abs(fy_k))
            K = _cell_sum(g, self.Kx, self.Ky)
            Wk = self.Wy[kw] if p.parts is None else self.Wy.max(axis=0)
            W = np.maximum(Wk[:-1, :], Wk[1:, :])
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
        """Compact data and work buffers of :func:`kernels.fv_step_fused`, allocated once."""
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
        self.rings = np.zeros((max(s - 1, 1), kernels.RING, nx))
        self.sx = np.zeros(nx)
        self.sy = np.zeros((s, 2, nx))
        self.fb = np.zeros(nx + 1)
        self.dqx = np.zeros((s, 2, nx))
        self.fyrow = np.zeros((s, 2, nx))
        self.frow = np.zeros((3, nx + 1))
        #: ``(min, max)`` of the material concentrations after the last step
        self.last_bounds = None

    def conductances(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Diffusive face conductances ``(Kx, Ky)`` at time ``t`` (linear between samples)."""
        if self.Kx_t is None:
            return self.Kx, self.Ky
        return self.p.at(self.Kx_t, t), self.p.at(self.Ky_t, t)

    def step(self, c: np.ndarray, t: float, dt: float) -> float:
        p = self.p
        tm = t + 0.5 * dt  # coefficients frozen at the midpoint keep SSPRK(s,2) second order
        # the bracketing samples and the weight go to the kernel, which interpolates row by row
        k0, k1, a = p.weights(tm)
        rate, lo, hi = kernels.fv_step_fused(
            c, self.rings, self.act, self.ox8, self.oy8, p.Fx[k0], p.Fx[k1], p.Fy[k0], p.Fy[k1],
            self.Wy[k0], self.Wy[k1], a, self.kx, self.ky, self.invv,
            p.grid.periodic_x, self.scheme.order, self.scheme.lim, dt, self.scheme.stages,
            self.sx, self.sy, self.fb, self.dqx, self.fyrow, self.frow,
        )
        self.last_bounds = (lo, hi)
        return rate


class FVVariableStepper(FVStepper):
    """Finite-volume stepper for transient fields: material volume ``m`` and fines volume ``q``.

    ``dm/dt = -div F - s`` and ``dq/dt = -div(F c_face) + exchange - s c`` with the fluxes of
    :func:`granseg.ads.solver._volume_change`; ``c = q / m``. Diffusive and percolation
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
        kernels.interpolate_faces(ax, bx, gx, a0, a1, Fx[0], Fx[1])
        kernels.interpolate_faces(ay, by, gy, a0, a1, Fy[0], Fy[1])
        Kx, Ky = self.conductances(t + 0.5 * dt)  # a D field's conductances at the midpoint
        k0, k1, w0 = p.weights(t)
        l0, l1, w1 = p.weights(t + dt)
        kernels.variable_exchange(
            self.m, self.act, self.V, self.mfloor, Kx, Ky, self.Wy, k0, k1, w0, l0, l1, w1,
            g.periodic_x, self.fill, self.Kxf, self.Kyf, self.Wy01[0], self.Wy01[1],
            self.act_now)
        cw, dq, q1, m1, c1 = self.work
        om, oq = kernels.fv_step_variable(
            self.q, self.m, self.act_now, Fx[0], Fy[0], Fx[1], Fy[1], sink, sink, self.Kxf,
            self.Kyf, self.Wy01[0], self.Wy01[1], g.periodic_x, self.scheme.order,
            self.scheme.lim, dt, cw, dq, q1, m1, c1, self.mfloor,
        )
        self.discharged_m += om
        self.discharged_q += oq
        self.merged += merge_thin(self.q, self.m, p.active, self.mfloor, g.V,
                                  hosts=self.hosts)
        self.redistributed += redistribute(self.q, self.m, p.active, self.mfloor, g.V,
                                           hosts=self.hosts)
        return kernels.variable_concentration(self.q, self.m, self.mfloor, self.act, c, dt)

    def step_reference(self, c: np.ndarray, t: float, dt: float) -> float:
        """The step in NumPy around :func:`kernels.fv_step_variable` (new arrays every step,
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
        om, oq = kernels.fv_step_variable(
            self.q, self.m, act_now, Fx0, Fy0, Fx1, Fy1, s0, s1, Kx * fx, Ky * fy,
            Wy0, Wy1, g.periodic_x, self.scheme.order, self.scheme.lim, dt, cw, dq, q1, m1,
            c1, self.mfloor,
        )
        self.discharged_m += om
        self.discharged_q += oq
        self.merged += merge_thin(self.q, self.m, p.active, self.mfloor, g.V)
        self.redistributed += redistribute(self.q, self.m, p.active, self.mfloor, g.V)
        c[...] = np.where(self.m > self.mfloor, self.q / np.where(self.m > 0, self.m, 1.0), 0.0)
        d = np.abs(c - old)[p.active]
        return float(d.max(initial=0.0)) / dt if np.all(np.isfinite(d)) else float("nan")


_NEIGHBOURS = ((0, 1), (0, -1), (1, 0), (-1, 0))


#: Fill ``m / V`` below which a cell is merged with its host cell (:func:`merge_thin`).
THIN_FILL = 0.1


class HostCache:
    """Nearest cell of a mask (``distance_transform_edt(~mask, return_indices=True)``), reused
    while the mask does not change: the half-full cells of an emptying vessel change only when
    a cell's fill crosses one half, far less often than every step."""

    def __init__(self):
        #: the mask of the indices ``idx`` and those indices
        self.key = self.idx = None
        #: work arrays of the compiled :func:`merge_thin`
        self.work = None

    def __call__(self, half: np.ndarray) -> np.ndarray:
        from scipy.ndimage import distance_transform_edt

        if self.key is None or self.key.shape != half.shape or not np.array_equal(half,
                                                                                 self.key):
            self.idx = distance_transform_edt(~half, return_indices=True)[1]
            self.key = half.copy()
        return self.idx


def _nearest(half: np.ndarray, hosts) -> np.ndarray:
    """Indices ``(2, ny, nx)`` of the nearest cell of ``half`` (``hosts``: a
    :class:`HostCache`, or None to search anew)."""
    if hosts is not None:
        return hosts(half)
    from scipy.ndimage import distance_transform_edt

    return distance_transform_edt(~half, return_indices=True)[1]


def merge_thin(q, m, active, mfloor, V, thin: float = THIN_FILL, hosts=None) -> float:
    """Merge thin cells with their host cell in place: one concentration per merged group.

    A thin cell (``mfloor < m < thin V``; the free surface of an emptying vessel) can pass far
    more volume in one step than it holds, so its explicit update amplifies any error by about
    ``dt sum|F_out| / m`` per step. As in cut-cell finite-volume methods, each thin cell is
    merged with its host, the nearest material cell at least half full (``m >= V / 2``): the
    group's fines and bulk volumes are pooled and every member gets the pooled concentration.
    Totals are exact (to round-off) and the pooled concentration is a convex combination of
    the members' when each member is in bounds. Returns the fines volume moved (sum |change|).
    ``hosts``: a :class:`HostCache` (None: search the hosts anew).
    """
    if hosts is not None:
        return _merge_thin_compiled(q, m, active, mfloor, V, thin, hosts)
    half = active & (m >= 0.5 * V)
    thin_c = active & (m > mfloor) & (m < thin * V)
    if not thin_c.any() or not half.any():
        return 0.0
    hi, hj = _nearest(half, hosts)
    ny, nx = q.shape
    host = hi * nx + hj
    member = thin_c | half
    ids = np.where(thin_c, host, np.arange(ny * nx).reshape(ny, nx))[member]
    qs = np.bincount(ids, weights=q[member], minlength=ny * nx)
    ms = np.bincount(ids, weights=m[member], minlength=ny * nx)
    grouped = np.bincount(ids, minlength=ny * nx) > 1
    sel = member & grouped[np.where(thin_c, host, np.arange(ny * nx).reshape(ny, nx))]
    gid = np.where(thin_c, host, np.arange(ny * nx).reshape(ny, nx))[sel]
    new = qs[gid] / ms[gid] * m[sel]
    moved = float(np.abs(new - q[sel]).sum())
    q[sel] = new
    return moved


def _merge_thin_compiled(q, m, active, mfloor, V, thin, hosts) -> float:
    """:func:`merge_thin` in compiled loops with work arrays kept by ``hosts`` (bit for bit)."""
    w = hosts.work
    if w is None or w[0].shape != q.shape:
        n = q.size
        w = hosts.work = (np.empty(q.shape, bool), np.empty(q.shape, bool), np.empty(n),
                          np.empty(n), np.empty(n, np.int64), np.empty(n))
    half, thin_c, qs, ms, count, moved = w
    any_thin, any_half = kernels.thin_cells(m, active, mfloor, V, thin, half, thin_c)
    if not any_thin or not any_half:
        return 0.0
    hi, hj = hosts(half)
    n = kernels.merge_groups(q, m, half, thin_c, hi, hj, qs, ms, count, moved)
    return float(moved[:n].sum())  # NumPy's pairwise sum, as in the NumPy form


def _redistribute_compiled(q, m, active, mfloor, V, sweeps, hosts) -> float:
    """:func:`redistribute` in compiled sweeps (bit for bit), hosts from ``hosts``."""
    if not kernels.out_of_bounds(q, m, active, mfloor):
        return 0.0  # the first sweep would find nothing to move
    V = mfloor * 1e12 if V is None else V
    half = active & (m >= 0.5 * V)
    half_any = bool(half.any())
    hi, hj = hosts(half) if half_any else (np.zeros(q.shape, np.int64),) * 2
    bad, buf = np.empty((3, q.size)), np.empty(q.size)
    moved = 0.0
    for _ in range(sweeps):
        n = kernels.redistribute_sweep(q, m, active, mfloor, half_any, hi, hj, bad, buf)
        if n == 0:
            break
        moved += float(buf[:n].sum())  # NumPy's pairwise sum, as in the NumPy form
    return moved


def redistribute(q, m, active, mfloor, V=None, sweeps: int = 8, hosts=None) -> float:
    """Conservatively restore ``0 <= q <= m`` in place; return the fines volume moved.

    A cell whose material volume ``m`` is tiny next to the volume flowing through it in one step
    (the free-surface cells of an emptying vessel, where the sampled velocity is large and the
    fill small) is not covered by the boundedness bound ``dt <= V / sum|F|``, so ``c = q / m``
    can leave [0, 1] there, without limit as ``m -> 0``. Each offending cell (and each emptied
    cell, ``m <= mfloor``, still holding fines) keeps ``clip(q, 0, m)`` and hands the excess
    ``q - clip(q, 0, m)`` (positive or negative) to the nearest material cell at least half full
    (``m >= V / 2``; for a cell that is itself half full, its fullest material 4-neighbour):
    the redistribution of cut-cell finite-volume methods. Totals are kept to round-off; repeated
    up to ``sweeps`` times while any cell is still out of bounds. ``hosts``: a
    :class:`HostCache` (None: search the nearest half-full cells anew).
    """
    if hosts is not None:
        return _redistribute_compiled(q, m, active, mfloor, V, sweeps, hosts)
    ny, nx = q.shape
    V = mfloor * 1e12 if V is None else V
    moved = 0.0
    for _ in range(sweeps):
        full = m > mfloor
        target = np.where(full, np.clip(q, 0.0, np.maximum(m, 0.0)), 0.0)
        excess = np.where(active, q - target, 0.0)
        bad = np.abs(excess) > 1e-14 * np.maximum(np.abs(m), mfloor)
        if not bad.any():
            break
        bi, bj = np.nonzero(bad)
        half = active & (m >= 0.5 * V)
        if half.any():
            ni, nj = _nearest(half, hosts)
            ti, tj = ni[bi, bj], nj[bi, bj]
        else:
            ti, tj = bi.copy(), bj.copy()
        own = (ti == bi) & (tj == bj)
        if own.any():  # half-full offenders: the fullest material neighbour
            oi, oj = bi[own], bj[own]
            best = np.full(oi.size, -np.inf)
            si, sj = oi.copy(), oj.copy()
            for di, dj in _NEIGHBOURS:
                ni_, nj_ = oi + di, oj + dj
                ok = (ni_ >= 0) & (ni_ < ny) & (nj_ >= 0) & (nj_ < nx)
                ni_, nj_ = np.where(ok, ni_, oi), np.where(ok, nj_, oj)
                mm = np.where(ok & active[ni_, nj_], m[ni_, nj_], -np.inf)
                better = mm > best
                best = np.where(better, mm, best)
                si, sj = np.where(better, ni_, si), np.where(better, nj_, sj)
            ti[own], tj[own] = si, sj
        has = (ti != bi) | (tj != bj)
        e = excess[bi, bj] * has
        q[bi, bj] -= e
        np.add.at(q, (ti[has], tj[has]), e[has])
        moved += float(np.abs(e).sum())
    return moved


class LWStepper:
    """Stepper of a :class:`~granseg.ads.schemes.LaxWendroffScheme` (paper eqs. 6-20)."""

    def __init__(self, scheme, p: Problem):
        from .schemes import lw_stable_dt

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

    def step(self, c: np.ndarray, t: float, dt: float) -> float:
        p, g = self.p, self.p.grid
        vx, vy = p.at(p.vx, t), p.at(p.vy, t)
        A1, B1 = p.at(self.A1, t), p.at(self.B1, t)
        args = (c, self.interior, vx * (dt / g.dx), vy * (dt / g.dy), p.D * dt / g.dx**2,
                p.D * dt / g.dy**2, A1, B1, p.S * dt, g.dy, g.periodic_x, self.bi, self.bj,
                self.si, self.sj, p.active, self.out)
        if self.scheme.kernel is kernels.lw_step:
            change, low, high = kernels.lw_step_counted(*args, self.flux_form)
            self.clipped_low += low
            self.clipped_high += high
            self.clipped_steps += (low + high) > 0
        else:
            change = self.scheme.kernel(*args)
        c[...] = self.out
        return change / dt if np.isfinite(change) else float("nan")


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


#: Tolerance of the boundedness check of schemes that are bounded without clipping.
BOUNDS_TOL = 1e-9


def _likely_cause(stepper, h: float) -> str:
    limit = getattr(stepper, "dt_limit", np.inf)
    if h > limit * (1 + 1e-12):
        return (f"likely cause: the step dt={h:.3g} s is {h / limit:.3g} times the stability "
                f"limit {limit:.3g} s ({stepper.bound}); use the automatic step")
    return (f"the step dt={h:.3g} s is within the stability limit {limit:.3g} s, so the likely "
            "cause is the input: non-finite or extreme velocities, D or S in the flow problem")


def march(stepper, c: np.ndarray, *, t0: float, t_end: float, dt: float, stops):
    """Advance ``c`` in place from ``t0`` to ``t_end`` with steps of at most ``dt`` (s).

    Steps are shortened to land exactly on each time in ``stops`` (sorted). Yields
    ``(t, steps, rate)`` after every step, ``rate = max |dc/dt|`` (1/s). A non-finite state
    raises :class:`StabilityError`, and so does, for steppers with ``check_bounds`` (schemes
    bounded without clipping), a concentration outside ``[0, 1]`` by more than
    :data:`BOUNDS_TOL`; both messages name the likely cause (a step above the stability limit,
    or the input).
    """
    check = getattr(stepper, "check_bounds", False)
    t, n = t0, 0
    stops = [s for s in stops if s > t0]
    k = 0
    while t < t_end - 1e-12 * max(1.0, abs(t_end)):
        while k < len(stops) and stops[k] <= t + 1e-12 * max(1.0, abs(t)):
            k += 1
        target = stops[k] if k < len(stops) else t_end
        h = min(dt, target - t)
        if target - (t + h) < 1e-9 * dt:
            h = target - t
        rate = stepper.step(c, t, h)
        n += 1
        t = target if h == target - t else t + h
        if not np.isfinite(rate):
            raise StabilityError(
                f"non-finite concentration at t={t:.6g} s after {n} steps (dt={h:.3g} s); "
                + _likely_cause(stepper, h)
            )
        if check:
            # a stepper that reports the bounds of its material cells saves two passes over c
            b = getattr(stepper, "last_bounds", None)
            lo, hi = (float(c.min()), float(c.max())) if b is None else b
            if lo < -BOUNDS_TOL or hi > 1 + BOUNDS_TOL:
                raise StabilityError(
                    f"concentration left [0, 1] (min {lo:.3g}, max {hi:.3g}) at t={t:.6g} s "
                    f"after {n} steps; " + _likely_cause(stepper, h)
                )
        yield t, n, rate
