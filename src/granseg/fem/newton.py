"""Newton's method for the Taylor–Hood flow problems, planar (:mod:`granseg.fem.forms`) and
axisymmetric (:mod:`granseg.fem.axisym`): one driver, one report, one sparse linear solve.

A problem gives the driver four things and keeps its kinematics, measure and constraints:

``residual_jacobian(x, jacobian=True) -> (R, J)``
    Full residual vector and (optionally) the exact Jacobian at the state ``x`` (velocity DOFs
    first, then pressure).
``residual_norm(R) -> float``
    The scaled norm of ``R`` over the free DOFs that convergence is measured in.
``newton_step(R, J, shift=None) -> dx``
    The full-length correction ``dx`` solving the constrained system ``(J + shift) dx = -R``.
``pseudo_mass()``
    The mass matrix of the pseudo-transient fallback (only if it is enabled).

The line search is a policy (:class:`LineSearch`):

``"least_bad"``
    Trial steps 1, 1/2, ..., 2**-max_halvings; the first that lowers the residual is taken, and if
    none does, the trial with the lowest residual (the iteration never stops on a stalled line
    search; ``max_iter`` ends it). The drum's steady and implicit solves use it.
``"armijo"``
    Halving until the residual falls by the factor ``1 - c step`` (sufficient decrease); below
    ``min_step`` the line search has stalled: the iterate is accepted if the residual is below
    ``loose_tol`` and the full correction moves no velocity by more than ``step_tol`` times the
    largest speed (``report.criterion = "increment"``), else the iteration falls back on
    pseudo-transient continuation (if ``pseudo_time`` is given) or fails. The hoppers use it.

Pseudo-transient continuation solves ``(J + M / dtau) dx = -R`` from ``dtau = pseudo_time`` (s),
growing ``dtau`` with the residual decrease (switched evolution relaxation, clipped to
[0.5, 5] per step) and cutting it by 4 on a rejected step; it tends to Newton's method as
``dtau -> inf``. Rejected pseudo steps and a stalled line search count toward ``max_iter``.

Convergence: the scaled residual at or below ``tol``. Failure raises
:class:`granseg.errors.ConvergenceError` carrying the residual history (``.history``) and the
report (``.result``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConvergenceError, ParameterError

POLICIES = ("least_bad", "armijo")


@dataclass(frozen=True)
class LineSearch:
    """Line-search policy of :func:`newton` (see the module docstring)."""

    policy: str = "armijo"
    max_halvings: int = 8  # least_bad: trial steps down to 2**-max_halvings
    sufficient_decrease: float = 1e-4  # armijo: c in rn < (1 - c step) res
    min_step: float = 1e-4  # armijo: below it the line search has stalled

    def __post_init__(self):
        if self.policy not in POLICIES:
            raise ParameterError(f"line search policy must be one of {POLICIES}, "
                                 f"got {self.policy!r}")


@dataclass
class NewtonReport:
    """Record of a Newton solve: scaled residuals (one per iterate), steps and the last state.

    ``steps`` holds the accepted line-search step of each Newton iterate, the stalled step that
    switched to pseudo-time, ``dtau`` (s) of each accepted pseudo step and ``-dtau`` of each
    rejected one.
    """

    residuals: list[float] = field(default_factory=list)
    steps: list[float] = field(default_factory=list)
    state: np.ndarray | None = None  # the last accepted iterate (kept for diagnosis on failure)
    criterion: str = "residual"  # which criterion ended the iteration
    last_update: float = float("nan")  # relative size of the last rejected Newton correction
    progress: object = None  # a granseg.progress.Progress hearing each iterate
    seconds: float = 0.0
    nu: int | None = None  # number of velocity DOFs: splits ``state`` into ``u`` and ``p``

    def record(self, res: float, tol: float) -> None:
        """Append a residual; report the way from the first residual down to ``tol`` (log
        scale) as the fraction done."""
        self.residuals.append(float(res))
        if self.progress is not None:
            r0 = self.residuals[0]
            way = np.log(r0 / tol) if r0 > tol else 1.0
            f = np.clip(np.log(r0 / max(res, 1e-300)) / way, 0.0, 1.0) if r0 > tol else 1.0
            self.progress(float(f), f"Newton iterate {self.iterations}: residual {res:.2e}")

    @property
    def iterations(self) -> int:
        """Accepted iterates."""
        return max(len(self.residuals) - 1, 0)

    @property
    def history(self) -> list[float]:
        return self.residuals

    @property
    def u(self) -> np.ndarray:
        """Velocity DOFs of ``state``."""
        return self.state[: self.nu]

    @property
    def p(self) -> np.ndarray:
        """Pressure DOFs of ``state``."""
        return self.state[self.nu:]


def newton(problem, x, *, tol: float, max_iter: int, line_search: LineSearch,
           pseudo_time: float | None = None, step_tol: float = 1e-6, loose_tol: float = 1e-3,
           report: NewtonReport | None = None, raise_on_failure: bool = True,
           verbose: bool = False):
    """Newton's method on ``problem`` from the state ``x`` (see the module docstring).

    Returns
    -------
    x : ndarray
        The final state.
    report : NewtonReport
    """
    t0 = time.perf_counter()
    rep = report if report is not None else NewtonReport()
    rep.nu = problem.nu
    R, J = problem.residual_jacobian(x)
    res = problem.residual_norm(R)
    rep.record(res, tol)
    if not np.isfinite(res):
        raise _failure(f"Newton start residual not finite ({res!r}; likely cause: a non-finite "
                       f"initial velocity or pressure)", rep)
    dtau = None  # None: Newton with line search; a number: pseudo-time step (s)
    mass = None
    it = 0
    increment = False  # converged in the increment norm
    while res > tol and it < max_iter:
        it += 1
        if dtau is None:
            dx = problem.newton_step(R, J)
            if line_search.policy == "least_bad":
                if not np.all(np.isfinite(dx)):
                    raise _failure(
                        f"Newton step not finite at iteration {it} (singular or non-finite "
                        f"Jacobian; likely cause: a non-finite state or a vanishing viscosity)",
                        rep)
                step = _least_bad(problem, x, dx, res, line_search.max_halvings)
            else:
                step = _armijo(problem, x, dx, res, line_search)
                if step < line_search.min_step:
                    rep.steps.append(step)
                    du = np.max(np.abs(dx[: problem.nu]))
                    umax = float(np.max(np.abs(x[: problem.nu])))
                    rep.last_update = du / umax if umax > 0 else float("inf")
                    if res < loose_tol and du < step_tol * umax:
                        # the residual cannot be reduced further along the Newton direction,
                        # but that correction no longer changes the velocity: converged in the
                        # increment norm
                        rep.criterion = "increment"
                        increment = True
                        break
                    if pseudo_time is None:
                        raise _failure(f"Newton line search failed at residual {res:.3e}", rep)
                    dtau = float(pseudo_time)
                    mass = problem.pseudo_mass()
                    continue
            rep.steps.append(step)
            xn = x + step * dx
        else:
            xn = x + problem.newton_step(R, J, shift=mass / dtau)
            rn = problem.residual_norm(problem.residual_jacobian(xn, jacobian=False)[0])
            if not (np.isfinite(rn) and rn < res):
                dtau *= 0.25
                rep.steps.append(-dtau)
                continue
            dtau *= float(np.clip(res / rn, 0.5, 5.0))
            rep.steps.append(dtau)
        x = xn
        rep.state = x
        R, J = problem.residual_jacobian(x)
        res = problem.residual_norm(R)
        rep.record(res, tol)
        if not np.isfinite(res):
            raise _failure(f"Newton residual not finite at iteration {it} (likely cause: the "
                           f"state overflowed; try a larger regularisation or viscosity floor)",
                           rep)
        if verbose:
            print(f"  newton {it}: residual {res:.3e} step {rep.steps[-1]:g}")
    rep.seconds = time.perf_counter() - t0
    if res <= tol or increment or not raise_on_failure:
        rep.state = x
        return x, rep
    raise _failure(f"Newton did not reach residual {tol:.1e} in {max_iter} iterations", rep)


def _trial(problem, x, dx, step):
    return problem.residual_norm(problem.residual_jacobian(x + step * dx, jacobian=False)[0])


def _least_bad(problem, x, dx, res, max_halvings):
    """The first halving step that lowers the residual, else the one with the lowest."""
    step = 1.0
    best = None
    for _ in range(max_halvings + 1):
        rn = _trial(problem, x, dx, step)
        if best is None or rn < best[0]:
            best = (rn, step)
        if rn < res:
            break
        step *= 0.5
    return best[1]


def _armijo(problem, x, dx, res, ls):
    """Halving step with sufficient decrease; a step below ``ls.min_step`` means a stall."""
    step = 1.0
    while True:
        rn = _trial(problem, x, dx, step)
        if np.isfinite(rn) and rn < (1.0 - ls.sufficient_decrease * step) * res:
            return step
        step *= 0.5
        if step < ls.min_step:
            return step


def _failure(message: str, rep: NewtonReport) -> ConvergenceError:
    err = ConvergenceError(f"{message}; residual history {format_history(rep.residuals)}")
    err.history = rep.residuals
    err.result = rep
    return err


def continuation_levels(start: float, final: float, ratio: float) -> list[float]:
    """Continuation schedule ``start, start / ratio, start / ratio**2, ...`` while a level stays
    above ``final`` by more than 1e-4 relative, then ``final`` itself; ``[final]`` if ``start``
    is not above it. The drum lowers its regularisation and viscosity floor by ``sqrt(10)``
    per level, the hoppers their regularisation by 2."""
    if not ratio > 1.0:
        raise ParameterError(f"continuation ratio must be > 1, got {ratio!r}")
    if not start > final * 1.0001:
        return [float(final)]
    levels = [start]
    while levels[-1] / ratio > final * 1.0001:
        levels.append(levels[-1] / ratio)
    return levels + [float(final)]


class _PatternSolver:
    """PARDISO that keeps its analysis while the sparsity pattern stays the same.

    PARDISO's analysis (phase 11: scaling and matching, the fill-reducing ordering, the symbolic
    factorisation) is about four fifths of a fresh solve of a hopper's Taylor-Hood system
    (47 of 60 ms at 5.7k DOF). The Newton iterations of one stage, and the drum's iterations and
    continuation levels on one mesh, assemble matrices of one pattern: the first of a pattern is
    analysed, every later one only factorised and solved (phases 23). The first solve of a
    pattern is the fresh solve, bit for bit; later ones use the first's matching and ordering
    (values of a nearby Newton iterate), which moves a solution at round-off (1e-13 relative).
    Uses pypardiso's low-level call (pinned in environment.lock).
    """

    def __init__(self):
        self.solver = None
        self.pattern = None

    def __call__(self, A, b):
        if self.solver is None:
            from ..sparse import new_pardiso

            self.solver = new_pardiso()
        s = self.solver
        A = A.tocsr()
        s._check_A(A)  # sorted indices, no empty row, float64
        b = s._check_b(A, b)
        p = self.pattern
        if p is None or p[0] != A.shape or not (np.array_equal(p[1], A.indptr)
                                                and np.array_equal(p[2], A.indices)):
            s.set_phase(11)
            s._call_pardiso(A, b)
            self.pattern = (A.shape, A.indptr.copy(), A.indices.copy())
        s.set_phase(23)
        return s._call_pardiso(A, b)


_pattern_solver = _PatternSolver()


def solve_sparse(A, b):
    """Direct sparse solve: PARDISO (pypardiso), its analysis kept while the pattern is
    unchanged (:class:`_PatternSolver`), or SuperLU on CSC without pypardiso."""
    from ..sparse import import_pypardiso

    try:
        import_pypardiso()
    except ImportError:  # pragma: no cover - pypardiso is part of the locked environment
        import scipy.sparse.linalg as spla

        return spla.spsolve(A.tocsc(), b)
    return _pattern_solver(A, b)


def format_history(history) -> str:
    """Residual history as a short printable list."""
    return "[" + ", ".join(f"{h:.2e}" for h in history) + "]"
