"""Verification of every ADS scheme against exact solutions.

Cases (each function states its exact solution):

* :func:`steady_logistic` - steady segregation-diffusion balance in a closed sheared layer.
* :func:`gray_thornton` - the time-dependent Gray-Thornton shocks in a closed layer with D = 0.
* :func:`closed_vessel` - conservation of each species to round-off (planar lens drum and an
  axisymmetric sheared cylinder), and preservation of a constant state in a projected field.
* :func:`rotating_blob` - a discontinuous blob in solid-body rotation returns after one turn and
  stays in [0, 1].
* :func:`emptying_vessel` - discharge through outlet cells of a draining column.
* ``steady-logistic-implicit`` - the logistic profile found by the implicit steady solver.

Cases with a spatially varying diffusivity ``D(x)`` (:data:`FIELD_CASES`, run by
:func:`run_field_cases` for the finite-volume schemes; the paper's scheme takes a constant ``D``):

* :func:`steady_logistic_field` - the steady segregation-diffusion balance with ``D(y)``, whose
  exact profile follows from the logit of ``c`` (explicit and implicit steady solvers).
* :func:`closed_vessel` with ``d_jump`` - conservation to round-off, boundedness and a preserved
  uniform state with a discontinuous ``D`` field (planar drum, axisymmetric cylinder).

:func:`run_cases` runs them all for every scheme in :data:`~granseg.ads.SCHEMES` and returns rows
``scheme, case, grid, error, observed_order, mass_error, wall_time_s, cpu_time_s`` (plus
``min_c``, ``max_c`` and ``note``); ``observed_order`` is the slope of a least-squares fit of
``log(error)`` against ``log(1/h)`` over all grids of the case.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import ParameterError
from ..flows import analytic
from ..progress import members, report
from . import schemes as _schemes
from .solver import solve

#: Parameters of the layer cases (SI): thickness, shear rate, S, D, mean fines fraction.
LAYER = {"h": 0.01, "gamma": 10.0, "S": 0.5e-3, "D": 1.0e-5, "c0": 0.3}


def _logistic_cell_average(z0, z1, Pe, A):
    """Cell average of ``1 / (1 + A exp(Pe z))`` over ``[z0, z1]`` (exact antiderivative)."""

    def F(z):
        return z - np.logaddexp(0.0, np.log(A) + Pe * z) / Pe

    return (F(z1) - F(z0)) / (z1 - z0)


def steady_logistic(scheme: str, ny: int, *, t_end: float = 40.0, steady_tol: float = 1e-9,
                    steady_solver: str = "explicit", progress=None, **layer) -> dict:
    """Steady profile in a closed layer in uniform shear, no normal flow.

    Exact solution (facts sheet Sec. 3): ``c(z) = 1 / (1 + A exp(Pe z))``, ``z = y/h``,
    ``Pe = S gamma h / D``, ``A = (1 - exp(-Pe (1 - c0))) / (exp(Pe c0) - 1)``; it balances
    percolation and diffusion, ``D dc/dy = -S gamma c (1 - c)``, with mean ``c0``. The error is the
    mean absolute difference of cell values and exact cell averages.
    """
    p = {**LAYER, **layer}
    Pe = p["S"] * p["gamma"] * p["h"] / p["D"]
    A = (1 - np.exp(-Pe * (1 - p["c0"]))) / (np.exp(Pe * p["c0"]) - 1)
    flow = analytic.sheared_layer(height=p["h"], length=p["h"] / ny, shear_rate=p["gamma"],
                                  nx=2, ny=ny)
    t0 = time.perf_counter()
    ds = solve(flow, diffusivity=p["D"], percolation_length=p["S"], initial_fines=p["c0"],
               t_end=t_end, steady_tol=steady_tol, scheme=scheme, steady_solver=steady_solver,
               progress=progress)
    wall = time.perf_counter() - t0
    c = ds["concentration_small"].isel(time=-1).values[:, 0]
    z = np.arange(ny + 1) / ny
    exact = _logistic_cell_average(z[:-1], z[1:], Pe, A)
    return {
        "error": float(np.mean(np.abs(c - exact))), "mass_error": _mass_error(ds),
        "wall_time_s": wall, "min_c": float(c.min()), "max_c": float(c.max()),
        "note": f"Pe={Pe:g}; steady at t={ds.attrs['steady_time_s']} s; mean |c - exact|",
    }


def _gauss_cell_average(f, edges, points: int = 8):
    """Cell averages of ``f`` over ``[edges[k], edges[k+1]]`` by ``points``-point Gauss-Legendre."""
    xg, wg = np.polynomial.legendre.leggauss(points)
    a, b = edges[:-1, None], edges[1:, None]
    z = 0.5 * (a + b) + 0.5 * (b - a) * xg[None, :]
    return 0.5 * (f(z) * wg[None, :]).sum(axis=1)


def logistic_field_exact(ny: int, *, Pe: float, a: float, c0: float) -> np.ndarray:
    """Exact cell averages of the steady profile with ``D(z) = D0 / (1 + a z)`` (``z = y/h``).

    The zero net flux of a closed, uniformly sheared layer, ``D(y) dc/dy = -S gamma c (1 - c)``,
    reads ``du/dz = -Pe (1 + a z)`` for the logit ``u = ln(c / (1 - c))``, ``Pe = S gamma h / D0``:
    ``c(z) = 1 / (1 + exp(Pe (z + a z^2 / 2) - u0))``, with ``u0`` fixed (by bisection to
    round-off) so that the mean of the cell averages is ``c0``. Cell averages by 8-point
    Gauss-Legendre quadrature per cell (error far below the discretisation errors measured).
    """
    edges = np.arange(ny + 1) / ny

    def avg(u0):
        return _gauss_cell_average(
            lambda z: 0.5 * (1.0 - np.tanh(0.5 * (Pe * (z + 0.5 * a * z**2) - u0))), edges)

    lo, hi = -50.0 - Pe * (1 + a), 50.0 + Pe * (1 + a)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if avg(mid).mean() < c0 else (lo, mid)
    return avg(0.5 * (lo + hi))


#: Relative increase of ``1/D`` across the layer in :func:`steady_logistic_field`.
FIELD_SLOPE = 2.0


def steady_logistic_field(scheme: str, ny: int, *, t_end: float = 60.0,
                          steady_tol: float = 1e-9, steady_solver: str = "explicit",
                          a: float = FIELD_SLOPE, **layer) -> dict:
    """Steady profile in a closed, uniformly sheared layer with ``D(y) = D0 / (1 + a y/h)``.

    ``D`` falls from ``D0`` (bottom) to ``D0 / (1 + a)`` (top) and is given as a cell field
    (values at the cell centres). Exact solution: :func:`logistic_field_exact`. The error is the
    mean absolute difference of cell values and exact cell averages.
    """
    p = {**LAYER, **layer}
    Pe = p["S"] * p["gamma"] * p["h"] / p["D"]
    flow = analytic.sheared_layer(height=p["h"], length=p["h"] / ny, shear_rate=p["gamma"],
                                  nx=2, ny=ny)
    z = flow.y.values / p["h"]
    Dfield = np.broadcast_to((p["D"] / (1 + a * z))[:, None], (ny, 2))
    t0 = time.perf_counter()
    ds = solve(flow, diffusivity=Dfield, percolation_length=p["S"], initial_fines=p["c0"],
               t_end=t_end, steady_tol=steady_tol, scheme=scheme, steady_solver=steady_solver)
    wall = time.perf_counter() - t0
    c = ds["concentration_small"].isel(time=-1).values[:, 0]
    exact = logistic_field_exact(ny, Pe=Pe, a=a, c0=p["c0"])
    return {
        "error": float(np.mean(np.abs(c - exact))), "mass_error": _mass_error(ds),
        "wall_time_s": wall, "min_c": float(c.min()), "max_c": float(c.max()),
        "note": f"D = D0/(1 + {a:g} y/h), Pe(D0)={Pe:g}; steady at t={ds.attrs['steady_time_s']}"
                " s; mean |c - exact|",
    }


def gray_thornton(scheme: str, ny: int, *, t_frac: float = 0.4, **layer) -> dict:
    """Shocks in a closed, uniformly sheared layer with ``D = 0`` from a homogeneous load c0.

    Exact solution (entropy solution of ``c_t - d/dy[w c (1 - c)] = 0``, ``w = S gamma``, with
    zero-flux walls at ``y = 0, h``; the time-dependent counterpart of Gray & Thornton 2005):
    ``c = 1`` for ``y < w c0 t`` (pure fines, front speed ``w c0`` by Rankine-Hugoniot),
    ``c = c0`` between, ``c = 0`` for ``y > h - w (1 - c0) t``, until the fronts meet at
    ``t = h / w``. Evaluated at ``t = t_frac h / w``. The error is the mean absolute difference to
    the exact cell averages; ``front_error_cells`` the larger distance (in cells) of the computed
    level crossings ``c = (1 + c0)/2`` and ``c = c0/2`` from the exact fronts.
    """
    p = {**LAYER, **layer}
    w, h, c0 = p["S"] * p["gamma"], p["h"], p["c0"]
    t = t_frac * h / w
    flow = analytic.sheared_layer(height=h, length=h / ny, shear_rate=p["gamma"], nx=2, ny=ny)
    t0 = time.perf_counter()
    ds = solve(flow, diffusivity=0.0, percolation_length=p["S"], initial_fines=c0, t_end=t,
               output_times=np.linspace(0, t, 9), scheme=scheme)
    wall = time.perf_counter() - t0
    allc = ds["concentration_small"].values[:, :, 0]
    c = allc[-1]
    dy = h / ny
    yb, yt = w * c0 * t, h - w * (1 - c0) * t
    edges = np.arange(ny + 1) * dy
    lo, hi = edges[:-1], edges[1:]
    ones = np.clip(np.minimum(hi, yb) - lo, 0, dy)
    zeros = np.clip(hi - np.maximum(lo, yt), 0, dy)
    exact = (ones + c0 * (dy - ones - zeros)) / dy
    yc = (np.arange(ny) + 0.5) * dy
    fb = _crossing(yc, c, 0.5 * (1 + c0))
    ft = _crossing(yc, c, 0.5 * c0)
    front = max(abs(fb - yb), abs(ft - yt)) / dy
    return {
        "error": float(np.mean(np.abs(c - exact))), "mass_error": _mass_error(ds),
        "wall_time_s": wall, "min_c": float(allc.min()), "max_c": float(allc.max()),
        "front_error_cells": float(front),
        "note": f"t={t:g} s; fronts {yb:.4g}, {yt:.4g} m; front error {front:.2f} cells",
    }


def _crossing(y, c, level):
    """First ``y`` (linear interpolation) where ``c`` falls below ``level`` going up."""
    below = np.nonzero(c < level)[0]
    if below.size == 0:
        return y[-1]
    k = below[0]
    if k == 0:
        return y[0]
    return y[k - 1] + (c[k - 1] - level) / (c[k - 1] - c[k]) * (y[k] - y[k - 1])


def closed_vessel(scheme: str, n: int, geometry: str = "planar", *, t_end: float = 1.0,
                  d_jump: float | None = None) -> dict:
    """Conservation in a closed vessel and preservation of a constant state.

    Exact statements: (1) with ``S = 0`` a uniform ``c = 0.5`` stays uniform in any
    divergence-free flow (``error`` = max |c - 0.5|); (2) with segregation and diffusion the total
    amounts of fines and of large particles, ``sum c V`` and ``sum (1 - c) V``, are constant
    (``mass_error`` = the larger relative change). Planar: the lens drum (R = 75 mm,
    delta0 = 14.8 mm, omega = 0.75 rad/s), which is not divergence-free before projection.
    Axisymmetric: a cylinder ``r < 10 mm``, ``0 < z < 10 mm`` with radial velocity ``u_r = 10 z``.
    ``d_jump``: a discontinuous ``D`` field instead, ``D`` in cells left of the middle of the
    grid's ``x`` range and ``d_jump D`` right of it (same statements (1) and (2)).
    """
    if geometry == "planar":
        flow = analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=n, ny=n)
        D, S = 16.1e-6, 0.29e-3
    else:
        flow = analytic.sheared_layer(height=0.01, length=0.01, shear_rate=10.0, nx=n, ny=n,
                                      geometry="axisymmetric", periodic_x=False)
        D, S = 1e-6, 0.5e-3
    X, Y = np.meshgrid(flow.x.values, flow.y.values)
    L = float(flow.x.values[-1] - flow.x.values[0])
    c_init = 0.5 + 0.45 * np.sin(7.0 * X / L) * np.cos(5.0 * Y / L)
    if d_jump is not None:
        xm = 0.5 * float(flow.x.values[0] + flow.x.values[-1])
        D = np.where(X < xm, D, d_jump * D)
    t0 = time.perf_counter()
    ds = solve(flow, diffusivity=D, percolation_length=S, initial_fines=c_init, t_end=t_end,
               scheme=scheme)
    wall = time.perf_counter() - t0
    ds0 = solve(flow, diffusivity=D, percolation_length=0.0, initial_fines=0.5, t_end=t_end,
                scheme=scheme)
    c = ds0["concentration_small"].isel(time=-1).values
    cs = ds["concentration_small"].values
    return {
        "error": float(np.nanmax(np.abs(c - 0.5))), "mass_error": _mass_error(ds),
        "wall_time_s": wall, "min_c": float(np.nanmin(cs)), "max_c": float(np.nanmax(cs)),
        "note": "error = max|c - 0.5| from uniform c with S = 0; mass_error = max relative "
        "change of total fines / large",
    }


def rotating_blob(scheme: str, n: int, *, turns: float = 1.0) -> dict:
    """A discontinuous blob in solid-body rotation, ``D = S = 0``.

    Exact solution: ``c(x, t) = c_init(R(-omega t) x)``; after one turn it equals the initial
    field, here ``c = 1`` in a disk of radius 0.3 R centred at ``(0.45 R, 0)`` and 0 elsewhere
    (R = 50 mm, one turn per second). The error is the volume-weighted mean ``|c - c_init|``;
    ``min_c``, ``max_c`` over all outputs show boundedness (the finite-volume schemes never clip).
    """
    R, omega = 0.05, 2 * np.pi
    flow = analytic.solid_body_rotation(radius=R, omega=omega, nx=n, ny=n)
    X, Y = np.meshgrid(flow.x.values, flow.y.values)
    c_init = ((X - 0.45 * R) ** 2 + Y**2 <= (0.3 * R) ** 2).astype(float)
    t_end = turns * 2 * np.pi / omega
    t0 = time.perf_counter()
    ds = solve(flow, diffusivity=0.0, percolation_length=0.0, initial_fines=c_init, t_end=t_end,
               output_every=t_end / 8, scheme=scheme)
    wall = time.perf_counter() - t0
    cs = ds["concentration_small"].values
    c = cs[-1]
    m = np.isfinite(c)
    return {
        "error": float(np.mean(np.abs(c[m] - c_init[m]))), "mass_error": _mass_error(ds),
        "wall_time_s": wall, "min_c": float(np.nanmin(cs)), "max_c": float(np.nanmax(cs)),
        "note": f"{turns:g} turn(s); mean |c - c_init| over material cells",
    }


def _mass_error(ds) -> float:
    return float(max(abs(ds.attrs["fines_relative_change"]),
                     abs(ds.attrs["large_relative_change"])))


def _fit_order(grids, errors) -> float:
    g, e = np.asarray(grids, float), np.asarray(errors, float)
    ok = np.isfinite(e) & (e > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(-np.polyfit(np.log(1.0 / g[ok]), np.log(e[ok]), 1)[0] * -1)


def warm_up(schemes) -> None:
    """Compile (or load) the numba kernels of ``schemes`` on a tiny problem, so that the
    timings of the runs that follow exclude it."""
    flow = analytic.sheared_layer(height=0.01, length=0.005, shear_rate=10.0, nx=4, ny=4)
    for s in schemes:
        solve(flow, diffusivity=1e-5, percolation_length=5e-4, initial_fines=0.3, t_end=1e-3,
              scheme=s)


def _rows(scheme, case, fn, grids, label):
    rows = []
    for n in grids:
        w0, c0 = time.perf_counter(), time.process_time()
        try:
            r = fn(scheme, n)
        except ParameterError as exc:  # scheme not applicable (e.g. axisymmetric)
            r = {"error": float("nan"), "mass_error": float("nan"), "min_c": float("nan"),
                 "max_c": float("nan"), "note": f"not applicable: {exc}"}
            w0, c0 = time.perf_counter(), time.process_time()  # nothing ran: times 0
        # wall and CPU time of the case's run (solve and exact solution), compiled kernels
        # loaded before (warm_up): the work-precision study reads them for its exact cases
        r.update(wall_time_s=time.perf_counter() - w0, cpu_time_s=time.process_time() - c0)
        rows.append({"scheme": scheme, "case": case, "grid": label(n), **r})
    order = _fit_order(grids, [r["error"] for r in rows]) if len(grids) > 1 else float("nan")
    for r in rows:
        r["observed_order"] = order
    return rows


def draining_column(n: int = 10, nx: int = 4, *, h: float = 1e-3, v0: float = 1e-3):
    """Contract flow of a column of ``nx`` x ``n`` cells of size ``h`` (m) in plug flow down at
    ``v0`` (m/s), emptying through its bottom row (outlet) while its free surface falls; the
    material fraction is sampled every 0.5 s for 0.6 n s."""
    from ..io import flow_dataset

    x = (np.arange(nx) + 0.5) * h
    y = (np.arange(n) + 0.5) * h
    ts = np.arange(0.0, 0.6 * n + 1e-9, 0.5)
    phi = np.clip((n * h - v0 * ts[:, None, None] - (y[None, :, None] - h / 2)) / h, 0, 1)
    phi = phi * np.ones((1, 1, nx))
    vy = np.where(phi > 0, -v0, 0.0)
    outlet = np.zeros((n, nx))
    outlet[0] = 1
    return flow_dataset(x, y, np.zeros_like(vy), vy, phi, time=ts, outlet=outlet)


def emptying_vessel(scheme: str, n: int = 10) -> dict:
    """A column of 4 x n cells (1 mm) in plug flow down at 1 mm/s, emptying through its bottom
    row while the free surface falls (material fraction sampled every 0.5 s for 0.6 n s).

    Exact: discharged mass fraction ``M/M_total = v0 t / (n h)``; with a uniform load c0 = 0.3 and
    plug flow (no shear, D = 0) every discharged sample has fines fraction 0.3. ``error`` is the
    larger deviation of the two; ``mass_error`` the relative change of in-vessel + discharged.
    """
    h, v0 = 1e-3, 1e-3
    flow = draining_column(n, h=h, v0=v0)
    ts = flow.time.values
    t0 = time.perf_counter()
    ds = solve(flow, diffusivity=0.0, percolation_length=0.0, initial_fines=0.3,
               t_end=float(ts[-1]), output_every=0.5, scheme=scheme)
    wall = time.perf_counter() - t0
    t = ds.time.values
    e1 = np.max(np.abs(ds["discharged_mass_fraction"].values - v0 * t / (n * h)))
    e2 = np.nanmax(np.abs(ds["discharged_fines_fraction"].values[1:] - 0.3))
    cs = ds["concentration_small"].values
    return {
        "error": float(max(e1, e2)), "mass_error": _mass_error(ds), "wall_time_s": wall,
        "min_c": float(np.nanmin(cs)), "max_c": float(np.nanmax(cs)),
        "note": "max deviation of M/M_total and of the discharged fines fraction from exact",
    }


#: Grids per case: (quick, full).
GRIDS = {
    "steady-logistic": ([12, 24, 48], [16, 32, 64, 128]),
    "gray-thornton-shocks": ([12, 24, 48], [16, 32, 64, 128]),
    "closed-vessel-planar": ([48], [96]),
    "closed-vessel-axisymmetric": ([24], [48]),
    "rotating-blob": ([32, 64], [32, 64, 128]),
    "emptying-vessel": ([10], [20]),
    "steady-logistic-implicit": ([12, 24, 48], [16, 32, 64, 128]),
}
CASES = {
    "steady-logistic": (steady_logistic, lambda n: f"{n}x2"),
    "gray-thornton-shocks": (gray_thornton, lambda n: f"{n}x2"),
    "closed-vessel-planar": (lambda s, n: closed_vessel(s, n, "planar"), lambda n: f"{n}x{n}"),
    "closed-vessel-axisymmetric": (lambda s, n: closed_vessel(s, n, "axisymmetric"),
                                   lambda n: f"{n}x{n}"),
    "rotating-blob": (rotating_blob, lambda n: f"{n}x{n}"),
    "emptying-vessel": (emptying_vessel, lambda n: f"{n}x4"),
    "steady-logistic-implicit": (
        lambda s, n: steady_logistic(s, n, steady_solver="implicit"), lambda n: f"{n}x2"),
}
#: Cases with a diffusivity field (finite-volume schemes only) and their grids (quick, full).
FIELD_GRIDS = {
    "steady-logistic-D-field": ([12, 24, 48], [16, 32, 64, 128]),
    "steady-logistic-D-field-implicit": ([12, 24, 48], [16, 32, 64, 128]),
    "closed-vessel-planar-D-jump": ([48], [96]),
    "closed-vessel-axisymmetric-D-jump": ([24], [48]),
}
FIELD_CASES = {
    "steady-logistic-D-field": (steady_logistic_field, lambda n: f"{n}x2"),
    "steady-logistic-D-field-implicit": (
        lambda s, n: steady_logistic_field(s, n, steady_solver="implicit"), lambda n: f"{n}x2"),
    "closed-vessel-planar-D-jump": (lambda s, n: closed_vessel(s, n, "planar", d_jump=5.0),
                                    lambda n: f"{n}x{n}"),
    "closed-vessel-axisymmetric-D-jump": (
        lambda s, n: closed_vessel(s, n, "axisymmetric", d_jump=5.0), lambda n: f"{n}x{n}"),
}
COLUMNS = ("scheme", "case", "grid", "error", "observed_order", "mass_error", "wall_time_s",
           "cpu_time_s", "min_c", "max_c", "note")


def run_cases(quick: bool = False, progress=None) -> list[dict]:
    """All verification cases for every scheme in ``SCHEMES``; ``quick`` uses smaller grids.

    Rows carry the keys of :data:`COLUMNS`. A case a scheme cannot run (the paper's scheme in
    axisymmetric geometry or with an outlet) gives a row with NaN values and the reason in
    ``note``. ``progress`` (a :class:`granseg.progress.Progress`) hears each scheme and case.
    """
    runs = [(name, case, fn, GRIDS[case][0 if quick else 1], label)
            for name in _schemes.SCHEMES for case, (fn, label) in CASES.items()]
    warm_up(_schemes.SCHEMES)
    return _run(runs, progress)


def run_field_cases(quick: bool = False, progress=None) -> list[dict]:
    """The diffusivity-field cases (:data:`FIELD_CASES`) for every finite-volume scheme.

    Rows as :func:`run_cases`. The paper's Lax-Wendroff schemes are left out: they take a
    constant ``D`` (eqs. 9-10) and refuse a field.
    """
    runs = [(name, case, fn, FIELD_GRIDS[case][0 if quick else 1], label)
            for name, sch in _schemes.SCHEMES.items() if sch.uses_projection
            for case, (fn, label) in FIELD_CASES.items()]
    warm_up(sorted({name for name, *_ in runs}))
    return _run(runs, progress)


def _run(runs, progress) -> list[dict]:
    """Rows of each ``(scheme, case, fn, grids, label)``, each run's share of the work taken
    as the sum over its grids of n^2."""
    parts = members(progress, [sum(n**2 for n in grids) for *_, grids, _ in runs],
                    [f"{case}, {name}" for name, case, *_ in runs])
    rows = []
    for part, (name, case, fn, grids, label) in zip(parts, runs, strict=True):
        rows += _rows(name, case, fn, grids, label)
        report(part, 1.0, f"{len(grids)} grids")
    return [{k: r.get(k) for k in COLUMNS} for r in rows]
