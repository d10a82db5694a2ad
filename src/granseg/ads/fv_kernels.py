"""Compiled (numba) finite-volume loops of the ADS schemes.

The kernels work on fines concentration ``c`` (ny, nx), a material mask, face volume fluxes
``Fx`` (ny, nx+1) / ``Fy`` (ny+1, nx), diffusive conductances ``K = D A / h`` and percolation
conductances ``W = S |gamma| A``, all zero on closed faces. The net upward/rightward fines
transport through a face is

    F c_face - K (c_R - c_L) - W c_above,face (1 - c_below,face)        (y-faces)
    F c_face - K (c_R - c_L) + Wx c_donor,face (1 - c_receiver,face)      (x-faces)

with ``c_face`` the upwind value or it plus half a limited slope (MUSCL); signed ``Wx``
(``shear_normal`` only, ``(0, 0)`` for none) moves fines from the donor (left if ``Wx > 0``).
Steady-field steps run in :func:`fv_step_fused` (all stages in one wavefront sweep, in row
tiles on threads in :func:`fv_step_tiled`), bit for bit with stages of :func:`fv_rhs`
(tested), which serves the moving-material step :func:`fv_step_variable` and the implicit
steady solver. Compiled functions here call only compiled functions of this module: numba's
cache checks the source file of the function it compiled, not of its callees.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

#: limiter ids understood by the kernels
LIMITERS = {"vanleer": 0, "minmod": 1, "mc": 2}


@njit(cache=True, inline="always", error_model="numpy")
def _vanleer(a, b):
    return 0.0 if a * b <= 0.0 else 2.0 * a * b / (a + b)


@njit(cache=True, inline="always", error_model="numpy")
def _minmod(a, b):
    return 0.0 if a * b <= 0.0 else (a if abs(a) < abs(b) else b)


@njit(cache=True, inline="always", error_model="numpy")
def _mc(a, b):
    s = 1.0 if a > 0 else -1.0
    return 0.0 if a * b <= 0.0 else s * min(abs(0.5 * (a + b)), 2.0 * abs(a), 2.0 * abs(b))


@njit(cache=True, inline="always", error_model="numpy")
def _limit(a, b, lim):
    """Limited slope from one-sided differences ``a``, ``b``; ``|s| <= 2 min(|a|, |b|)``."""
    return _vanleer(a, b) if lim == 0 else _minmod(a, b) if lim == 1 else _mc(a, b)


@njit(cache=True, inline="always", error_model="numpy")
def _slopes(out, ro, oo, c, rl, rm, rh, jl, jm, jh, act, al, am, ah, n, lim):
    """``out[ro, oo + j]``, ``j < n``: limited slope of ``c[rm, jm + j]`` between ``c[rl, jl +
    j]`` and ``c[rh, jh + j]`` where the three cells are material (``act`` rows ``al, am, ah``),
    else 0; one loop per limiter (each vectorises alone: 10 % of the fused step, measured)."""
    if lim == 0:
        for j in range(n):
            mid = c[rm, jm + j]
            s = _vanleer(mid - c[rl, jl + j], c[rh, jh + j] - mid)
            ok = (act[al, jl + j] & act[ah, jh + j] & act[am, jm + j]) != 0
            out[ro, oo + j] = s if ok else 0.0
    elif lim == 1:
        for j in range(n):
            mid = c[rm, jm + j]
            s = _minmod(mid - c[rl, jl + j], c[rh, jh + j] - mid)
            ok = (act[al, jl + j] & act[ah, jh + j] & act[am, jm + j]) != 0
            out[ro, oo + j] = s if ok else 0.0
    else:
        for j in range(n):
            mid = c[rm, jm + j]
            s = _mc(mid - c[rl, jl + j], c[rh, jh + j] - mid)
            ok = (act[al, jl + j] & act[ah, jh + j] & act[am, jm + j]) != 0
            out[ro, oo + j] = s if ok else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _xperc(clf, crf, W):
    """Rightward x-face percolation of fines, ``W`` signed: ``W c_L (1 - c_R)`` from the left
    cell for ``W > 0``, ``W c_R (1 - c_L)`` (negative, leftward) for ``W < 0``."""
    return W * clf * (1.0 - crf) if W > 0.0 else W * crf * (1.0 - clf)


@njit(cache=True, inline="always", error_model="numpy")
def _half_slopes(out, c, i0, j0, i1, j1, i2, j2, n, lim):
    """``out[k] = limit(c[i1, j1 + k] - c[i0, j0 + k], c[i2, j2 + k] - c[i1, j1 + k]) / 2`` for
    ``k < n``, one loop per limiter (see :func:`_slopes`)."""
    if lim == 0:
        for k in range(n):
            out[k] = 0.5 * _vanleer(c[i1, j1 + k] - c[i0, j0 + k], c[i2, j2 + k] - c[i1, j1 + k])
    elif lim == 1:
        for k in range(n):
            out[k] = 0.5 * _minmod(c[i1, j1 + k] - c[i0, j0 + k], c[i2, j2 + k] - c[i1, j1 + k])
    else:
        for k in range(n):
            out[k] = 0.5 * _mc(c[i1, j1 + k] - c[i0, j0 + k], c[i2, j2 + k] - c[i1, j1 + k])


@njit(cache=True, error_model="numpy")
def fv_rhs(c, act, Fx, Kx, Wx, Fy, Ky, Wy, sink, periodic, order, lim, lo, hi, dq):
    """Rate of change of fines volume per cell, ``dq`` (volume/s), for concentration ``c``:
    ``sink`` (ny, nx; ``(0, 0)`` for none) is the bulk outflow rate of outlet cells, removing
    fines at ``sink * c``. A face with ``F = K = W = 0`` adds nothing. A MUSCL face value takes
    its cell's limited slope where the cell beyond (across the cell) is material. Row by row:
    face values, x-face fluxes, the y-face below; cells sum their fluxes left, right, bottom,
    top (a periodic row's last cell right before left), to the last bit of the tests'
    per-face loop. Inner loops select instead of branching and run over k = 0, 1, ... (j =
    start + k: from a variable start they check for wrap-around and do not vectorise).

    Row ``i`` takes its columns ``lo[i]:hi[i]`` only (all on a periodic grid; ``dq`` is not
    written outside): every open face must have both cells inside the spans (see
    :func:`granseg.ads.finite_volume.material_spans`; ``moving_kernels.full_spans``).
    """
    ny, nx = c.shape
    mus = order == 2
    hass = sink.shape[0] == ny
    hasx = Wx.shape[0] == ny
    cl = np.empty(nx)  # value of each cell as the left cell of its right face
    cr = np.empty(nx)  # ... as the right cell of its left face
    cb = np.empty((2, nx))  # ... as the cell below its top face (rows i - 1, i by parity)
    ca = np.empty(nx)  # ... as the cell above its bottom face
    hs = np.empty(nx)  # half the limited slopes of a row
    fx = np.zeros(nx + 1)  # x-face fluxes of a row
    ox = np.zeros(nx + 1, np.bool_)  # x-faces that carry a flux
    for i in range(ny):
        a = max(lo[i], 0)
        b = max(hi[i], a)
        for k in range(b - a):
            j = a + k
            cl[j] = cr[j] = c[i, j]
        if mus:
            ja, jb = max(a, 1), min(b, nx - 1)
            if jb > ja:
                _half_slopes(hs, c, i, ja - 1, i, ja, i, ja + 1, jb - ja, lim)
            for k in range(jb - ja):
                j = ja + k
                cl[j] = c[i, j] + hs[k] if act[i, j - 1] else c[i, j]
                cr[j] = c[i, j] - hs[k] if act[i, j + 1] else c[i, j]
            if periodic:
                for j in (0, nx - 1):
                    jm = j - 1 if j > 0 else nx - 1
                    jp = j + 1 if j < nx - 1 else 0
                    s = 0.5 * _limit(c[i, j] - c[i, jm], c[i, jp] - c[i, j], lim)
                    cl[j] = c[i, j] + s if act[i, jm] else c[i, j]
                    cr[j] = c[i, j] - s if act[i, jp] else c[i, j]
        # face jf between cells jf - 1 and jf (face 0: nx - 1 and 0), from the face values of
        # both (the limiters are symmetric: one slope serves a cell on either side)
        if hasx:
            f0 = 0 if periodic else a + 1
            for k in range(b - f0):
                jf = f0 + k
                l = jf - 1 if jf > 0 else nx - 1
                F, K, Wv = Fx[i, jf], Kx[i, jf], Wx[i, jf]
                flux = F * (cl[l] if F > 0.0 else cr[jf]) - K * (c[i, jf] - c[i, l])
                fx[jf] = flux + _xperc(cl[l], cr[jf], Wv) if Wv != 0.0 else flux
                ox[jf] = not (F == 0.0 and K == 0.0 and Wv == 0.0)
        else:
            for k in range(b - a - 1):
                jf = a + 1 + k
                F, K = Fx[i, jf], Kx[i, jf]
                fx[jf] = F * (cl[jf - 1] if F > 0.0 else cr[jf]) - K * (c[i, jf] - c[i, jf - 1])
                ox[jf] = not (F == 0.0 and K == 0.0)
            if periodic:
                F, K = Fx[i, 0], Kx[i, 0]
                fx[0] = F * (cl[nx - 1] if F > 0.0 else cr[0]) - K * (c[i, 0] - c[i, nx - 1])
                ox[0] = not (F == 0.0 and K == 0.0)
        if periodic:
            fx[nx], ox[nx] = fx[0], ox[0]
        else:  # the faces at the span's ends (the grid's edges for a full span) are closed
            ox[a] = ox[b] = False
        last = nx - 1 if periodic else b
        for k in range(last - a):
            j = a + k
            d = -sink[i, j] * c[i, j] if hass else 0.0
            d = d + fx[j] if ox[j] else d
            dq[i, j] = d - fx[j + 1] if ox[j + 1] else d
        if periodic:  # its right face is face 0, the first of the row
            d = -sink[i, nx - 1] * c[i, nx - 1] if hass else 0.0
            d = d - fx[0] if ox[0] else d
            dq[i, nx - 1] = d + fx[nx - 1] if ox[nx - 1] else d
        r = i & 1
        for k in range(b - a):
            j = a + k
            cb[r, j] = ca[j] = c[i, j]
        if mus and 1 <= i < ny - 1:
            if b > a:
                _half_slopes(hs, c, i - 1, a, i, a, i + 1, a, b - a, lim)
            for k in range(b - a):
                j = a + k
                cb[r, j] = c[i, j] + hs[k] if act[i - 1, j] else c[i, j]
                ca[j] = c[i, j] - hs[k] if act[i + 1, j] else c[i, j]
        if i >= 1:  # y-face i between rows i - 1 (below) and i (above), open only in both spans
            y0 = max(lo[i - 1], a)
            for k in range(min(hi[i - 1], b) - y0):
                j = y0 + k
                F, K, W = Fy[i, j], Ky[i, j], Wy[i, j]
                bf = cb[1 - r, j]
                perc = W * ca[j] * (1.0 - bf) if W > 0.0 else 0.0
                flux = F * (bf if F > 0.0 else ca[j]) - K * (c[i, j] - c[i - 1, j]) - perc
                o = not (F == 0.0 and K == 0.0 and W == 0.0)
                dq[i - 1, j] = dq[i - 1, j] - flux if o else dq[i - 1, j]
                dq[i, j] = dq[i, j] + flux if o else dq[i, j]


@njit(cache=True, error_model="numpy")
def fv_step_variable(q, m, act, Fx0, Fy0, Fx1, Fy1, sink0, sink1, Kx, Ky, Wy0, Wy1, Wx0, Wx1,
                     periodic, order, lim, dt, c, dq, q1, m1, c1, mfloor, lo, hi):
    """SSP-RK2 step of fines volume ``q`` and material volume ``m`` with fluxes varying linearly
    from the ``*0`` arrays (start of step) to the ``*1`` arrays (end of step).

    ``dm = -div F - sink``; exchange fluxes (diffusion, percolation) are scaled by the smaller
    fill ``m / V`` of the two cells via ``Kx, Ky, Wy`` (and ``Wx``, ``(0, 0)`` for none) from
    the caller. A cell with ``m <= mfloor`` (emptied) keeps the concentration it last had in
    ``c``, so the last of its material leaves with its own concentration. The face fluxes use
    ``q / m`` clipped to [0, 1]: the update stays conservative (flux form, whatever the face
    values), and a nearly empty cell cannot export an unbounded ``q / m``; the caller restores
    ``0 <= q <= m`` (``cut_cell.redistribute``) and takes the discharged volumes from ``c``,
    ``c1`` (``moving_kernels.discharged``). Steps the row spans ``lo, hi`` only (:func:`fv_rhs`).
    """
    ny, nx = q.shape
    for i in range(ny):
        a = max(lo[i], 0)
        for k in range(hi[i] - a):  # a >= 0, k from 0: see fv_rhs
            j = a + k
            ok = m[i, j] > mfloor[i, j]
            c[i, j] = min(max(q[i, j] / m[i, j], 0.0), 1.0) if ok else c[i, j]
    fv_rhs(c, act, Fx0, Kx, Wx0, Fy0, Ky, Wy0, sink0, periodic, order, lim, lo, hi, dq)
    for i in range(ny):
        a = max(lo[i], 0)
        for k in range(hi[i] - a):  # a >= 0, k from 0: see fv_rhs
            j = a + k
            # the divergence in the order of the NumPy expression it replaced (no allocation)
            div = Fx0[i, j + 1] - Fx0[i, j] + Fy0[i + 1, j] - Fy0[i, j]
            q1[i, j] = q[i, j] + dt * dq[i, j]
            m1[i, j] = m[i, j] - dt * (div + sink0[i, j])
            ok = m1[i, j] > mfloor[i, j]
            c1[i, j] = min(max(q1[i, j] / m1[i, j], 0.0), 1.0) if ok else c[i, j]
    fv_rhs(c1, act, Fx1, Kx, Wx1, Fy1, Ky, Wy1, sink1, periodic, order, lim, lo, hi, dq)
    for i in range(ny):
        a = max(lo[i], 0)
        for k in range(hi[i] - a):  # a >= 0, k from 0: see fv_rhs
            j = a + k
            div = Fx1[i, j + 1] - Fx1[i, j] + Fy1[i + 1, j] - Fy1[i, j]
            q[i, j] = 0.5 * q[i, j] + 0.5 * (q1[i, j] + dt * dq[i, j])
            m[i, j] = 0.5 * m[i, j] + 0.5 * (m1[i, j] - dt * (div + sink1[i, j]))


@njit(cache=True, inline="always", error_model="numpy")
def _xflux(cl, cr, sl, sr, F, K):
    """Net rightward fines transport through an x-face: MUSCL face value from the limited
    slopes ``sl``, ``sr`` of the cells left and right, central diffusion."""
    cf = cl + 0.5 * sl if F > 0.0 else cr - 0.5 * sr
    return F * cf - K * (cr - cl)


@njit(cache=True, inline="always", error_model="numpy")
def _row_at(a0, a1, i, wt, out, o, n):
    """Where row ``i`` of the data at the weight ``wt`` between two samples is: ``(a0, i)``
    when ``wt = 0``, else ``(out, o)`` with ``(1 - wt) a0[i] + wt a1[i]`` written into the first
    ``n`` entries of ``out[o]``."""
    if wt == 0.0:
        return a0, i
    for j in range(n):
        out[o, j] = (1.0 - wt) * a0[i, j] + wt * a1[i, j]
    return out, o


@njit(cache=True, error_model="numpy")
def _fv_rows(i0, i1, cin, mi, out, mo, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0, Wy1, Wx0, Wx1, wt, Kx,
            Ky, invv, periodic, order, lim, h, mode, a, sx, sy, fb, dqx, fy, frow, klo, khi):
    """Row steps ``i0 <= i < i1`` (0 <= i <= ny), in order, of one forward-Euler stage ``cin +
    h L(cin) / V`` on the material cells. Step ``i``: the limited slopes of row ``i``, the
    fluxes of its x-faces and of y-face ``i`` (each once, from the same face values), then the
    update of row ``i - 1``. Returns the reductions over all the steps.

    Row ``k`` of the input is ``cin[k & mi]``, of the output ``out[k & mo]`` (``mi``, ``mo``: -1
    for whole arrays, ``2^n - 1`` for rings of ``2^n`` rows); step ``i`` reads input rows ``i -
    1 .. i + 1`` and writes output row ``i - 1``, so ``out`` may be ``cin`` for rows in order.
    ``mode`` 0: a stage, ``out = cin + h L / V``; 1: the last SSPRK(s,2) stage, ``out = a out +
    (1 - a) (cin + h L / V)`` (``out`` holding the start state); 2: forward Euler in place.
    Modes 1, 2 return ``(max |new - old|, min new, max new)`` over the row's material cells.
    Only rows ``klo <= i - 1 < khi`` are updated (others keep their values, in no reduction).
    Face data are ``(1 - wt) F0 + wt F1`` (``F0`` when ``wt = 0``), interpolated row by row into
    ``frow`` ``(4, nx + 1)``; ``Kx``/``Ky`` hold one row (for every row of faces; applied on
    open faces only) or one per row of faces. ``sy``, ``dqx``, ``fy`` (2 rows each) carry a
    stage's rows to the next row step; ``sx``, ``fb`` (nx + 1) are scratch (``sx`` zero for
    ``order = 1``). ``Wx0``, ``Wx1``: x-face percolation, ``(0, 0)`` for none. Cells sum their
    fluxes left, right, bottom, top as in :func:`fv_rhs`, to the last bit. Inner loops run over
    whole rows from a constant start and select instead of branching (they vectorise), on the
    2-D arrays (a row view costs two atomic reference counts).
    """
    ny, nx = act.shape
    kxi = 1 if Kx.shape[0] > 1 else 0
    kyi = 1 if Ky.shape[0] > 1 else 0
    rate, cmin, cmax = 0.0, np.inf, -np.inf
    hasx = Wx0.shape[0] == ny
    sx2 = sx.reshape((1, sx.shape[0]))
    for i in range(i0, i1):
        r = i & 1
        ii = i & mi
        if i < ny:
            if order == 2:
                # y-slopes of row i, shared by the bottom and the top face of each cell
                if 1 <= i < ny - 1:
                    _slopes(sy, r, 0, cin, (i - 1) & mi, ii, (i + 1) & mi, 0, 0, 0, act, i - 1,
                            i, i + 1, nx, lim)
                else:
                    for j in range(nx):
                        sy[r, j] = 0.0
                _slopes(sx2, 0, 1, cin, ii, ii, ii, 0, 1, 2, act, i, i, i, nx - 2, lim)
                for j in (0, nx - 1):
                    jm = j - 1 if j > 0 else nx - 1
                    jp = j + 1 if j < nx - 1 else 0
                    inner = periodic or (0 < j < nx - 1)
                    if inner and act[i, j] != 0 and act[i, jm] != 0 and act[i, jp] != 0:
                        sx[j] = _limit(cin[ii, j] - cin[ii, jm], cin[ii, jp] - cin[ii, j], lim)
                    else:
                        sx[j] = 0.0
            fxa, fxr = _row_at(Fx0, Fx1, i, wt, frow, 0, nx + 1)
            kr = i * kxi
            # x-face j lies between cells j - 1 and j
            for j in range(1, nx):
                f = _xflux(cin[ii, j - 1], cin[ii, j], sx[j - 1], sx[j], fxa[fxr, j], Kx[kr, j])
                fb[j] = f if ox[i, j] != 0 else 0.0
            f = 0.0
            if periodic and ox[i, 0] != 0:
                f = _xflux(cin[ii, nx - 1], cin[ii, 0], sx[nx - 1], sx[0], fxa[fxr, 0],
                           Kx[kr, 0])
            fb[0] = f
            fb[nx] = f
            if hasx:
                wxa, wxr = _row_at(Wx0, Wx1, i, wt, frow, 3, nx + 1)
                for j in range(nx + 1):
                    W = wxa[wxr, j]
                    if (W == 0.0 or ox[i, j] == 0 or (j == nx and periodic)
                            or (j == 0 and not periodic)):
                        continue
                    jl = j - 1 if j > 0 else nx - 1
                    jr = j if j < nx else 0
                    clf = cin[ii, jl] + 0.5 * sx[jl] if order == 2 else cin[ii, jl]
                    crf = cin[ii, jr] - 0.5 * sx[jr] if order == 2 else cin[ii, jr]
                    fb[j] = fb[j] + _xperc(clf, crf, W)
                fb[nx] = fb[0] if periodic else fb[nx]
            for j in range(nx):
                dqx[r, j] = fb[j] - fb[j + 1]
        if 1 <= i < ny:
            # y-face i lies between rows i - 1 (below) and i (above)
            fya, fyr = _row_at(Fy0, Fy1, i, wt, frow, 1, nx)
            wya, wyr = _row_at(Wy0, Wy1, i, wt, frow, 2, nx)
            kr = i * kyi
            ib = (i - 1) & mi
            for j in range(nx):
                F = fya[fyr, j]
                W = wya[wyr, j]
                cb = cin[ib, j]
                ca = cin[ii, j]
                cbf = cb + 0.5 * sy[1 - r, j] if order == 2 else cb
                caf = ca - 0.5 * sy[r, j] if order == 2 else ca
                cf = cbf if F > 0.0 else caf
                perc = W * caf * (1.0 - cbf) if W > 0.0 else 0.0
                f = F * cf - Ky[kr, j] * (ca - cb) - perc
                fy[r, j] = f if oy[i, j] != 0 else 0.0
        if klo + 1 <= i <= khi:
            # row k = i - 1 has all its fluxes: update it
            k = i - 1
            kk = k & mi
            ko = k & mo
            bot = k >= 1
            top = k + 1 < ny
            if mode == 0:
                for j in range(nx):
                    d = dqx[1 - r, j]
                    if bot:
                        d = d + fy[1 - r, j]
                    if top:
                        d = d - fy[r, j]
                    new = cin[kk, j] + h * d * invv[j]
                    out[ko, j] = new if act[k, j] != 0 else out[ko, j]
            else:
                for j in range(nx):
                    if act[k, j] == 0:
                        continue
                    d = dqx[1 - r, j]
                    if bot:
                        d = d + fy[1 - r, j]
                    if top:
                        d = d - fy[r, j]
                    new = cin[kk, j] + h * d * invv[j]
                    if mode == 1:
                        new = a * out[ko, j] + (1.0 - a) * new
                    dd = abs(new - out[ko, j])
                    if dd > rate or dd != dd:  # a NaN, once seen, stays
                        rate = dd
                    cmin = min(cmin, new)
                    cmax = max(cmax, new)
                    out[ko, j] = new
    return rate, cmin, cmax


@njit(cache=True, error_model="numpy")
def fv_step_fused(c, n, tol, btol, res, rings, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0, Wy1, Wx0,
                  Wx1, wt, Kx, Ky, invv, periodic, order, lim, dt, stages, sx, sy, fb, dqx, fy,
                  frow):
    """Advance ``c`` in place by up to ``n`` steps of forward Euler (``stages = 1``) or of the
    optimal s-stage, second-order strong-stability-preserving Runge-Kutta method SSPRK(s,2)
    (Spiteri & Ruuth 2002, SIAM J. Numer. Anal. 40, 469; s = 2 is Shu & Osher's Heun form):
    s - 1 forward-Euler substeps of ``dt/(s-1)``, then ``c = c0/s + (s-1)/s * (w + dt/(s-1)
    L(w))``, bounded for ``dt <= (s - 1) dt_FE``; each step in one sweep over the rows.

    The stages run as a wavefront: stage ``s`` steps rows ``i - 2 s`` (:func:`_fv_rows`,
    half a ring's rows a call) right after stage ``s - 1`` has produced the rows they read,
    and hands its rows to stage ``s + 1`` through ``rings[s]``, so the face data are read from
    memory once per step and the intermediate stages never leave the cache. ``sy``, ``dqx``,
    ``fy`` hold two rows per stage ``(stages, 2, nx)``; ``rings`` is ``(stages - 1, R, nx)``,
    ``R`` a power of two (``finite_volume.ring_rows``). Stops after a step whose rate is not
    finite or ``<= tol``, or whose bounds leave ``[-btol, 1 + btol]``. Returns the steps taken,
    ``res`` the last one's ``(max |c_new - c_old| / dt, min c_new, max c_new)`` (material cells).
    """
    ny, nx = c.shape
    k, rate, lo, hi = 0, 0.0, 0.0, 0.0
    while k < n:
        if stages == 1:
            d, lo, hi = _fv_rows(0, ny + 1, c, -1, c, -1, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0,
                                 Wy1, Wx0, Wx1, wt, Kx, Ky, invv, periodic, order, lim, dt, 2,
                                 0.0, sx, sy[0], fb, dqx[0], fy[0], frow, 0, ny)
        else:
            d, lo, hi = _sweep(c, c, 0, ny, rings, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0, Wy1,
                               Wx0, Wx1, wt, Kx, Ky, invv, periodic, order, lim, dt, stages, sx,
                               sy, fb, dqx, fy, frow)
        rate = d / dt
        k += 1
        if not (tol < rate < np.inf) or lo < -btol or hi > 1.0 + btol:
            break
    res[0], res[1], res[2] = rate, lo, hi
    return k


@njit(cache=True, error_model="numpy")
def _sweep(c0, c, r0, r1, rings, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0, Wy1, Wx0, Wx1, wt, Kx,
           Ky, invv, periodic, order, lim, dt, stages, sx, sy, fb, dqx, fy, frow):
    """The SSPRK(s,2) wavefront of :func:`fv_step_fused` (``stages >= 2``) for rows ``r0 <= k
    < r1`` of ``c``, the state at the start of the step read from ``c0`` (``c`` itself for the
    whole grid). Stage ``s`` of ``S`` must be right on rows ``r0 - 2 (S - 1 - s)`` to ``r1 + 2
    (S - 1 - s)`` (the MUSCL stencil reaches two rows): it steps those and one more below (the
    slopes of the first face). Returns ``(max |c_new - c_old|, min, max c_new)`` there."""
    ny, nx = c.shape
    h, m, a = dt / (stages - 1), rings.shape[1] - 1, 1.0 / stages
    block = rings.shape[1] // 2
    rate, lo, hi = 0.0, np.inf, -np.inf
    top = stages - 1
    it0 = max(r0 - 2 * top - 1, 0)
    it1 = min(r1 + 2 * top, ny) + 2 * top
    for it in range(it0, it1 + 1, block):
        for s in range(stages):
            a0 = max(r0 - 2 * (top - s), 0)
            b0 = min(r1 + 2 * (top - s), ny)
            # this block's steps of stage s: it - 2 s .. it + block - 1 - 2 s, within its rows
            i0 = max(it - 2 * s, a0 - 1, 0)
            i1 = min(min(it + block - 1, it1) - 2 * s, b0)
            if i1 < i0:
                continue
            cin = c0 if s == 0 else rings[s - 1]
            mi = -1 if s == 0 else m
            if s < top:
                _fv_rows(i0, i1 + 1, cin, mi, rings[s], m, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0,
                         Wy1, Wx0, Wx1, wt, Kx, Ky, invv, periodic, order, lim, h, 0, 0.0, sx,
                         sy[s], fb, dqx[s], fy[s], frow, a0, b0)
            else:
                d, l, u = _fv_rows(i0, i1 + 1, cin, mi, c, -1, act, ox, oy, Fx0, Fx1, Fy0, Fy1,
                                   Wy0, Wy1, Wx0, Wx1, wt, Kx, Ky, invv, periodic, order, lim,
                                   h, 1, a, sx, sy[s], fb, dqx[s], fy[s], frow, r0, r1)
                if d > rate or d != d:  # a NaN, once seen, stays
                    rate = d
                lo = min(lo, l)
                hi = max(hi, u)
    return rate, lo, hi


@njit(cache=True, parallel=True, error_model="numpy")
def fv_step_tiled(c, c0, bounds, rings, act, ox, oy, Fx0, Fx1, Fy0, Fy1, Wy0, Wy1, Wx0, Wx1,
                  wt, Kx, Ky, invv, periodic, order, lim, dt, stages, sx, sy, fb, dqx, fy, frow,
                  res):
    """:func:`fv_step_fused` (``stages >= 2``) on row tiles ``bounds[t] <= k < bounds[t + 1]``
    in parallel (numba threads), each a :func:`_sweep` with its own buffers (those of
    :func:`fv_step_fused` with a leading tile axis; ``res`` ``(tiles, 3)``) reading the start
    state from ``c0`` (a copy made here): each row gets the one-sweep arithmetic, bit for bit."""
    tiles = bounds.shape[0] - 1
    c0[:, :] = c
    for t in prange(tiles):
        d, l, u = _sweep(c0, c, bounds[t], bounds[t + 1], rings[t], act, ox, oy, Fx0, Fx1, Fy0,
                         Fy1, Wy0, Wy1, Wx0, Wx1, wt, Kx, Ky, invv, periodic, order, lim, dt,
                         stages, sx[t], sy[t], fb[t], dqx[t], fy[t], frow[t])
        res[t, 0], res[t, 1], res[t, 2] = d, l, u
    rate, lo, hi = 0.0, np.inf, -np.inf
    for t in range(tiles):
        if res[t, 0] > rate or res[t, 0] != res[t, 0]:
            rate = res[t, 0]
        lo = min(lo, res[t, 1])
        hi = max(hi, res[t, 2])
    return rate / dt, lo, hi
