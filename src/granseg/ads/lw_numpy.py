"""Plain-NumPy implementation of the paper's Lax-Wendroff update, eq. (6).

Same arguments and result as :func:`granseg.ads.lw_kernels.lw_step`, written with array slicing
over a one-cell ghost frame (periodic wrap in ``x`` when asked). It is the reference the
benchmark compares the compiled kernels against.
"""

from __future__ import annotations

import numpy as np


def lw_step_numpy(c, interior, nux, nuy, mux, muy, A1, B1, sdt, dy, periodic, bi, bj, si, sj,
                  active, out):
    """Eq. (6) on interior nodes, boundary copy, clipping to [0, 1], into ``out``; max change."""
    if periodic:
        p = np.pad(c, ((1, 1), (0, 0)), mode="edge")
        p = np.concatenate([p[:, -1:], p, p[:, :1]], axis=1)
    else:
        p = np.pad(c, 1, mode="edge")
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
