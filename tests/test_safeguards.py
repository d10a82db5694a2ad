"""Safeguards found necessary by the stability map: each stops a bad run with a specific message."""

import numpy as np
import pytest

from granseg.ads import schemes, solve
from granseg.ads.problem import build_problem
from granseg.ads.solver import as_flow, initial_state
from granseg.ads.stepping import march
from granseg.errors import ConvergenceError, StabilityError
from granseg.flows import analytic

COEF = {"diffusivity": 16.1e-6, "percolation_length": 0.29e-3, "initial_fines": 0.5}


def _stepper(scheme="muscl-vanleer", n=24):
    flow = as_flow(analytic.lens_drum(radius=0.075, delta0=14.8e-3, omega=0.75, nx=n, ny=n))
    sch = schemes.get(scheme)
    problem, _ = build_problem(flow, D=COEF["diffusivity"], S=COEF["percolation_length"],
                               shear="dvx_dy", threshold=0.5, project=sch.uses_projection)
    c, _ = initial_state(COEF["initial_fines"], flow, problem.active)
    return sch.prepare(problem), c, flow


def test_step_above_limit_leaving_bounds_names_the_step():
    """Marching the bounded FV scheme at 3x its limit leaves [0, 1]; the check stops it and
    names the step as the likely cause."""
    stepper, c, _ = _stepper()
    with pytest.raises(StabilityError, match=r"left \[0, 1\].*3 times the stability limit"):
        for _ in march(stepper, c, t0=0.0, t_end=2.0, dt=3.0 * stepper.dt_limit, stops=[]):
            pass


def test_bounds_check_is_quiet_within_the_limit():
    stepper, c, _ = _stepper()
    steps = list(march(stepper, c, t0=0.0, t_end=0.5, dt=0.9 * stepper.dt_limit, stops=[]))
    assert steps and 0.0 <= c.min() and c.max() <= 1.0


def test_non_finite_state_within_the_limit_blames_the_input():
    """A non-finite coefficient (here the face volume fluxes of the flow) gives a non-finite
    state; the step being within the limit, the message points at the input."""
    stepper, c, _ = _stepper()
    stepper.p.Fx[...] = np.nan
    with pytest.raises(StabilityError, match="non-finite concentration.*cause is the input"):
        for _ in march(stepper, c, t0=0.0, t_end=0.1, dt=0.5 * stepper.dt_limit, stops=[]):
            pass


def test_fixed_step_above_limit_is_rejected_by_solve():
    flow = analytic.lens_drum(radius=0.075, delta0=14.8e-3, omega=0.75, nx=16, ny=16)
    limit = solve(flow, t_end=1e-6, **COEF).attrs["dt_limit_s"]
    with pytest.raises(StabilityError, match="exceeds the stability limit"):
        solve(flow, t_end=1.0, dt=1.1 * limit, **COEF)


def test_paper_scheme_records_its_clipping():
    """The Gray-Thornton shocks (D = 0) need clipping in the paper's scheme; the count is
    recorded, and absent for the default scheme, which needs none."""
    flow = analytic.sheared_layer(height=0.01, length=0.01 / 32, shear_rate=10.0, nx=2, ny=32)
    kw = dict(diffusivity=0.0, percolation_length=0.5e-3, initial_fines=0.3, t_end=0.8)
    lw = solve(flow, scheme="liu-lax-wendroff", **kw).attrs
    assert lw["clipped_nodes_below_0"] + lw["clipped_nodes_above_1"] > 0
    assert lw["clipped_steps"] > 0
    assert "clipped_nodes_below_0" not in solve(flow, **kw).attrs


def test_newton_non_finite_start_is_an_error_with_history():
    """Newton started from a non-finite state stops at once (it used to report convergence)."""
    from granseg.fem import drum as fd
    from granseg.fem.drum import solve as fd_solve

    p = fd.DrumParameters(size_surface=0.015, regularisation=1.0)
    dm, pr = fd_solve._build(p, fd.initial_surface(p), 1.0)
    u, pp = fd_solve._initial_state(p, dm, pr)
    u = u.copy()
    u[pr.free[: pr.nu]] = np.nan
    with pytest.raises(ConvergenceError, match="not finite.*residual history") as info:
        pr.newton(u, pp, tol=1e-8, max_iter=5, u_scale=0.056)
    assert len(info.value.history) >= 1
