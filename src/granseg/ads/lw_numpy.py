"""Plain-NumPy implementation of the paper's Lax-Wendroff update, eq. (6).

Same arguments and result as :func:`granseg.ads.lw_kernels.lw_step`, written with array slicing
over a one-cell ghost frame (periodic wrap in ``x`` when asked). It is the reference the
benchmark compares the compiled kernels against.
"""

from __future__ import annotations

import numpy as np

#: The framed copy of ``c`` of each shape, written anew by every call (np.pad allocates and
#: costs 36 us on a 128 x 2 layer, where the whole step is some 150 us)
_FRAMES: dict = {}


def _framed(c, periodic):
    """``c`` with a one-cell frame: rows copied outward (np.pad's ``edge``), then columns
    copied outward or wrapped (periodic)."""
    ny, nx = c.shape
    p = _FRAMES.get(c.shape)
    if p is None:
        p = _FRAMES[c.shape] = np.empty((ny + 2, nx + 2))
    p[1:-1, 1:-1] = c
    p[0, 1:-1] = c[0]
    p[-1, 1:-1] = c[-1]
    if periodic:
        p[:, 0], p[:, -1] = p[:, -2], p[:, 1]
    else:
        p[:, 0], p[:, -1] = p[:, 1], p[:, -2]
    return p


def lw_step_numpy(c, interior, nux, nuy, mux, muy, A1, B1, sdt, dy, periodic, bi, bj, si, sj,
                  active, out):
    """Eq. (6) on interior nodes, boundary copy, clipping to [0, 1], into ``out``; max change."""
    p = _framed(c, periodic)
    C = p[1:-1, 1:-1]
    E, W = p[1:-1, 2:], p[1:-1, :-2]
    N, S = p[2:, 1:-1], p[:-2, 1:-1]
    NE, NW, SE, SW = p[2:, 2:], p[2:, :-2], p[:-2, 2:], p[:-2, :-2]
    dx0 = 0.5 * (E - W)
    dy0 = 0.5 * (N - S)
    dxx = E - 2.0 * C + W
    dyy = N - 2.0 * C + S
    dxy = 0.25 * (NE - SE - NW + SW)
    dyc = (N - S) / (2.0 * dy)
    new = (
        C
        - (nux * dx0 - (0.5 * nux * nux + mux) * dxx)
        - (nuy * dy0 - (0.5 * nuy * nuy + muy) * dyy)
        + nux * nuy * dxy
        + sdt * (A1 * (1.0 - C) * C + B1 * (1.0 - 2.0 * C) * dyc)
    )
    out[...] = np.where(interior, new, c)
    out[bi, bj] = out[si, sj]
    np.clip(out, 0.0, 1.0, out=out, where=active)
    return float(np.max(np.abs(out[active] - c[active]), initial=0.0))
