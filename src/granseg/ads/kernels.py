"""Compiled (numba, single-thread) hot loops of the ADS schemes.

Finite-volume kernels work on fines concentration ``c`` (ny, nx), a material mask, face volume
fluxes ``Fx`` (ny, nx+1) / ``Fy`` (ny+1, nx), diffusive conductances ``K = D A / h`` and
percolation conductances ``W = S |gamma| A`` (y-faces), all zero on closed faces. The net
upward/rightward fines transport through a face is

    F c_face - K (c_R - c_L) - W c_above,face (1 - c_below,face)        (y-faces)

where ``c_face`` is the upwind value (first order) or the upwind value plus half a limited slope
(MUSCL, second order). Steps of a steady-field stepper run in :func:`fv_step_fused` (every stage
in one wavefront sweep over the rows, :func:`_fv_row`); :func:`fv_rhs` and :func:`fv_step` are
the plain reference it agrees with bit for bit (tested), and :func:`fv_rhs` also serves the
transient stepper and the implicit steady solver. The moving-material (hopper) step is
:func:`fv_step_variable` with its face data (:func:`interpolate_faces`, :func:`variable_exchange`),
thin-cell merging (:func:`thin_cells`, :func:`merge_groups`), redistribution
(:func:`out_of_bounds`, :func:`redistribute_sweep`) and concentration update
(:func:`variable_concentration`) compiled too, each the NumPy form of
:class:`granseg.ads.stepping.FVVariableStepper` to the last bit (tested). The paper's
Lax-Wendroff finite-difference update is :func:`lw_step` (numba) and
:mod:`granseg.ads.lw_numpy` (plain NumPy, identical algebra).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: limiter ids understood by the kernels
LIMITERS = {"vanleer": 0, "minmod": 1, "mc": 2}


@njit(cache=True, inline="always", error_model="numpy")
def _limit(a, b, lim):
    """Limited slope from one-sided differences ``a``, ``b``; ``|s| <= 2 min(|a|, |b|)``."""
    if a * b <= 0.0:
        return 0.0
    if lim == 0:
        return 2.0 * a * b / (a + b)
    if lim == 1:
        return a if abs(a) < abs(b) else b
    m = 0.5 * (a + b)
    s = 1.0 if a > 0 else -1.0
    return s * min(abs(m), 2.0 * abs(a), 2.0 * abs(b))


@njit(cache=True, error_model="numpy")
def fv_rhs(c, act, Fx, Kx, Fy, Ky, Wy, sink, periodic, order, lim, dq):
    """Rate of change of fines volume per cell, ``dq`` (volume/s), for concentration ``c``.

    ``sink`` (ny, nx) is the bulk volume outflow rate of outlet cells (zero elsewhere); it removes
    fines at rate ``sink * c``. A ``(0, 0)`` array means no sink.
    """
    ny, nx = c.shape
    if sink.shape[0] == ny:
        for i in range(ny):
            for j in range(nx):
                dq[i, j] = -sink[i, j] * c[i, j]
    else:  # no outlet: an empty (0, 0) sink array
        dq[:, :] = 0.0
    j0 = 0 if periodic else 1
    for i in range(ny):
        for jf in range(j0, nx):
            F = Fx[i, jf]
            K = Kx[i, jf]
            if F == 0.0 and K == 0.0:
                continue
            l = jf - 1 if jf > 0 else nx - 1
            r = jf
            cl = c[i, l]
            cr = c[i, r]
            if F > 0.0:
                cf = cl
                if order == 2:
                    ll = l - 1
                    if ll < 0:
                        ll = nx - 1 if periodic else -1
                    if ll >= 0 and act[i, ll]:
                        cf = cl + 0.5 * _limit(cl - c[i, ll], cr - cl, lim)
            else:
                cf = cr
                if order == 2:
                    rr = r + 1
                    if rr >= nx:
                        rr = 0 if periodic else -1
                    if rr >= 0 and act[i, rr]:
                        cf = cr - 0.5 * _limit(c[i, rr] - cr, cr - cl, lim)
            flux = F * cf - K * (cr - cl)
            dq[i, l] -= flux
            dq[i, r] += flux
    for i in range(1, ny):
        b = i - 1
        for j in range(nx):
            F = Fy[i, j]
            K = Ky[i, j]
            W = Wy[i, j]
            if F == 0.0 and K == 0.0 and W == 0.0:
                continue
            cb = c[b, j]
            ca = c[i, j]
            # face values of the cells below and above (the limiters are symmetric in their
            # arguments, so the same values serve the advective and the percolation flux)
            cbf = cb
            caf = ca
            if order == 2:
                if (F > 0.0 or W > 0.0) and b >= 1 and act[b - 1, j]:
                    cbf = cb + 0.5 * _limit(cb - c[b - 1, j], ca - cb, lim)
                if (F < 0.0 or W > 0.0) and i + 1 < ny and act[i + 1, j]:
                    caf = ca - 0.5 * _limit(ca - cb, c[i + 1, j] - ca, lim)
            cf = cbf if F > 0.0 else caf
            perc = W * caf * (1.0 - cbf) if W > 0.0 else 0.0
            flux = F * cf - K * (ca - cb) - perc
            dq[b, j] -= flux
            dq[i, j] += flux


@njit(cache=True, error_model="numpy")
def fv_step(c, invm, act, Fx, Kx, Fy, Ky, Wy, sink, periodic, order, lim, dt, stages, c1, dq,
            c0):
    """Advance ``c`` in place by one step for a fixed material volume ``m = 1 / invm`` per cell.

    ``stages == 1``: forward Euler. ``stages = s >= 2``: the optimal s-stage, second-order
    strong-stability-preserving Runge-Kutta method SSPRK(s,2) (Spiteri & Ruuth 2002, SIAM J.
    Numer. Anal. 40, 469; s = 2 is Shu & Osher's Heun form): s - 1 forward-Euler substeps of
    ``dt/(s-1)``, then ``c = c0/s + (s-1)/s * (w + dt/(s-1) L(w))``. Its SSP coefficient is s - 1,
    so it is bounded for ``dt <= (s - 1) dt_FE``. Returns ``max |c_new - c_old| / dt`` (1/s).
    """
    ny, nx = c.shape
    if stages == 1:
        h = dt
    else:
        h = dt / (stages - 1)
    for i in range(ny):
        for j in range(nx):
            c0[i, j] = c[i, j]
            c1[i, j] = c[i, j]
    for _ in range(max(stages - 1, 1)):
        fv_rhs(c1, act, Fx, Kx, Fy, Ky, Wy, sink, periodic, order, lim, dq)
        for i in range(ny):
            for j in range(nx):
                if act[i, j]:
                    c1[i, j] += h * dq[i, j] * invm[i, j]
    if stages >= 2:
        fv_rhs(c1, act, Fx, Kx, Fy, Ky, Wy, sink, periodic, order, lim, dq)
    a = 1.0 / stages
    rate = 0.0
    for i in range(ny):
        for j in range(nx):
            if act[i, j]:
                if stages >= 2:
                    new = a * c0[i, j] + (1.0 - a) * (c1[i, j] + h * dq[i, j] * invm[i, j])
                else:
                    new = c1[i, j]
                d = abs(new - c0[i, j])
                if not d <= rate:  # also catches NaN
                    rate = d
                c[i, j] = new
    return rate / dt


@njit(cache=True, error_model="numpy")
def fv_step_variable(q, m, act, Fx0, Fy0, Fx1, Fy1, sink0, sink1, Kx, Ky, Wy0, Wy1,
                     periodic, order, lim, dt, c, dq, q1, m1, c1, mfloor):
    """SSP-RK2 step of fines volume ``q`` and material volume ``m`` with fluxes varying linearly
    from the ``*0`` arrays (start of step) to the ``*1`` arrays (end of step).

    ``dm = -div F - sink``; exchange fluxes (diffusion, percolation) are scaled by the smaller
    fill ``m / V`` of the two cells via ``Kx, Ky, Wy`` prepared by the caller. A cell with
    ``m <= mfloor`` (emptied) keeps the concentration it last had in ``c``, so the last of its
    material leaves with its own concentration. The concentrations that set the face fluxes are
    ``q / m`` clipped to [0, 1]: the update stays conservative (flux form, whatever the face
    values), and a nearly empty cell cannot export an unbounded ``q / m``; the caller restores
    ``0 <= q <= m`` afterwards (:func:`granseg.ads.stepping.redistribute`). Returns the
    discharged (bulk, fines) volumes.
    """
    ny, nx = q.shape
    out_m = 0.0
    out_q = 0.0
    for i in range(ny):
        for j in range(nx):
            if m[i, j] > mfloor[i, j]:
                c[i, j] = min(max(q[i, j] / m[i, j], 0.0), 1.0)
    fv_rhs(c, act, Fx0, Kx, Fy0, Ky, Wy0, sink0, periodic, order, lim, dq)
    for i in range(ny):
        for j in range(nx):
            # the divergence in the order of the NumPy expression it replaced (no allocation)
            div = Fx0[i, j + 1] - Fx0[i, j] + Fy0[i + 1, j] - Fy0[i, j]
            q1[i, j] = q[i, j] + dt * dq[i, j]
            m1[i, j] = m[i, j] - dt * (div + sink0[i, j])
            c1[i, j] = (min(max(q1[i, j] / m1[i, j], 0.0), 1.0) if m1[i, j] > mfloor[i, j]
                        else c[i, j])
            out_m += 0.5 * dt * sink0[i, j]
            out_q += 0.5 * dt * sink0[i, j] * c[i, j]
    fv_rhs(c1, act, Fx1, Kx, Fy1, Ky, Wy1, sink1, periodic, order, lim, dq)
    for i in range(ny):
        for j in range(nx):
            div = Fx1[i, j + 1] - Fx1[i, j] + Fy1[i + 1, j] - Fy1[i, j]
            q[i, j] = 0.5 * q[i, j] + 0.5 * (q1[i, j] + dt * dq[i, j])
            m[i, j] = 0.5 * m[i, j] + 0.5 * (m1[i, j] - dt * (div + sink1[i, j]))
            out_m += 0.5 * dt * sink1[i, j]
            out_q += 0.5 * dt * sink1[i, j] * c1[i, j]
    return out_m, out_q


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


@njit(cache=True, inline="always", error_model="numpy")
def _minimum(a, b):
    """``np.minimum`` of two finite numbers (the second when they compare equal)."""
    return a if a < b else b


@njit(cache=True, error_model="numpy")
def variable_exchange(m, active, V, mfloor, Kx, Ky, Wy, k0, k1, w0, l0, l1, w1, periodic,
                      fill, kx, ky, wy0, wy1, act_now):
    """Exchange conductances of :func:`fv_step_variable` for material volumes ``m``.

    ``fill = m / V`` on material cells (0 elsewhere); a face's conductances ``Kx``, ``Ky``
    (diffusion) and ``Wy`` (percolation, samples ``[k]`` of the flow) are scaled by the
    smaller fill of its two cells (1 on the faces of the grid's edge, and on a periodic
    edge the fill of its two cells). ``wy0`` is ``Wy`` at the start of the step (samples
    ``k0``, ``k1``, weight ``w0`` of ``k1``), ``wy1`` at its end (``l0``, ``l1``, ``w1``).
    ``act_now`` marks the material cells holding material (``m > mfloor``). The arithmetic
    is that of the NumPy expressions of :meth:`FVVariableStepper.step_reference
    <granseg.ads.stepping.FVVariableStepper.step_reference>`, to the last bit.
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
def thin_cells(m, active, mfloor, V, thin, half, thin_c):
    """Masks of :func:`granseg.ads.stepping.merge_thin` into ``half`` (material cells at least
    half full) and ``thin_c`` (``mfloor < m < thin V``); returns ``(any thin, any half)``."""
    ny, nx = m.shape
    any_thin = False
    any_half = False
    for i in range(ny):
        for j in range(nx):
            a = active[i, j]
            mm = m[i, j]
            h = a and mm >= 0.5 * V[i, j]
            t = a and mm > mfloor[i, j] and mm < thin * V[i, j]
            half[i, j] = h
            thin_c[i, j] = t
            any_thin |= t
            any_half |= h
    return any_thin, any_half


@njit(cache=True, error_model="numpy")
def merge_groups(q, m, half, thin_c, hi, hj, qs, ms, count, moved):
    """Pool each thin cell with its host ``(hi, hj)``, in place (:func:`granseg.ads.stepping.
    merge_thin`): the sums over a group in the order of ``np.bincount`` over the members in
    C order, the pooled ``q = (sum q / sum m) m`` of every member of a group of two or more.
    ``moved[:n]`` receives ``|q_new - q_old|`` of the changed members in C order; returns n."""
    ny, nx = q.shape
    for k in range(ny * nx):
        qs[k] = 0.0
        ms[k] = 0.0
        count[k] = 0
    for i in range(ny):
        for j in range(nx):
            if thin_c[i, j] or half[i, j]:
                g = hi[i, j] * nx + hj[i, j] if thin_c[i, j] else i * nx + j
                qs[g] += q[i, j]
                ms[g] += m[i, j]
                count[g] += 1
    n = 0
    for i in range(ny):
        for j in range(nx):
            if thin_c[i, j] or half[i, j]:
                g = hi[i, j] * nx + hj[i, j] if thin_c[i, j] else i * nx + j
                if count[g] > 1:
                    new = qs[g] / ms[g] * m[i, j]
                    moved[n] = abs(new - q[i, j])
                    n += 1
                    q[i, j] = new
    return n


@njit(cache=True, error_model="numpy")
def out_of_bounds(q, m, active, mfloor):
    """Whether :func:`granseg.ads.stepping.redistribute` has a cell to correct: a material
    cell whose ``q`` lies outside ``[0, max(m, 0)]`` (``q`` itself if ``m <= mfloor``) by more
    than ``1e-14 max(|m|, mfloor)``."""
    ny, nx = q.shape
    for i in range(ny):
        for j in range(nx):
            if not active[i, j]:
                continue
            mm = m[i, j]
            qq = q[i, j]
            if mm > mfloor[i, j]:
                top = mm if mm > 0.0 else 0.0
                target = min(max(qq, 0.0), top)
            else:
                target = 0.0
            if abs(qq - target) > 1e-14 * max(abs(mm), mfloor[i, j]):
                return True
    return False


@njit(cache=True, error_model="numpy")
def redistribute_sweep(q, m, active, mfloor, half_any, hi, hj, bad, moved):
    """One sweep of :func:`granseg.ads.stepping.redistribute` in place, bit for bit: every
    offending cell (C order) keeps ``clip(q, 0, m)`` (0 if emptied) and hands the excess to its
    host ``(hi, hj)`` (the nearest half-full cell; a half-full offender its fullest material
    4-neighbour, first in the order right, left, up, down), all cells giving before any
    receives. ``half_any``: whether any cell is half full (else no host). ``bad`` (3, n) is
    scratch; ``moved[:k]`` receives ``|excess moved|`` of the k offenders (0 for one without a
    host); returns k (0: nothing to do)."""
    ny, nx = q.shape
    n = 0
    for i in range(ny):
        for j in range(nx):
            if not active[i, j]:
                continue
            mm = m[i, j]
            qq = q[i, j]
            if mm > mfloor[i, j]:
                top = mm if mm > 0.0 else 0.0
                target = min(max(qq, 0.0), top)
            else:
                target = 0.0
            e = qq - target
            if abs(e) > 1e-14 * max(abs(mm), mfloor[i, j]):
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
    return n


@njit(cache=True, error_model="numpy")
def lw_step(c, interior, nux, nuy, mux, muy, A1, B1, sdt, dy, periodic, bi, bj, si, sj,
            active, out):
    """One step of the paper's Lax-Wendroff scheme, eq. (6), for fines (upper sign of eq. 2).

    ``nux = v_x dt/dx``, ``nuy = v_y dt/dy`` (eqs. 7-8 with constant D), ``mux = D dt/dx^2``,
    ``muy = D dt/dy^2`` (eqs. 9-10), ``A1 = Delta_y |Delta_y v_x|`` (eq. 19),
    ``B1 = |Delta_y v_x|`` (eq. 18), ``sdt = S dt``. Interior nodes take eq. (6); boundary node
    ``(bi, bj)`` then copies interior node ``(si, sj)``; every material node is clipped to [0, 1].
    The result goes to ``out``; returns ``max |out - c|`` over material nodes.
    """
    _lw_update(c, interior, nux, nuy, mux, muy, A1, B1, sdt, dy, bi, bj, si, sj, out, False)
    return _lw_clip(c, active, out)[0]


@njit(cache=True, error_model="numpy")
def lw_step_counted(c, interior, nux, nuy, mux, muy, A1, B1, sdt, dy, periodic, bi, bj, si, sj,
                    active, out, flux_form):
    """:func:`lw_step` that also counts the clipped nodes: returns ``(max change, n_low, n_high)``.

    ``n_low`` / ``n_high`` are the material nodes eq. (6) put below 0 / above 1 (before clipping).
    ``flux_form=True`` is the labelled variant (not the paper's text) that writes the percolation
    term as the central difference of the flux ``B1 c (1 - c)``, zero at boundary nodes (where
    ``B1 = 0``), instead of the chain-rule expansion with ``A1``.
    """
    _lw_update(c, interior, nux, nuy, mux, muy, A1, B1, sdt, dy, bi, bj, si, sj, out, flux_form)
    return _lw_clip(c, active, out)


@njit(cache=True, error_model="numpy")
def _lw_update(c, interior, nux, nuy, mux, muy, A1, B1, sdt, dy, bi, bj, si, sj, out, flux_form):
    """Eq. (6) on interior nodes and the boundary copy, into ``out`` (no clipping)."""
    ny, nx = c.shape
    for i in range(ny):
        for j in range(nx):
            out[i, j] = c[i, j]
    for i in range(1, ny - 1):
        for j in range(nx):
            if not interior[i, j]:
                continue
            jm = j - 1 if j > 0 else nx - 1
            jp = j + 1 if j < nx - 1 else 0
            cc = c[i, j]
            dx0 = 0.5 * (c[i, jp] - c[i, jm])
            dy0 = 0.5 * (c[i + 1, j] - c[i - 1, j])
            dxx = c[i, jp] - 2.0 * cc + c[i, jm]
            dyy = c[i + 1, j] - 2.0 * cc + c[i - 1, j]
            dxy = 0.25 * (c[i + 1, jp] - c[i - 1, jp] - c[i + 1, jm] + c[i - 1, jm])
            vx = nux[i, j]
            vy = nuy[i, j]
            if flux_form:
                cu = c[i + 1, j]
                cd = c[i - 1, j]
                perc = (B1[i + 1, j] * cu * (1.0 - cu) - B1[i - 1, j] * cd * (1.0 - cd)) / (
                    2.0 * dy)
            else:
                dyc = (c[i + 1, j] - c[i - 1, j]) / (2.0 * dy)
                perc = A1[i, j] * (1.0 - cc) * cc + B1[i, j] * (1.0 - 2.0 * cc) * dyc
            out[i, j] = (
                cc
                - (vx * dx0 - (0.5 * vx * vx + mux) * dxx)
                - (vy * dy0 - (0.5 * vy * vy + muy) * dyy)
                + vx * vy * dxy
                + sdt * perc
            )
    for k in range(bi.size):
        out[bi[k], bj[k]] = out[si[k], sj[k]]


@njit(cache=True, error_model="numpy")
def _lw_clip(c, active, out):
    """Clip material nodes of ``out`` to [0, 1]; ``(max |out - c|, n below 0, n above 1)``."""
    ny, nx = c.shape
    rate = 0.0
    low = 0
    high = 0
    for i in range(ny):
        for j in range(nx):
            if active[i, j]:
                v = out[i, j]
                if v < 0.0:
                    out[i, j] = 0.0
                    low += 1
                elif v > 1.0:
                    out[i, j] = 1.0
                    high += 1
                d = abs(out[i, j] - c[i, j])
                if not d <= rate:  # also catches NaN
                    rate = d
    return rate, low, high


def empty_like(c):
    """Work array helper (float64, same shape)."""
    return np.empty_like(c, dtype=np.float64)



@njit(cache=True, inline="always", error_model="numpy")
def _xflux(cl, cr, sl, sr, F, K):
    """Net rightward fines transport through an x-face: MUSCL face value from the limited
    slopes ``sl``, ``sr`` of the cells left and right, central diffusion."""
    cf = cl + 0.5 * sl if F > 0.0 else cr - 0.5 * sr
    return F * cf - K * (cr - cl)


@njit(cache=True, error_model="numpy")
def _fv_row(i, cin, mi, out, mo, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0, Wy1, wt, Kx, Ky, invv,
            periodic, order, lim, h, mode, a, sx, sy, fb, dqx, fy, frow):
    """Row step ``i`` (0 <= i <= ny) of one forward-Euler stage ``cin + h L(cin) / V`` on the
    material cells: the limited slopes of row ``i`` (once per cell and direction), the fluxes
    of its x-faces and of y-face ``i`` (each once, advective, diffusive and percolation from the
    same face values), then the update of row ``i - 1``, whose fluxes are then all known.

    Row ``k`` of the input is ``cin[k & mi]`` and of the output ``out[k & mo]`` (``mi``, ``mo``:
    -1 for whole arrays, ``2^n - 1`` for rings of ``2^n`` rows). Row step ``i`` reads input
    rows ``i - 1 .. i + 1`` and writes output row ``i - 1``, so ``out`` may be ``cin`` when
    the rows are stepped in order. ``mode`` 0: a stage, ``out = cin + h L / V``; 1: the last
    SSPRK(s,2) stage, ``out = a out + (1 - a) (cin + h L / V)`` (``out`` holding the state at
    the start of the step); 2: forward Euler in place. Modes 1 and 2 return ``(max |new - old|,
    min new, max new)`` over the material cells of the row. Face data are ``(1 - wt) F0 +
    wt F1`` (``F0`` itself when ``wt = 0``), interpolated row by row into ``frow``; ``Kx`` /
    ``Ky`` hold one row (the same for every row of faces; applied on open faces only) or one
    row per row of faces. ``sy``, ``dqx``, ``fy`` (2 rows each) carry a stage's rows from one
    row step to the next; ``sx``, ``fb`` (nx + 1) are scratch, and ``sx`` must be zero for
    ``order = 1``. The fluxes of a cell are summed in the order left, right, bottom, top face
    with the arithmetic of :func:`fv_rhs` and the update of :func:`fv_step`, so the result is
    the same to the last bit.

    Inner loops run over whole rows from a constant start (indices known to be non-negative,
    so no wrap-around checks) and select instead of branching, which lets them vectorise.
    """
    ny, nx = act.shape
    kxi = 1 if Kx.shape[0] > 1 else 0
    kyi = 1 if Ky.shape[0] > 1 else 0
    rate = 0.0
    cmin = np.inf
    cmax = -np.inf
    fxr, fyr, wyr = frow[0], frow[1], frow[2]
    r = i & 1
    if i < ny:
        ci = cin[i & mi]
        ai = act[i]
        if order == 2:
            # y-slopes of row i, shared by the bottom and the top face of each cell
            syr = sy[r]
            if 1 <= i < ny - 1:
                cd = cin[(i - 1) & mi]
                cu = cin[(i + 1) & mi]
                ad = act[i - 1]
                au = act[i + 1]
                for j in range(nx):
                    s = _limit(ci[j] - cd[j], cu[j] - ci[j], lim)
                    syr[j] = s if (ad[j] & au[j] & ai[j]) != 0 else 0.0
            else:
                for j in range(nx):
                    syr[j] = 0.0
            for j in range(1, nx - 1):
                s = _limit(ci[j] - ci[j - 1], ci[j + 1] - ci[j], lim)
                sx[j] = s if (ai[j - 1] & ai[j + 1] & ai[j]) != 0 else 0.0
            for j in (0, nx - 1):
                jm = j - 1 if j > 0 else nx - 1
                jp = j + 1 if j < nx - 1 else 0
                inner = periodic or (0 < j < nx - 1)
                if inner and ai[j] != 0 and ai[jm] != 0 and ai[jp] != 0:
                    sx[j] = _limit(ci[j] - ci[jm], ci[jp] - ci[j], lim)
                else:
                    sx[j] = 0.0
        if wt == 0.0:
            fxi = Fx0[i]
        else:
            fa = Fx0[i]
            fc = Fx1[i]
            for j in range(nx + 1):
                fxr[j] = (1.0 - wt) * fa[j] + wt * fc[j]
            fxi = fxr
        kx = Kx[i * kxi]
        oxi = ox[i]
        # x-face j lies between cells j - 1 and j
        for j in range(1, nx):
            f = _xflux(ci[j - 1], ci[j], sx[j - 1], sx[j], fxi[j], kx[j])
            fb[j] = f if oxi[j] != 0 else 0.0
        f = 0.0
        if periodic and oxi[0] != 0:
            f = _xflux(ci[nx - 1], ci[0], sx[nx - 1], sx[0], fxi[0], kx[0])
        fb[0] = f
        fb[nx] = f
        dq = dqx[r]
        for j in range(nx):
            dq[j] = fb[j] - fb[j + 1]
    fyi = fy[r]
    if 1 <= i < ny:
        # y-face i lies between rows i - 1 (below) and i (above)
        if wt == 0.0:
            Fi = Fy0[i]
            Wi = Wy0[i]
        else:
            fa = Fy0[i]
            fc = Fy1[i]
            wa = Wy0[i]
            wc = Wy1[i]
            for j in range(nx):
                fyr[j] = (1.0 - wt) * fa[j] + wt * fc[j]
                wyr[j] = (1.0 - wt) * wa[j] + wt * wc[j]
            Fi = fyr
            Wi = wyr
        ky = Ky[i * kyi]
        oyi = oy[i]
        cbr = cin[(i - 1) & mi]
        car = ci
        sb = sy[1 - r]
        sa = sy[r]
        for j in range(nx):
            F = Fi[j]
            W = Wi[j]
            cb = cbr[j]
            ca = car[j]
            cbf = cb + 0.5 * sb[j] if order == 2 else cb
            caf = ca - 0.5 * sa[j] if order == 2 else ca
            cf = cbf if F > 0.0 else caf
            perc = W * caf * (1.0 - cbf) if W > 0.0 else 0.0
            f = F * cf - ky[j] * (ca - cb) - perc
            fyi[j] = f if oyi[j] != 0 else 0.0
    if i >= 1:
        # row k = i - 1 has all its fluxes: update it
        k = i - 1
        ck = cin[k & mi]
        ok = out[k & mo]
        ak = act[k]
        dk = dqx[1 - r]
        fbot = fy[1 - r]
        bot = k >= 1
        top = k + 1 < ny
        if mode == 0:
            for j in range(nx):
                d = dk[j]
                if bot:
                    d = d + fbot[j]
                if top:
                    d = d - fyi[j]
                new = ck[j] + h * d * invv[j]
                ok[j] = new if ak[j] != 0 else ok[j]
        else:
            for j in range(nx):
                if ak[j] == 0:
                    continue
                d = dk[j]
                if bot:
                    d = d + fbot[j]
                if top:
                    d = d - fyi[j]
                new = ck[j] + h * d * invv[j]
                if mode == 1:
                    new = a * ok[j] + (1.0 - a) * new
                dd = abs(new - ok[j])
                if dd > rate or dd != dd:  # a NaN, once seen, stays
                    rate = dd
                cmin = min(cmin, new)
                cmax = max(cmax, new)
                ok[j] = new
    return rate, cmin, cmax


#: Rows of the ring buffers that carry a stage's output to the next stage (a power of two;
#: the next stage, two rows behind, reads the last three rows written)
RING = 4


@njit(cache=True, error_model="numpy")
def fv_step_fused(c, rings, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0, Wy1, wt, Kx, Ky, invv,
                  periodic, order, lim, dt, stages, sx, sy, fb, dqx, fy, frow):
    """:func:`fv_step` (forward Euler or SSPRK(s,2)) as one sweep over the rows.

    The stages run as a wavefront: stage ``s`` steps row ``i - 2 s`` (:func:`_fv_row`) right
    after stage ``s - 1`` has produced the rows it reads, and hands its rows to stage ``s + 1``
    through ``rings[s]`` (:data:`RING` rows), so the face data are read from memory once per
    step and the intermediate stages never leave the cache. ``sy``, ``dqx``, ``fy`` hold two
    rows per stage ``(stages, 2, nx)``; ``rings`` is ``(stages - 1, RING, nx)``. Returns
    ``(max |c_new - c_old| / dt, min c_new, max c_new)`` over material cells (1/s, 1, 1).
    """
    ny, nx = c.shape
    if stages == 1:
        rate = 0.0
        lo = np.inf
        hi = -np.inf
        for i in range(ny + 1):
            d, a0, a1 = _fv_row(i, c, -1, c, -1, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0, Wy1, wt,
                                Kx, Ky, invv, periodic, order, lim, dt, 2, 0.0, sx, sy[0], fb,
                                dqx[0], fy[0], frow)
            if d > rate or d != d:
                rate = d
            lo = min(lo, a0)
            hi = max(hi, a1)
        return rate / dt, lo, hi
    h = dt / (stages - 1)
    m = RING - 1
    a = 1.0 / stages
    rate = 0.0
    lo = np.inf
    hi = -np.inf
    for it in range(ny + 1 + 2 * (stages - 1)):
        for s in range(stages):
            i = it - 2 * s
            if i < 0 or i > ny:
                continue
            cin = c if s == 0 else rings[s - 1]
            mi = -1 if s == 0 else m
            if s < stages - 1:
                _fv_row(i, cin, mi, rings[s], m, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0, Wy1, wt,
                        Kx, Ky, invv, periodic, order, lim, h, 0, 0.0, sx, sy[s], fb, dqx[s],
                        fy[s], frow)
            else:
                d, a0, a1 = _fv_row(i, cin, mi, c, -1, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0,
                                    Wy1, wt, Kx, Ky, invv, periodic, order, lim, h, 1, a, sx,
                                    sy[s], fb, dqx[s], fy[s], frow)
                if d > rate or d != d:  # a NaN, once seen, stays
                    rate = d
                lo = min(lo, a0)
                hi = max(hi, a1)
    return rate / dt, lo, hi
