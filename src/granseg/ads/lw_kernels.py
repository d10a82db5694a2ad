"""Compiled (numba, single-thread) update of the paper's Lax-Wendroff scheme, eq. (6).

:func:`lw_step` and :func:`lw_step_counted` (which also counts the clipped nodes); the plain
NumPy form with the same algebra is :mod:`granseg.ads.lw_numpy`. Every compiled function here
calls only compiled functions of this module (see :mod:`granseg.ads.fv_kernels` on numba's
cache).
"""

from __future__ import annotations

from numba import njit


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
