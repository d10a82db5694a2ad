"""Time marching: :func:`march` advances a scheme's stepper and yields after each step.

:func:`march` is a generator that yields ``(t, steps, rate)`` after each step, landing exactly
on requested stop times; callers decide what to record. It checks every state: a non-finite one,
or one outside [0, 1] for steppers bounded without clipping, raises
:class:`~granseg.errors.StabilityError` naming the likely cause.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import StabilityError

#: Tolerance of the boundedness check of schemes that are bounded without clipping.
BOUNDS_TOL = 1e-9


def _likely_cause(stepper, h: float) -> str:
    limit = getattr(stepper, "dt_limit", np.inf)
    if h > limit * (1 + 1e-12):
        return (f"likely cause: the step dt={h:.3g} s is {h / limit:.3g} times the stability "
                f"limit {limit:.3g} s ({stepper.bound}); use the automatic step")
    return (f"the step dt={h:.3g} s is within the stability limit {limit:.3g} s, so the likely "
            "cause is the input: non-finite or extreme velocities, D or S in the flow problem")


#: Most steps a stepper with ``multistep`` takes in one call between two yields of :func:`march`.
CHUNK = 256


def _full_steps(t: float, dt: float, target: float, t_end: float, cap: int) -> list[float]:
    """The times after each of the next steps of :func:`march` from ``t`` that take the whole
    ``dt`` towards the same ``target`` (at most ``cap``): march's own tests, step by step."""
    end = t_end - 1e-12 * max(1.0, abs(t_end))
    ts = []
    while len(ts) < cap and t < end:
        if dt >= target - t or target - (t + dt) < 1e-9 * dt:
            break  # this step is shortened to land on the target
        t = t + dt
        ts.append(t)
        if target <= t + 1e-12 * max(1.0, abs(t)):
            break  # the next step aims at the next stop
    return ts


def march(stepper, c: np.ndarray, *, t0: float, t_end: float, dt: float, stops,
          rate_stop: float | None = None):
    """Advance ``c`` in place from ``t0`` to ``t_end`` with steps of at most ``dt`` (s).

    Steps are shortened to land exactly on each time in ``stops`` (sorted). Yields
    ``(t, steps, rate)`` after every step, ``rate = max |dc/dt|`` (1/s). A non-finite state
    raises :class:`StabilityError`, and so does, for steppers with ``check_bounds`` (schemes
    bounded without clipping), a concentration outside ``[0, 1]`` by more than
    :data:`BOUNDS_TOL`; both messages name the likely cause (a step above the stability limit,
    or the input).

    A stepper whose ``multistep`` is true takes runs of whole steps towards the same stop in
    one call (``stepper.steps``, up to :data:`CHUNK`; the same bits as step by step), and only
    the last step of a run is yielded: the run stops early after a step that is non-finite,
    out of bounds or, with ``rate_stop``, has ``rate <= rate_stop`` (the step a caller waiting
    for steady state stops at).
    """
    check = getattr(stepper, "check_bounds", False)
    many = getattr(stepper, "multistep", False)
    tol = -1.0 if rate_stop is None else float(rate_stop)
    btol = BOUNDS_TOL if check else np.inf
    t, n = t0, 0
    stops = [float(s) for s in stops if s > t0]
    k = 0
    while t < t_end - 1e-12 * max(1.0, abs(t_end)):
        while k < len(stops) and stops[k] <= t + 1e-12 * max(1.0, abs(t)):
            k += 1
        target = stops[k] if k < len(stops) else t_end
        h = min(dt, target - t)
        if target - (t + h) < 1e-9 * dt:
            h = target - t
        ts = _full_steps(t, dt, target, t_end, CHUNK) if many and h == dt else ()
        if len(ts) > 1:
            j, rate = stepper.steps(c, t, dt, len(ts), tol, btol)
            n += j
            t = ts[j - 1]
        else:
            rate = stepper.step(c, t, h)
            n += 1
            t = target if h == target - t else t + h
        if not math.isfinite(rate):
            raise StabilityError(
                f"non-finite concentration at t={t:.6g} s after {n} steps (dt={h:.3g} s); "
                + _likely_cause(stepper, h)
            )
        if check:
            # a stepper that reports the bounds of its material cells saves two passes over c
            b = getattr(stepper, "last_bounds", None)
            lo, hi = (float(c.min()), float(c.max())) if b is None else b
            if lo < -BOUNDS_TOL or hi > 1 + BOUNDS_TOL:
                raise StabilityError(
                    f"concentration left [0, 1] (min {lo:.3g}, max {hi:.3g}) at t={t:.6g} s "
                    f"after {n} steps; " + _likely_cause(stepper, h)
                )
        yield t, n, rate
