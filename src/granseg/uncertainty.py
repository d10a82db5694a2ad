"""Uncertainty of the S calibration and of the predictions made with it.

Posterior over S (the calibration of paper Fig. 9 with a stated likelihood). The reference
curve ``r_j`` (``x_i/x_f`` at its points ``m_j`` inside every sweep run's range) is modelled as

    r_j = x_j(S) + e_j,   e_j ~ N(0, sigma^2) independent,   sigma^2 = sigma_n^2 + sigma_d^2,

with ``x_j(S)`` the model curve at ``m_j``, ``sigma_n`` the reference's noise and ``sigma_d`` a
model discrepancy (the twin is made on a finer ADS grid than the sweep, so the model at the
twin's own S misses it by a grid error; a measured curve differs from the model for reasons no
sweep sees), plus ``sigma_i`` for the interpolation in S. The likelihood is
``L(S) = prod_j N(r_j; x_j(S), sigma^2)``. A discrepancy is mostly not independent noise: a
coarser grid segregates like another S. That part is a shift of S, and the posterior in
``log S`` is convolved with ``N(0, shift^2)`` (:func:`calibrate`, :func:`widen`). The prior is
log-uniform (``p(S) ~ 1/S``) over the sweep's range. ``x_j(S)`` between swept values is linear
in ``log S`` per sample (:func:`interpolate_curves`); the posterior is evaluated on a finer
log-spaced grid, normalised by the trapezoidal rule in S, and summarised by its median and the
equal-tailed credible interval (:func:`credible_interval`). Treating the discrepancy as
independent per sample is an approximation (a grid error is correlated along the discharge).

Coverage: a credible interval at level ``q`` should hold the true S in a fraction ``q`` of
calibrations against references made at known S (:func:`coverage`).

Ensembles: members draw S from the posterior (inverse CDF on the fine grid) and D log-uniformly
within a factor of the configured D (:func:`sample_members`), from one seeded generator; member
``k`` of a seed is the same draw whatever the member count. The band of the members' curves is
their pointwise median and equal-tailed quantiles (:func:`bands`).
"""

from __future__ import annotations

import numpy as np

from .errors import ParameterError


def common_points(ref_m, model_ms) -> np.ndarray:
    """Boolean mask of the reference points ``ref_m`` inside the range of every model curve."""
    ref_m = np.asarray(ref_m, float)
    inside = np.ones(ref_m.size, bool)
    for m in model_ms:
        m = np.asarray(m, float)
        inside &= (ref_m >= m.min()) & (ref_m <= m.max())
    if not inside.any():
        raise ParameterError("the reference curve does not overlap every model curve's range")
    return inside


def curves_at(ref_m, models) -> tuple[np.ndarray, np.ndarray]:
    """``(mask, X)``: the reference points inside every model curve, and each model curve
    ``(m, x)`` linearly interpolated there, ``X`` of shape ``(n_models, n_points)``."""
    mask = common_points(ref_m, [m for m, _ in models])
    pts = np.asarray(ref_m, float)[mask]
    return mask, np.array([np.interp(pts, np.asarray(m, float), np.asarray(x, float))
                           for m, x in models])


def interpolate_curves(S, X, S_new) -> np.ndarray:
    """Curves ``X`` (``(n_S, n)``, one row per swept ``S``) at ``S_new``, linear in ``log S``
    per sample between neighbouring swept values (``S_new`` must lie within the swept range)."""
    S, X = np.asarray(S, float), np.asarray(X, float)
    S_new = np.atleast_1d(np.asarray(S_new, float))
    order = np.argsort(S)
    S, X = S[order], X[order]
    if S.size < 2 or np.any(np.diff(S) <= 0) or np.any(S <= 0):
        raise ParameterError(f"need at least two distinct positive S values, got {S.tolist()!r}")
    lo, hi = S[0] * (1 - 1e-12), S[-1] * (1 + 1e-12)
    if np.any(S_new < lo) or np.any(S_new > hi):
        raise ParameterError(f"S values {S_new.tolist()!r} outside the swept range "
                             f"[{S[0]:.4g}, {S[-1]:.4g}] m")
    u, un = np.log(S), np.log(np.clip(S_new, S[0], S[-1]))
    i = np.clip(np.searchsorted(u, un, side="right") - 1, 0, S.size - 2)
    w = ((un - u[i]) / (u[i + 1] - u[i]))[:, None]
    return (1 - w) * X[i] + w * X[i + 1]


def holdout_error(S, X) -> list[dict]:
    """Interpolation check: each interior swept curve left out and predicted from the others by
    :func:`interpolate_curves`; ``[{"S", "rms", "max"}]`` of the prediction error (the spacing
    around a left-out value is that of two steps, so this bounds the error of interpolating the
    full sweep, which for a smooth curve family falls as the square of the spacing)."""
    S, X = np.asarray(S, float), np.asarray(X, float)
    order = np.argsort(S)
    S, X = S[order], X[order]
    out = []
    for k in range(1, S.size - 1):
        keep = np.arange(S.size) != k
        d = interpolate_curves(S[keep], X[keep], S[k])[0] - X[k]
        out.append({"S": float(S[k]), "rms": float(np.sqrt(np.mean(d**2))),
                    "max": float(np.max(np.abs(d)))})
    return out


def credible_interval(S, density, level: float = 0.9) -> tuple[float, float, float]:
    """``(median, lower, upper)`` of a density on the grid ``S`` (trapezoidal CDF, linear
    inverse): the equal-tailed ``level`` interval."""
    if not 0 < level < 1:
        raise ParameterError(f"credible level must lie in (0, 1), got {level!r}")
    cdf = cumulative(S, density)
    a = (1 - level) / 2
    lo, med, hi = np.interp([a, 0.5, 1 - a], cdf, np.asarray(S, float))
    return float(med), float(lo), float(hi)


def cumulative(S, density) -> np.ndarray:
    """Normalised trapezoidal CDF of ``density`` on ``S`` (0 at ``S[0]``, 1 at ``S[-1]``)."""
    S, p = np.asarray(S, float), np.asarray(density, float)
    c = np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(S))])
    if not c[-1] > 0:
        raise ParameterError("the density has no mass on its grid")
    return c / c[-1]


def posterior(S, X, ref, *, sigma: float, n_grid: int = 401, prior: str = "log-uniform",
              level: float = 0.9) -> dict:
    """Posterior over S from sweep curves ``X`` (``(n_S, n)`` at the reference points) and the
    reference values ``ref`` (``n``), Gaussian likelihood of standard deviation ``sigma``
    (independent samples).

    ``prior``: ``log-uniform`` (``p ~ 1/S``) or ``uniform`` over ``[min S, max S]``. The grid is
    ``n_grid`` log-spaced points of that range. Returns ``S_grid``, ``density`` (1/m),
    ``median``, ``lower``, ``upper`` (the equal-tailed ``level`` interval), ``level``, ``sigma``,
    ``prior`` and the maximum-likelihood grid point ``S_map``.
    """
    if not np.isfinite(sigma) or sigma <= 0:
        raise ParameterError(f"likelihood sigma must be a positive number, got {sigma!r}")
    if prior not in ("log-uniform", "uniform"):
        raise ParameterError(f"prior must be 'log-uniform' or 'uniform', got {prior!r}")
    S = np.asarray(S, float)
    grid = np.geomspace(S.min(), S.max(), int(n_grid))
    Xg = interpolate_curves(S, X, grid)
    chi2 = np.sum((Xg - np.asarray(ref, float)[None, :]) ** 2, axis=1) / sigma**2
    logp = -0.5 * chi2 - (np.log(grid) if prior == "log-uniform" else 0.0)
    p = np.exp(logp - logp.max())
    p /= cumulative_norm(grid, p)
    med, lo, hi = credible_interval(grid, p, level)
    return {"S_grid": grid.tolist(), "density": p.tolist(), "median": med, "lower": lo,
            "upper": hi, "level": level, "sigma": float(sigma), "prior": prior,
            "S_max_posterior": float(grid[int(np.argmax(p))])}


def cumulative_norm(S, density) -> float:
    """Trapezoidal integral of ``density`` over ``S``."""
    p = np.asarray(density, float)
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(np.asarray(S, float))))


def rms(a, b) -> float:
    """Root-mean-square difference of two equal-length arrays."""
    d = np.asarray(a, float) - np.asarray(b, float)
    return float(np.sqrt(np.mean(d**2)))


def coverage(truths, lowers, uppers) -> dict:
    """Share of intervals ``[lower, upper]`` that hold their true value: ``{"n", "covered",
    "fraction"}``."""
    t, lo, hi = (np.asarray(a, float) for a in (truths, lowers, uppers))
    if not t.size == lo.size == hi.size or t.size == 0:
        raise ParameterError("coverage needs equally many truths and interval ends (>= 1)")
    hit = (lo <= t) & (t <= hi)
    return {"n": int(t.size), "covered": int(hit.sum()), "fraction": float(hit.mean())}


def sample_members(post: dict, *, diffusivity_factor: float, n: int, seed: int) -> list[dict]:
    """``n`` ensemble members ``{"member", "S", "D_factor"}``: S by inverse-CDF from the
    posterior ``post`` (:func:`posterior`'s ``S_grid`` and ``density``), the multiple of the
    configured D log-uniform in ``[1 / f, f]`` with ``f = diffusivity_factor``; member ``k``
    uses the ``k``-th pair of uniforms of ``numpy.random.default_rng(seed)``, so it does not
    depend on ``n``."""
    if n < 1 or diffusivity_factor < 1:
        raise ParameterError(f"need n >= 1 and a factor >= 1, got {n!r}, {diffusivity_factor!r}")
    u = np.random.default_rng(seed).random((n, 2))
    cdf = cumulative(post["S_grid"], post["density"])
    S = np.interp(u[:, 0], cdf, np.asarray(post["S_grid"], float))
    F = diffusivity_factor ** (2 * u[:, 1] - 1)
    return [{"member": k, "S": float(S[k]), "D_factor": float(F[k])} for k in range(n)]


def bands(curves, level: float = 0.9) -> dict:
    """Pointwise median and equal-tailed ``level`` band of member curves ``[(m, x), ...]`` on
    the first curve's ``m`` points inside every member's range: ``m``, ``median``, ``lower``,
    ``upper``, ``width`` (upper - lower)."""
    if not curves:
        raise ParameterError("bands need at least one member curve")
    m0 = np.asarray(curves[0][0], float)
    mask, X = curves_at(m0, curves)
    a = (1 - level) / 2
    lo, med, hi = np.quantile(X, [a, 0.5, 1 - a], axis=0)
    return {"m": m0[mask], "median": med, "lower": lo, "upper": hi, "width": hi - lo}


def calibrate(S, models, ref_m, ref_x, *, noise: float, discrepancy: float | None = None,
              shift: float | None = None, clean=None, S_clean: float | None = None,
              interpolation: bool = True, prior: str = "log-uniform", n_grid: int = 401,
              level: float = 0.9) -> dict:
    """The posterior calibration of S against one reference curve.

    The model's discrepancy has two parts. A part that looks like a change of S (a coarser
    grid segregates like a different S): ``shift``, the standard deviation of that change in
    ``log S``; the posterior in ``log S`` is convolved with a normal of that width (the shift's
    sign is not taken as known). And the rest, ``discrepancy``, independent on each sample.
    Both are measured when a clean curve is given (the reference without its noise at a known
    ``S_clean``, e.g. a synthetic twin's model curve on its finer grid): the clean curve is
    fitted by the sweep (least squares over the posterior grid): ``shift = |log(S_fit /
    S_clean)|`` and ``discrepancy`` the RMS residual of that fit.

    Parameters
    ----------
    S : sequence of float
        Swept percolation lengths (m), one per model curve.
    models : list of (m, x)
        The sweep's curves, ``x_i/x_f`` vs ``M/M_total``.
    ref_m, ref_x : array
        The reference curve; its points inside every model curve's range enter the likelihood.
    noise : float
        ``sigma_n``, the reference's noise (standard deviation on ``x_i/x_f``).
    discrepancy, shift : float or None
        The two discrepancy parts (1 and ``log S``); None: measured from ``clean``.
    interpolation : bool
        Add ``sigma_i``, a quarter of the largest held-out interpolation RMS error
        (:func:`holdout_error`; a quarter: linear interpolation's error falls as the square of
        the spacing, and a held-out value sits in a gap twice the sweep's), in quadrature.

    Returns :func:`posterior`'s record (after the convolution) with ``noise_sigma``,
    ``discrepancy_sigma``, ``discrepancy_log_S``, ``S_fit_clean``, ``interpolation_sigma``,
    ``holdout`` and ``points``.
    """
    S = np.asarray(S, float)
    mask, X = curves_at(ref_m, models)
    r = np.asarray(ref_x, float)[mask]
    hold = holdout_error(S, X) if S.size >= 3 else []
    sig_i = max(h["rms"] for h in hold) / 4 if interpolation and hold else 0.0
    s_fit = None
    if discrepancy is None or shift is None:
        if clean is None or S_clean is None:
            raise ParameterError("the discrepancy parts, or a clean curve and its S, are needed")
        d = measure_discrepancy(S, models, clean, S_clean, n_grid=n_grid)
        s_fit = d["S_fit"]
        discrepancy = d["discrepancy"] if discrepancy is None else discrepancy
        shift = d["log_S"] if shift is None else shift
        source = f"measured: clean reference at S = {S_clean:.4g} m fitted by the sweep"
    else:
        source = "configured"
    sigma = float(np.sqrt(noise**2 + discrepancy**2 + sig_i**2))
    post = posterior(S, X, r, sigma=sigma, n_grid=n_grid, prior=prior, level=level)
    if shift > 0:
        post = widen(post, shift)
    return {**post, "noise_sigma": float(noise), "discrepancy_sigma": float(discrepancy),
            "discrepancy_log_S": float(shift), "S_fit_clean": s_fit,
            "discrepancy_source": source, "interpolation_sigma": float(sig_i),
            "holdout": hold, "points": int(mask.sum())}


def measure_discrepancy(S, models, clean, S_clean: float, *, n_grid: int = 401) -> dict:
    """The model's discrepancy from a clean curve ``(m, x)`` made at a known ``S_clean``:
    the sweep ``models`` (at ``S``) interpolated in log S is fitted to it by least squares
    over ``n_grid`` log-spaced S; ``{"S_fit", "log_S": |log(S_fit / S_clean)|,
    "discrepancy": RMS residual of the fit}``."""
    S = np.asarray(S, float)
    mask, X = curves_at(clean[0], models)
    xc = np.asarray(clean[1], float)[mask]
    grid = np.geomspace(S.min(), S.max(), int(n_grid))
    sq = np.sum((interpolate_curves(S, X, grid) - xc[None, :]) ** 2, axis=1)
    k = int(np.argmin(sq))
    return {"S_fit": float(grid[k]), "log_S": abs(float(np.log(grid[k] / S_clean))),
            "discrepancy": float(np.sqrt(sq[k] / xc.size))}


def widen(post: dict, shift: float) -> dict:
    """:func:`posterior`'s record with its density convolved in ``log S`` with a normal of
    standard deviation ``shift`` (truncated to the grid and renormalised), summaries redone."""
    S = np.asarray(post["S_grid"], float)
    u = np.log(S)
    du = float(np.mean(np.diff(u)))
    q = np.asarray(post["density"], float) * S  # density in log S
    K = np.exp(-0.5 * ((u[:, None] - u[None, :]) / shift) ** 2)
    qn = K @ q * du
    p = qn / S
    p /= cumulative_norm(S, p)
    med, lo, hi = credible_interval(S, p, post["level"])
    return {**post, "density": p.tolist(), "median": med, "lower": lo, "upper": hi,
            "S_max_posterior": float(S[int(np.argmax(p))])}


def posterior_band(S, models, post: dict, *, n: int = 400, seed: int = 0,
                   level: float = 0.9) -> dict:
    """The band of the sweep's curves at S drawn from the posterior: the sweep ``models``
    (``(m, x)`` at ``S``, on the first curve's points inside every curve's range) interpolated
    in log S (:func:`interpolate_curves`) at ``n`` draws (:func:`sample_members`, ``seed``),
    and :func:`bands` of those curves. D stays the sweep's: the band is S's alone."""
    m0 = np.asarray(models[0][0], float)
    mask, X = curves_at(m0, models)
    draws = sample_members(post, diffusivity_factor=1.0, n=n, seed=seed)
    Xs = interpolate_curves(S, X, [d["S"] for d in draws])
    return {**bands([(m0[mask], x) for x in Xs], level=level), "members": n}
