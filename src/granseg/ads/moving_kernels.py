"""Compiled (numba, single-thread) loops of the moving-material (hopper) stepper.

Around the step itself (:func:`granseg.ads.fv_kernels.fv_step_variable`): its face data
(:func:`interpolate_faces`, :func:`variable_exchange`), thin-cell merging (:func:`thin_cells`,
:func:`merge_groups`), redistribution (:func:`out_of_bounds`, :func:`redistribute_sweep`) and
the concentration update (:func:`variable_concentration`), each the NumPy form of
:class:`granseg.ads.finite_volume.FVVariableStepper` and :mod:`granseg.ads.cut_cell` to the last
bit (tested). Every compiled function here calls only compiled functions of this module (see
:mod:`granseg.ads.fv_kernels` on numba's cache).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def interpolate_faces(ax, bx, gx, w0, w1, out0, out1):
    """``out = (1 - w) ax + w bx + gx``: a face field of an interval of a moving-material
    flow at the weights ``w0`` (into ``out0``) and ``w1`` (``out1``) of its end sample, the
    start and the end of a step, reading the samples once (no allocation)."""
    ny, nx = out0.shape
    for i in range(ny):
        for j in range(nx):
            a = ax[i, j]
            b = bx[i, j]
            g = gx[i, j]
            out0[i, j] = (1.0 - w0) * a + w0 * b + g
            out1[i, j] = (1.0 - w1) * a + w1 * b + g


def full_spans(ny: int, nx: int) -> tuple[np.ndarray, np.ndarray]:
    """Row spans ``lo, hi`` of :func:`granseg.ads.fv_kernels.fv_rhs` and :func:`discharged`
    covering the whole grid (:func:`granseg.ads.finite_volume.material_spans`: the cells a
    moving-material step can change)."""
    return np.zeros(ny, np.int64), np.full(ny, nx, np.int64)


@njit(cache=True, error_model="numpy")
def discharged(sink0, c0, sink1, c1, dt, lo, hi):
    """Bulk and fines volumes discharged in an SSP-RK2 step of
    :func:`granseg.ads.fv_kernels.fv_step_variable` (its outlet rates ``sink0``, ``sink1`` and
    stage concentrations ``c0``, ``c1``): over the cells of the row spans ``lo, hi`` in order,
    stage after stage, as the NumPy form sums them."""
    ny = c0.shape[0]
    out_m = 0.0
    out_q = 0.0
    for s, c in ((sink0, c0), (sink1, c1)):
        for i in range(ny):
            a = max(lo[i], 0)
            for k in range(hi[i] - a):  # from 0: see fv_kernels.fv_rhs
                j = a + k
                if s[i, j] != 0.0:
                    out_m += 0.5 * dt * s[i, j]
                    out_q += 0.5 * dt * s[i, j] * c[i, j]
    return out_m, out_q


@njit(cache=True, inline="always", error_model="numpy")
def _minimum(a, b):
    """``np.minimum`` of two finite numbers (the second when they compare equal)."""
    return a if a < b else b


@njit(cache=True, error_model="numpy")
def variable_exchange(m, active, V, mfloor, Kx, Ky, Wy, k0, k1, w0, l0, l1, w1, periodic,
                      fill, kx, ky, wy0, wy1, act_now):
    """Exchange conductances of :func:`granseg.ads.fv_kernels.fv_step_variable` for material
    volumes ``m``.

    ``fill = m / V`` on material cells (0 elsewhere); a face's conductances ``Kx``, ``Ky``
    (diffusion) and ``Wy`` (percolation, samples ``[k]`` of the flow) are scaled by the
    smaller fill of its two cells (1 on the faces of the grid's edge, and on a periodic
    edge the fill of its two cells). ``wy0`` is ``Wy`` at the start of the step (samples
    ``k0``, ``k1``, weight ``w0`` of ``k1``), ``wy1`` at its end (``l0``, ``l1``, ``w1``).
    ``act_now`` marks the material cells holding material (``m > mfloor``). The arithmetic
    is that of the NumPy expressions of :meth:`FVVariableStepper.step_reference
    <granseg.ads.finite_volume.FVVariableStepper.step_reference>`, to the last bit.
    """
    ny, nx = m.shape
    for i in range(ny):
        for j in range(nx):
            a = active[i, j] != 0
            fill[i, j] = m[i, j] / V[i, j] if a else 0.0
            act_now[i, j] = 1 if a and m[i, j] > mfloor[i, j] else 0
    for i in range(ny):
        for j in range(nx + 1):
            if 0 < j < nx:
                f = _minimum(fill[i, j - 1], fill[i, j])
            elif periodic:
                f = _minimum(fill[i, nx - 1], fill[i, 0])
            else:
                f = 1.0
            kx[i, j] = Kx[i, j] * f
    for i in range(ny + 1):
        for j in range(nx):
            f = _minimum(fill[i - 1, j], fill[i, j]) if 0 < i < ny else 1.0
            ky[i, j] = Ky[i, j] * f
            a0 = Wy[k0, i, j] if w0 == 0.0 else (1.0 - w0) * Wy[k0, i, j] + w0 * Wy[k1, i, j]
            a1 = Wy[l0, i, j] if w1 == 0.0 else (1.0 - w1) * Wy[l0, i, j] + w1 * Wy[l1, i, j]
            wy0[i, j] = a0 * f
            wy1[i, j] = a1 * f


@njit(cache=True, error_model="numpy")
def variable_concentration(q, m, mfloor, active, c, dt):
    """``c = q / m`` where ``m > mfloor`` (0 elsewhere), in place; returns ``max |c_new -
    c_old| / dt`` over the material cells (1/s), NaN if any change there is not finite."""
    ny, nx = q.shape
    rate = 0.0
    finite = True
    for i in range(ny):
        for j in range(nx):
            mm = m[i, j]
            new = q[i, j] / (mm if mm > 0.0 else 1.0) if mm > mfloor[i, j] else 0.0
            if active[i, j]:
                d = abs(new - c[i, j])
                if not np.isfinite(d):
                    finite = False
                elif d > rate:
                    rate = d
            c[i, j] = new
    return rate / dt if finite else np.nan


@njit(cache=True, error_model="numpy")
def same_mask(a, b):
    """Whether two boolean masks of one shape are equal (``np.array_equal`` without its
    temporary arrays)."""
    ny, nx = a.shape
    for i in range(ny):
        for j in range(nx):
            if a[i, j] != b[i, j]:
                return False
    return True


@njit(cache=True, error_model="numpy")
def thin_cells(m, active, mfloor, V, thin, half, tl):
    """The half-full material cells of :func:`granseg.ads.cut_cell.merge_thin` into the mask
    ``half``, and its thin cells (``mfloor < m < thin V``; flat indices, C order) into
    ``tl``; returns ``(number of thin cells, any half)``."""
    ny, nx = m.shape
    nt = 0
    any_half = False
    for i in range(ny):
        for j in range(nx):
            a = active[i, j]
            mm = m[i, j]
            h = a and mm >= 0.5 * V[i, j]
            half[i, j] = h
            any_half |= h
            if a and mm > mfloor[i, j] and mm < thin * V[i, j]:
                tl[nt] = i * nx + j
                nt += 1
    return nt, any_half


@njit(cache=True, error_model="numpy")
def merge_groups(q, m, tl, nt, hi, hj, qs, ms, started, group, moved):
    """Pool each thin cell (``tl[:nt]``, flat, C order) with its host ``(hi, hj)``, in place
    (:func:`granseg.ads.cut_cell.merge_thin`), bit for bit as ``np.bincount`` over the
    members of every group in C order: a group is a host and its thin cells, each group's
    sums in the C order of its members, the pooled ``q = (sum q / sum m) m`` of each member.
    ``moved[:n]`` receives ``|q_new - q_old|`` of the members in C order; returns n.
    ``qs``, ``ms`` (per cell), ``started`` (per cell, all False, as left) and ``group`` ``(2,
    n)`` (each thin cell's host; the hosts) are scratch: only the groups' entries are touched,
    so the work goes with the thin cells."""
    nx = q.shape[1]
    hostof, hosts = group[0], group[1]
    nh = 0
    for k in range(nt):
        t = tl[k]
        g = hostof[k] = hi[t // nx, t % nx] * nx + hj[t // nx, t % nx]
        if not started[g]:
            started[g] = True
            hosts[nh] = g
            nh += 1
            qs[g] = 0.0
            ms[g] = 0.0
    for k in range(nh):
        started[hosts[k]] = False
    for k in range(nt):  # the host joins its group's sums where its index falls
        t, g = tl[k], hostof[k]
        if not started[g] and g < t:
            started[g] = True
            qs[g] += q[g // nx, g % nx]
            ms[g] += m[g // nx, g % nx]
        qs[g] += q[t // nx, t % nx]
        ms[g] += m[t // nx, t % nx]
    for k in range(nh):
        g = hosts[k]
        if not started[g]:  # after all its thin cells
            qs[g] += q[g // nx, g % nx]
            ms[g] += m[g // nx, g % nx]
        started[g] = False
    hs = np.sort(hosts[:nh])
    n = 0
    a = 0
    for k in range(nt + nh):  # the members in C order: thin cells and hosts interleaved
        if a < nh and (k - a >= nt or hs[a] < tl[k - a]):
            c = hs[a]
            g = c
            a += 1
        else:
            c, g = tl[k - a], hostof[k - a]
        i, j = c // nx, c % nx
        new = qs[g] / ms[g] * m[i, j]
        moved[n] = abs(new - q[i, j])
        n += 1
        q[i, j] = new
    return n


@njit(cache=True, inline="always", error_model="numpy")
def _excess(qq, mm, mf):
    """``(e, out)`` of a material cell holding fines volume ``qq`` and material volume ``mm``
    (``mf`` its ``mfloor``): the excess ``e = qq - clip(qq, 0, max(mm, 0))`` (``e = qq`` if the
    cell is emptied, ``mm <= mf``) and whether it is out of bounds, ``|e| > 1e-14 max(|mm|,
    mf)``: the clip target of :func:`granseg.ads.cut_cell.redistribute`."""
    if mm > mf:
        top = mm if mm > 0.0 else 0.0
        target = min(max(qq, 0.0), top)
    else:
        target = 0.0
    e = qq - target
    return e, abs(e) > 1e-14 * max(abs(mm), mf)


@njit(cache=True, error_model="numpy")
def out_of_bounds(q, m, active, mfloor):
    """Whether :func:`granseg.ads.cut_cell.redistribute` has a cell to correct: a material
    cell out of bounds by :func:`_excess`."""
    ny, nx = q.shape
    for i in range(ny):
        for j in range(nx):
            if active[i, j] and _excess(q[i, j], m[i, j], mfloor[i, j])[1]:
                return True
    return False


@njit(cache=True, error_model="numpy")
def redistribute_sweep(q, m, active, mfloor, half_any, hi, hj, bad, moved):
    """One sweep of :func:`granseg.ads.cut_cell.redistribute` in place, bit for bit: every
    offending cell (C order) keeps ``clip(q, 0, m)`` (0 if emptied) and hands the excess to its
    host ``(hi, hj)`` (the nearest half-full cell; a half-full offender its fullest material
    4-neighbour, first in the order right, left, up, down), all cells giving before any
    receives. ``half_any``: whether any cell is half full (else no host). ``bad`` (3, n) is
    scratch; ``moved[:k]`` receives ``|excess moved|`` of the k offenders (0 for one without a
    host); returns k (0: nothing to do) and whether every cell is now in bounds, so that the
    next sweep would return 0: only the k offenders and their hosts have changed."""
    ny, nx = q.shape
    n = 0
    for i in range(ny):
        for j in range(nx):
            if not active[i, j]:
                continue
            e, out = _excess(q[i, j], m[i, j], mfloor[i, j])
            if out:
                bad[0, n] = i * nx + j
                bad[2, n] = e
                n += 1
    for k in range(n):
        c = int(bad[0, k])
        i = c // nx
        j = c - i * nx
        ti, tj = (hi[i, j], hj[i, j]) if half_any else (i, j)
        if ti == i and tj == j:  # a half-full offender: its fullest material neighbour
            best = -np.inf
            for di, dj in ((0, 1), (0, -1), (1, 0), (-1, 0)):
                a = i + di
                b = j + dj
                if 0 <= a < ny and 0 <= b < nx and active[a, b] and m[a, b] > best:
                    best = m[a, b]
                    ti, tj = a, b
        has = ti != i or tj != j
        e = bad[2, k] * (1.0 if has else 0.0)
        bad[1, k] = ti * nx + tj if has else -1.0
        bad[2, k] = e
        q[i, j] -= e
        moved[k] = abs(e)
    for k in range(n):
        if bad[1, k] >= 0:
            t = int(bad[1, k])
            a = t // nx
            q[a, t - a * nx] += bad[2, k]
    clean = True
    for k in range(n):
        for c in (int(bad[0, k]), int(bad[1, k])):
            if c >= 0:
                i = c // nx
                j = c - i * nx
                clean = clean and not _excess(q[i, j], m[i, j], mfloor[i, j])[1]
    return n, clean
