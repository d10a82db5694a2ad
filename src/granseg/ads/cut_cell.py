"""Cut-cell corrections of the moving-material stepper: thin-cell merging and redistribution.

The free surface of an emptying vessel leaves cells with little material, which an explicit step
does not keep bounded. :func:`merge_thin` pools each thin cell with its host, the nearest cell at
least half full; :func:`redistribute` restores ``0 <= q <= m`` conservatively by handing each
cell's excess to its host. Each has a NumPy form and a compiled form
(:mod:`granseg.ads.moving_kernels`, chosen by passing a :class:`HostCache`) that agree to the
last bit (tested).
"""

from __future__ import annotations

import numpy as np

from . import moving_kernels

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
        #: work arrays of the compiled :func:`merge_thin` (its masks: half-full, thin) and of
        #: the compiled :func:`redistribute`
        self.work = self.sweep_work = None
        #: the mask array ``idx`` was last checked against (None once that array is rewritten)
        self.checked = None

    def __call__(self, half: np.ndarray) -> np.ndarray:
        from scipy.ndimage import distance_transform_edt

        if (self.key is None or self.key.shape != half.shape
                or not moving_kernels.same_mask(half, self.key)):
            if self.idx is None or self.idx.shape[1:] != half.shape:
                self.idx = np.empty((2,) + half.shape, np.int32)
            # the feature transform only, into the kept array (the distances are not used)
            distance_transform_edt(~half, return_distances=False, return_indices=True,
                                   indices=self.idx)
            self.key = half.copy()
        self.checked = half
        return self.idx


def _nearest(half: np.ndarray, hosts) -> np.ndarray:
    """Indices ``(2, ny, nx)`` of the nearest cell of ``half`` (``hosts``: a
    :class:`HostCache`, or None to search anew)."""
    if hosts is not None:
        return hosts(half)
    from scipy.ndimage import distance_transform_edt

    return distance_transform_edt(~half, return_distances=False, return_indices=True)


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
        w = hosts.work = (np.empty(q.shape, bool), np.empty(n, np.int64), np.empty(n),
                          np.empty(n), np.zeros(n, bool), np.empty((2, n), np.int64),
                          np.empty(n))
    half, tl, qs, ms, started, group, moved = w
    nt, any_half = moving_kernels.thin_cells(m, active, mfloor, V, thin, half, tl)
    hosts.checked = None  # half was rewritten
    if nt == 0 or not any_half:
        return 0.0
    hi, hj = hosts(half)
    n = moving_kernels.merge_groups(q, m, tl, nt, hi, hj, qs, ms, started, group, moved)
    return float(moved[:n].sum())  # NumPy's pairwise sum, as in the NumPy form


def _redistribute_compiled(q, m, active, mfloor, V, sweeps, hosts, half=None) -> float:
    """:func:`redistribute` in compiled sweeps (bit for bit), hosts from ``hosts``; ``half``:
    the half-full mask of these ``m`` if known (the compiled :func:`merge_thin` of the same
    step leaves it, as merging moves fines only)."""
    if not moving_kernels.out_of_bounds(q, m, active, mfloor):
        return 0.0  # the first sweep would find nothing to move
    if half is None:
        V = mfloor * 1e12 if V is None else V
        half = active & (m >= 0.5 * V)
    half_any = bool(half.any())
    if not half_any:
        hi, hj = (np.zeros(q.shape, np.int64),) * 2
    else:  # the merging of this step checked this very mask already (it moved fines only)
        hi, hj = hosts.idx if hosts.checked is half else hosts(half)
    if hosts.sweep_work is None or hosts.sweep_work[1].size != q.size:
        hosts.sweep_work = (np.empty((3, q.size)), np.empty(q.size))
    bad, buf = hosts.sweep_work
    moved = 0.0
    for _ in range(sweeps):
        n, clean = moving_kernels.redistribute_sweep(q, m, active, mfloor, half_any, hi, hj,
                                                     bad, buf)
        if n == 0:
            break
        moved += float(buf[:n].sum())  # NumPy's pairwise sum, as in the NumPy form
        if clean:  # the next sweep would find nothing to move
            break
    return moved


def redistribute(q, m, active, mfloor, V=None, sweeps: int = 8, hosts=None,
                 half=None) -> float:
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
    :class:`HostCache` (None: search the nearest half-full cells anew); with it, ``half`` may
    give the half-full mask ``active & (m >= V / 2)`` of these ``m``.
    """
    if hosts is not None:
        return _redistribute_compiled(q, m, active, mfloor, V, sweeps, hosts, half)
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
