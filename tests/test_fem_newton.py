"""The shared Newton driver, continuation schedule, positive part and mesh-to-mesh transfer."""

import numpy as np
import pytest
import scipy.sparse as sp

from granseg.errors import ConvergenceError, ParameterError
from granseg.fem import export, rheology
from granseg.fem.newton import LineSearch, NewtonReport, continuation_levels, newton, solve_sparse


class _Scalar:
    """R(x) = atan(x) - c (Newton overshoots from far away), one 'velocity' DOF, no pressure."""

    nu = 1

    def __init__(self, c=0.5):
        self.c = c

    def residual_jacobian(self, x, jacobian=True):
        R = np.arctan(x) - self.c
        J = sp.csr_matrix(np.diag(1.0 / (1.0 + x**2))) if jacobian else None
        return R, J

    def residual_norm(self, R):
        return float(np.linalg.norm(R))

    def newton_step(self, R, J, shift=None):
        A = J if shift is None else J + shift
        return solve_sparse(A.tocsr(), -R)

    def pseudo_mass(self):
        return sp.identity(1, format="csr")


@pytest.mark.parametrize("policy", ["least_bad", "armijo"])
def test_newton_converges_quadratically_from_far(policy):
    """From x0 = 10 the full step overshoots (atan is flat); both line searches recover and the
    last iterates converge quadratically to tan(c)."""
    x, rep = newton(_Scalar(), np.array([10.0]), tol=1e-13, max_iter=40,
                    line_search=LineSearch(policy))
    assert x[0] == pytest.approx(np.tan(0.5), rel=1e-12)
    r = rep.residuals
    assert r[-1] <= 1e-13 and rep.criterion == "residual"
    assert r[-2] < 1e-4 and r[-1] < max(10 * r[-2] ** 2, 1e-15)
    assert rep.u[0] == x[0] and rep.p.size == 0 and rep.iterations == len(r) - 1


def test_least_bad_takes_the_lowest_trial_when_none_decreases():
    """A problem whose residual rises along the Newton direction: the least-bad policy still
    steps (the smallest trial, lowest residual), Armijo without fallback fails."""

    class Up(_Scalar):
        def newton_step(self, R, J, shift=None):
            return np.array([1.0])  # a wrong direction: |atan(x) - c| grows for x > tan c

    x0 = np.array([1.0])
    x, rep = newton(Up(), x0, tol=1e-12, max_iter=1, raise_on_failure=False,
                    line_search=LineSearch("least_bad", max_halvings=3))
    assert rep.steps == [0.125] and x[0] == 1.125
    with pytest.raises(ConvergenceError, match="line search failed.*residual history") as info:
        newton(Up(), x0, tol=1e-12, max_iter=5, line_search=LineSearch("armijo"))
    assert len(info.value.history) == 1 and info.value.result.state is None


def test_pseudo_transient_fallback_takes_over_a_stalled_line_search():
    """A stalled Armijo search hands over to pseudo-time steps (dtau > 0) that converge."""

    class Stall(_Scalar):
        def newton_step(self, R, J, shift=None):
            if shift is None:
                return np.array([1e3])  # a useless Newton direction
            return super().newton_step(R, J, shift)

    x, rep = newton(Stall(), np.array([3.0]), tol=1e-10, max_iter=60,
                    line_search=LineSearch("armijo"), pseudo_time=1.0)
    assert x[0] == pytest.approx(np.tan(0.5), rel=1e-9)
    assert rep.steps[0] < 1e-4 and all(s > 0 for s in rep.steps[1:])
    with pytest.raises(ParameterError, match="policy"):
        LineSearch("bogus")


def test_non_finite_start_is_an_error():
    with pytest.raises(ConvergenceError, match="start residual not finite"):
        newton(_Scalar(), np.array([np.nan]), tol=1e-8, max_iter=5,
               line_search=LineSearch("least_bad"), report=NewtonReport())


def _drum_levels(start, final, ratio):
    """The drum's schedule before the shared one (kept here to show where they agree)."""
    levels = [start]
    while levels[-1] > final * 1.0001:
        levels.append(max(levels[-1] / ratio, final))
    return levels


def _hopper_levels(final):
    """The hoppers' schedule before the shared one."""
    levels = [1.0]
    while levels[-1] / 2.0 > final * 1.0001:
        levels.append(levels[-1] / 2.0)
    levels.append(final)
    return [lv for lv in levels if lv >= final]


@pytest.mark.parametrize("start, final", [(10.0, 0.03), (1.0, 0.1), (1.0, 0.05), (1.0, 0.03),
                                          (1.0, 0.2), (1.0, 0.5), (1.0, 0.08)])
def test_continuation_levels_equal_the_drum_schedule(start, final):
    """The configured drum schedules (lambda 10 -> 0.03 1/s, eta_min 1 -> the floor, inside the
    calibration's bounds) are the drum's old ones exactly."""
    assert continuation_levels(start, final, np.sqrt(10.0)) == _drum_levels(start, final,
                                                                            np.sqrt(10.0))


@pytest.mark.parametrize("final", [0.01, 0.02, 0.003, 0.3])
def test_continuation_levels_equal_the_hopper_schedule(final):
    assert continuation_levels(1.0, final, 2.0) == _hopper_levels(final)


def test_continuation_levels_end_exactly_at_the_target():
    """Where the old drum rule stopped just above the target (start / final a power of the
    ratio, up to round-off), the shared one ends at the target itself."""
    final = 1.0 / 2.0**5 * (1 - 1e-12)
    assert _drum_levels(1.0, final, 2.0)[-1] != final
    assert continuation_levels(1.0, final, 2.0)[-1] == final
    assert continuation_levels(0.5, 1.0, 2.0) == [1.0]
    with pytest.raises(ParameterError, match="ratio"):
        continuation_levels(1.0, 0.1, 1.0)


def test_softplus_positive_part():
    """The softplus form lies above max(p, 0) by at most s ln 2; derivative checked."""
    p = np.linspace(-50.0, 50.0, 101)
    v, d = rheology.positive_part(p, 0.0, 5.0, form="softplus")
    assert np.all(v >= np.maximum(p, 0.0)) and np.max(v - np.maximum(p, 0.0)) <= 5 * np.log(2)
    h = 1e-6
    fd = (rheology.positive_part(p + h, 0.0, 5.0, "softplus")[0]
          - rheology.positive_part(p - h, 0.0, 5.0, "softplus")[0])
    np.testing.assert_allclose(d, fd / (2 * h), rtol=1e-6)
    with pytest.raises(ParameterError, match="form"):
        rheology.positive_part(p, 0.0, 5.0, form="bogus")
    with pytest.raises(ParameterError, match="dt must be > 0"):
        rheology.check_positive("dt", 0.0)
    assert rheology.check_positive("c", 0.0, allow_zero=True) == 0.0


def test_sampler_linear_inside_nearest_outside():
    """The one mesh-to-mesh transfer: exact for a linear field inside, the nearest point's value
    outside."""
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    snap = export.Snapshot(pts, np.array([[0, 1, 2], [1, 3, 2]]), np.zeros((4, 2)))
    at = export.sampler(snap)
    f = 2.0 * pts[:, 0] - 3.0 * pts[:, 1] + 1.0
    q = np.array([[0.25, 0.6, 1.5], [0.5, 0.2, 1.2]])
    v = at(f, q)
    np.testing.assert_allclose(v[:2], 2.0 * q[0, :2] - 3.0 * q[1, :2] + 1.0, rtol=1e-14)
    assert v[2] == f[3]


def _saddle(n, seed, drop=None):
    """A nonsymmetric saddle-point matrix like a Taylor-Hood Jacobian: a convection-diffusion
    block (n^2 velocity DOFs) and a divergence-like constraint block with a zero diagonal."""
    rng = np.random.default_rng(seed)
    lap = sp.diags([-1.0, -1.0, 4.0, -1.0, -1.0], [-n, -1, 0, 1, n], shape=(n * n, n * n))
    K = (lap + sp.diags(rng.uniform(-0.4, 0.4, n * n - 1), 1)).tocsr()
    B = sp.random(n, n * n, density=0.05, random_state=seed, format="csr")
    B.data[:] = rng.uniform(0.5, 1.5, B.nnz)
    if drop is not None:  # another pattern: one constraint row loses its entries but one
        B = B.tolil()
        B[drop, B.rows[drop][1:]] = 0.0
        B = B.tocsr()
        B.eliminate_zeros()
    A = sp.bmat([[K, B.T], [B, None]], format="csr")
    A.sort_indices()
    return A, rng.standard_normal(A.shape[0])


def test_sparse_solve_keeps_the_analysis_of_a_pattern_only():
    """solve_sparse analyses a pattern once: the first matrix of a pattern gives pypardiso's
    fresh solve bit for bit; a later matrix of that pattern (other values) is solved to
    round-off with the kept analysis; a matrix of another pattern is analysed afresh (its solve
    is again the fresh one, bit for bit: it fails if the analysis of the old pattern is used)."""
    pypardiso = pytest.importorskip("pypardiso")
    from granseg.fem.newton import _PatternSolver

    solve = _PatternSolver()
    A, b = _saddle(12, 1)
    assert np.array_equal(solve(A, b), pypardiso.PyPardisoSolver().solve(A.copy(), b))
    A2, b2 = A.copy(), b[::-1].copy()
    A2.data *= np.random.default_rng(2).uniform(0.5, 2.0, A2.nnz)
    x2 = solve(A2, b2)
    assert np.linalg.norm(A2 @ x2 - b2) <= 1e-12 * np.linalg.norm(b2)
    A3, b3 = _saddle(12, 1, drop=3)
    assert A3.nnz < A.nnz
    assert np.array_equal(solve(A3, b3), pypardiso.PyPardisoSolver().solve(A3.copy(), b3))
    A4, b4 = _saddle(12, 5)  # same shape, other pattern
    assert np.array_equal(solve(A4, b4), pypardiso.PyPardisoSolver().solve(A4.copy(), b4))
