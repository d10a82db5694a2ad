"""Steady states by implicit pseudo-transient continuation (defect correction).

For a steady flow field the steady state of a finite-volume scheme solves ``R(c) = 0``, where
``R`` is the scheme's spatial residual (fines volume rate per cell, :func:`fv_kernels.fv_rhs`). A
closed vessel has a one-parameter family of such states, fixed by the total amount of fines.
Each iteration solves

    (diag(m) / dtau - J1(c)) delta = R(c),        c <- c + theta delta

with ``J1`` the Jacobian of the *first-order* (upwind, two-point percolation, central diffusion)
residual, a sparse 5-point matrix factorised by SuperLU (defect correction: the converged state
is the steady state of the scheme's own, second-order residual). Every column of ``J1`` sums to
zero (each face flux enters its two cells with opposite signs) and ``dtau`` is uniform, so
``sum m delta = sum R = 0``: the amounts of fines and large particles are conserved at every
iteration (the linear solver's round-off in ``sum m delta`` is removed with weights
``c (1 - c)``). ``theta <= 1`` is one number per iteration chosen so that ``c`` stays within
[0, 1] (no clipping). ``dtau`` starts at ``DTAU0`` explicit stability limits and follows
switched evolution relaxation, ``dtau <- dtau min(2, |R|_prev / |R|)`` (Mulder & van Leer 1985,
J. Comput. Phys. 59, 232). Iterations stop when ``max |R / m|`` (the same max norm of ``dc/dt``
as the explicit ``steady_tol``) falls to the tolerance.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import ConvergenceError, ParameterError
from . import fv_kernels

#: Initial pseudo-time step in explicit stability limits.
DTAU0 = 100.0
#: Largest number of iterations.
MAX_ITER = 300


def jacobian(stepper, c: np.ndarray) -> sp.csc_matrix:
    """Jacobian of the first-order residual at ``c`` on the material cells (volume/s)."""
    p = stepper.p
    g = p.grid
    ny, nx = g.shape
    idx = np.full(g.shape, -1)
    idx[p.active] = np.arange(int(p.active.sum()))
    Fx, Fy, Wy, Kx, Ky = p.Fx[0], p.Fy[0], stepper.Wy[0], stepper.Kx, stepper.Ky
    rows, cols, vals = [], [], []

    def add(L, R, dL, dR):
        """A flux from cell L to cell R with derivatives dL, dR by c_L, c_R."""
        rows.extend([L, L, R, R])
        cols.extend([L, R, L, R])
        vals.extend([-dL, -dR, dL, dR])

    jf = np.arange(0, nx) if g.periodic_x else np.arange(1, nx)
    I, J = np.meshgrid(np.arange(ny), jf, indexing="ij")
    L, R = idx[I, (J - 1) % nx], idx[I, J]
    F, K = Fx[I, J], Kx[I, J]
    keep = (L >= 0) & (R >= 0) & ((F != 0) | (K != 0))
    add(L[keep], R[keep], (np.maximum(F, 0) + K)[keep], (np.minimum(F, 0) - K)[keep])
    I, J = np.meshgrid(np.arange(1, ny), np.arange(nx), indexing="ij")
    B, A = idx[I - 1, J], idx[I, J]
    F, K, W = Fy[I, J], Ky[I, J], Wy[I, J]
    ca, cb = c[I, J], c[I - 1, J]
    keep = (A >= 0) & (B >= 0) & ((F != 0) | (K != 0) | (W != 0))
    # upward flux F c_up - K (c_a - c_b) - W c_a (1 - c_b)
    add(B[keep], A[keep], (np.maximum(F, 0) + K + W * ca)[keep],
        (np.minimum(F, 0) - K - W * (1 - cb))[keep])
    Wx = getattr(stepper, "Wx", None)
    if Wx is not None:  # signed x-face percolation W c_donor (1 - c_receiver) (first order)
        I, J = np.meshgrid(np.arange(ny), jf, indexing="ij")
        L, R = idx[I, (J - 1) % nx], idx[I, J]
        W = Wx[0][I, J]
        cl, cr = c[I, (J - 1) % nx], c[I, J]
        keep = (L >= 0) & (R >= 0) & (W != 0)
        pos = W > 0
        dL = np.where(pos, W * (1 - cr), -W * cr)
        dR = np.where(pos, -W * cl, W * (1 - cl))
        add(L[keep], R[keep], dL[keep], dR[keep])
    n = int(p.active.sum())
    return sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsc()


def residual(stepper, c: np.ndarray, out: np.ndarray) -> np.ndarray:
    """The scheme's spatial residual (fines volume rate per cell) at ``c``, into ``out``."""
    p, s = stepper.p, stepper.scheme
    wx = stepper.no_wx if stepper.Wx is None else stepper.Wx[0]
    fv_kernels.fv_rhs(c, stepper.act, p.Fx[0], stepper.Kx, wx, p.Fy[0], stepper.Ky, stepper.Wy[0],
                   stepper.no_sink, p.grid.periodic_x, s.order, s.lim,
                   np.zeros(c.shape[0], np.int64),
                   np.full(c.shape[0], c.shape[1], np.int64), out)  # all columns
    return out


def pseudo_transient(stepper, c: np.ndarray, *, tol: float, progress=None) -> dict:
    """Drive ``c`` (in place) to the steady state of ``stepper``'s scheme; see module docstring.

    Returns ``{"iterations", "rate", "history"}`` (rates in 1/s). Raises
    :class:`ConvergenceError` with the residual history if ``MAX_ITER`` iterations do not reach
    ``tol``.
    """
    p = stepper.p
    if p.transient or getattr(stepper, "discharged_m", None) is not None:
        raise ParameterError("the implicit steady solver needs a steady flow field (one sample)")
    act = p.active
    m = p.grid.V[act]
    work = np.empty(p.grid.shape)
    dtau = DTAU0 * stepper.dt_limit
    history = []
    for it in range(MAX_ITER + 1):
        R = residual(stepper, c, work)[act]
        rate = float(np.max(np.abs(R / m), initial=0.0))
        if not np.isfinite(rate):
            raise ConvergenceError(f"implicit steady solve: non-finite residual at iteration {it}")
        history.append(rate)
        if progress is not None:
            progress(it, rate)
        if rate <= tol:
            return {"iterations": it, "rate": rate, "history": history}
        if it == MAX_ITER:
            break
        if it > 0:
            dtau *= min(2.0, history[-2] / rate)
        A = (sp.diags(m / dtau) - jacobian(stepper, c)).tocsc()
        delta = spla.splu(A).solve(R)
        delta[np.abs(delta) < 1e-15] = 0.0  # round-off must not pin theta at a bound
        ca = c[act]
        # the linear solve's round-off (large dtau, r-weighted volumes) would let the total drift:
        # remove sum m delta with weights c (1 - c), which vanish at the bounds 0 and 1
        w = ca * (1.0 - ca)
        mw = float(np.sum(m * w))
        if mw > 0:
            delta -= w * (float(np.sum(m * delta)) / mw)
        with np.errstate(divide="ignore", invalid="ignore"):
            room = np.where(delta > 0, (1.0 - ca) / delta, np.where(delta < 0, -ca / delta, np.inf))
        theta = min(1.0, 0.95 * float(np.min(room, initial=np.inf)))
        c[act] = ca + theta * delta
    tail = ", ".join(f"{r:.3g}" for r in history[-5:])
    raise ConvergenceError(
        f"implicit steady solve did not reach max|dc/dt| <= {tol:g} 1/s in {MAX_ITER} "
        f"iterations (last rates: {tail} 1/s)"
    )
