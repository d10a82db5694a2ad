"""Shared test oracles."""

import numpy as np
import pytest


@pytest.fixture
def reference_step():
    """The plain finite-volume step the fused kernels (``fv_kernels.fv_step_fused``,
    ``fv_step_tiled``) agree with bit for bit: ``fv_kernels.fv_rhs`` per stage and a NumPy
    update of the material cells, forward Euler (``stages = 1``) or SSPRK(s,2) (s - 1 Euler
    substeps of ``dt / (s - 1)``, then ``c0 / s + (s - 1) / s (w + dt / (s - 1) L(w))``).
    ``step(c, invm, act, Fx, Kx, Wx, Fy, Ky, Wy, sink, periodic, order, lim, dt, stages)``
    advances ``c`` in place and returns ``max |c_new - c_old| / dt`` over the material cells."""
    from granseg.ads import fv_kernels, moving_kernels

    def step(c, invm, act, Fx, Kx, Wx, Fy, Ky, Wy, sink, periodic, order, lim, dt, stages):
        h = dt if stages == 1 else dt / (stages - 1)
        on = act != 0
        c0, c1, dq = c.copy(), c.copy(), np.empty_like(c)
        spans = moving_kernels.full_spans(*c.shape)
        for _ in range(max(stages - 1, 1)):
            fv_kernels.fv_rhs(c1, act, Fx, Kx, Wx, Fy, Ky, Wy, sink, periodic, order, lim,
                              *spans, dq)
            c1[on] += h * dq[on] * invm[on]
        new = c1
        if stages >= 2:
            fv_kernels.fv_rhs(c1, act, Fx, Kx, Wx, Fy, Ky, Wy, sink, periodic, order, lim,
                              *spans, dq)
            a = 1.0 / stages
            new = a * c0 + (1.0 - a) * (c1 + h * dq * invm)
        c[on] = new[on]
        return float(np.abs(new - c0)[on].max(initial=0.0)) / dt

    return step
