"""The S posterior, its coverage, ensemble draws and bands (granseg.uncertainty), and the
coarsened flow of the ensemble and coverage runs (granseg.hopper_ads.coarsen_flow).

Exact case: a curve family linear in u = log S, x_j(S) = a_j + b_j u. Linear interpolation in
log S is then exact, and with the log-uniform prior (uniform in u) and a Gaussian likelihood of
standard deviation sigma the posterior of u is Gaussian (truncation negligible when the range is
wide): mean u* = sum b_j (r_j - a_j) / sum b_j^2, variance sigma^2 / sum b_j^2. Hence the median
of S is exp(u*) and the equal-tailed 90 % interval exp(u* -+ 1.6449 sd).
"""

import numpy as np
import pytest
from test_hopper_ads_solver import funnel_vessel

from granseg import hopper_ads, uncertainty
from granseg.errors import ParameterError

Z90 = 1.6448536269514722  # standard normal 95th percentile
A = np.linspace(0.5, 1.5, 12)
B = np.linspace(0.2, -0.3, 12)
SWEEP = np.geomspace(1e-4, 1e-1, 7)


def family(S):
    return A[None, :] + B[None, :] * np.log(np.atleast_1d(S))[:, None]


def exact(ref, sigma):
    u = np.sum(B * (ref - A)) / np.sum(B**2)
    return u, sigma / np.sqrt(np.sum(B**2))


def test_posterior_of_a_log_linear_family_is_the_analytic_lognormal():
    sigma = 0.05
    ref = family(2e-3)[0] + sigma * np.random.default_rng(3).standard_normal(A.size)
    post = uncertainty.posterior(SWEEP, family(SWEEP), ref, sigma=sigma, n_grid=4001)
    u, sd = exact(ref, sigma)
    assert post["median"] == pytest.approx(np.exp(u), rel=2e-3)
    assert post["lower"] == pytest.approx(np.exp(u - Z90 * sd), rel=2e-3)
    assert post["upper"] == pytest.approx(np.exp(u + Z90 * sd), rel=2e-3)
    assert uncertainty.cumulative_norm(post["S_grid"], post["density"]) == pytest.approx(1.0)
    # a uniform prior in S shifts the posterior up by sd^2 in u (p ~ S N(u) = e^u N(u))
    flat = uncertainty.posterior(SWEEP, family(SWEEP), ref, sigma=sigma, n_grid=4001,
                                 prior="uniform")
    assert flat["median"] == pytest.approx(np.exp(u + sd**2), rel=2e-3)


def test_interpolation_in_log_S_is_exact_for_the_family_and_the_holdout_says_so():
    S = np.array([3e-4, 7e-4, 5e-3])
    assert np.allclose(uncertainty.interpolate_curves(SWEEP, family(SWEEP), S), family(S))
    assert max(h["rms"] for h in uncertainty.holdout_error(SWEEP, family(SWEEP))) < 1e-12
    curved = family(SWEEP) + 0.01 * np.log(SWEEP)[:, None] ** 2
    assert min(h["rms"] for h in uncertainty.holdout_error(SWEEP, curved)) > 1e-3
    with pytest.raises(ParameterError, match="outside the swept range"):
        uncertainty.interpolate_curves(SWEEP, family(SWEEP), 1.0)


def test_calibrate_splits_a_measured_discrepancy_into_a_shift_of_S_and_a_residual():
    """A clean curve off the family by a constant 0.03: the least-squares fit in u moves by
    du = 0.03 sum b / sum b^2 (the S-like part), the residual b du - 0.03 stays. With noise
    0.04 the likelihood's sigma is sqrt(0.04^2 + residual^2); convolving the Gaussian posterior
    in u with N(0, du^2) gives the variance sigma^2 / sum b^2 + du^2, exactly."""
    m = np.linspace(0.05, 0.95, A.size)
    models = [(m, x) for x in family(SWEEP)]
    clean = (m, family(2e-3)[0] + 0.03)
    ref = family(2e-3)[0] + 0.04 * np.random.default_rng(9).standard_normal(A.size)
    out = uncertainty.calibrate(SWEEP, models, m, ref, noise=0.04, clean=clean, S_clean=2e-3,
                                n_grid=4001)
    du = 0.03 * B.sum() / np.sum(B**2)
    resid = np.sqrt(np.mean((B * du - 0.03) ** 2))
    step = np.log(SWEEP[-1] / SWEEP[0]) / 4000  # the fit is a grid point
    assert out["discrepancy_log_S"] == pytest.approx(abs(du), abs=step)
    assert out["discrepancy_sigma"] == pytest.approx(resid, rel=5e-2)
    assert out["interpolation_sigma"] < 1e-12 and out["points"] == A.size
    sigma = np.sqrt(0.04**2 + out["discrepancy_sigma"] ** 2)
    assert out["sigma"] == pytest.approx(sigma)
    u, sd = exact(ref, sigma)
    sd = np.sqrt(sd**2 + out["discrepancy_log_S"] ** 2)
    assert out["median"] == pytest.approx(np.exp(u), rel=3e-3)
    assert out["lower"] == pytest.approx(np.exp(u - Z90 * sd), rel=3e-3)
    assert out["upper"] == pytest.approx(np.exp(u + Z90 * sd), rel=3e-3)


def test_ninety_percent_intervals_cover_ninety_percent_of_exact_problems():
    """400 seeded references of the exact family at random true S: the share covered is the
    credible level within binomial scatter (sd 1.5 %)."""
    rng = np.random.default_rng(11)
    sigma, truths, lo, hi = 0.05, [], [], []
    for _ in range(400):
        s = float(np.exp(rng.uniform(np.log(1e-3), np.log(1e-2))))
        ref = family(s)[0] + sigma * rng.standard_normal(A.size)
        post = uncertainty.posterior(SWEEP, family(SWEEP), ref, sigma=sigma, n_grid=801)
        truths.append(s)
        lo.append(post["lower"])
        hi.append(post["upper"])
    cov = uncertainty.coverage(truths, lo, hi)
    assert cov["n"] == 400 and 0.85 <= cov["fraction"] <= 0.95
    # a too-small sigma (a missing discrepancy) undercovers
    narrow = [uncertainty.posterior(SWEEP, family(SWEEP), family(t)[0] + sigma
                                    * np.random.default_rng(k).standard_normal(A.size),
                                    sigma=sigma / 4, n_grid=801) for k, t in enumerate(truths)]
    assert uncertainty.coverage(truths, [p["lower"] for p in narrow],
                                [p["upper"] for p in narrow])["fraction"] < 0.6


def test_coverage_counts_intervals_holding_their_truth():
    out = uncertainty.coverage([1.0, 2.0, 3.0, 4.0], [0.5, 2.5, 2.0, 4.0], [1.5, 3.0, 3.5, 5.0])
    assert out == {"n": 4, "covered": 3, "fraction": 0.75}
    with pytest.raises(ParameterError):
        uncertainty.coverage([], [], [])


def test_members_are_reproducible_from_the_seed_and_follow_the_posterior():
    ref = family(2e-3)[0]
    post = uncertainty.posterior(SWEEP, family(SWEEP), ref, sigma=0.05, n_grid=2001)
    a = uncertainty.sample_members(post, diffusivity_factor=2.0, n=2000, seed=5)
    assert a == uncertainty.sample_members(post, diffusivity_factor=2.0, n=2000, seed=5)
    assert a[:3] == uncertainty.sample_members(post, diffusivity_factor=2.0, n=3, seed=5)
    assert a[0] != uncertainty.sample_members(post, diffusivity_factor=2.0, n=1, seed=6)[0]
    S = np.array([m["S"] for m in a])
    F = np.array([m["D_factor"] for m in a])
    assert np.median(S) == pytest.approx(post["median"], rel=0.05)
    assert np.mean((S >= post["lower"]) & (S <= post["upper"])) == pytest.approx(0.9, abs=0.03)
    assert F.min() >= 0.5 and F.max() <= 2.0
    assert np.median(np.log(F)) == pytest.approx(0.0, abs=0.05)  # log-uniform about 1


def test_bands_are_pointwise_quantiles_of_the_members():
    m = np.linspace(0.1, 0.9, 5)
    curves = [(m, np.full(5, float(k))) for k in range(11)]  # members 0..10
    b = uncertainty.bands(curves, level=0.8)
    assert np.allclose(b["median"], 5.0) and np.allclose(b["lower"], 1.0)
    assert np.allclose(b["upper"], 9.0) and np.allclose(b["width"], 8.0)


def test_coarsened_flow_keeps_the_material_and_the_outlet():
    vessel = funnel_vessel(t_last=2.0)
    coarse = hopper_ads.coarsen_flow(vessel, 2)
    assert coarse.sizes["x"] == -(-vessel.sizes["x"] // 2)
    assert coarse.attrs["geometry"] == "axisymmetric"
    assert int(coarse.outlet.values.sum()) >= 1

    def volume(ds):  # r-weighted material volume of the first sample
        r = ds.x.values[None, :]
        dx, dy = float(ds.x[1] - ds.x[0]), float(ds.y[1] - ds.y[0])
        return float(np.sum(ds.material_fraction.values[0] * r) * dx * dy)

    assert volume(coarse) == pytest.approx(volume(vessel), rel=0.05)
    with pytest.raises(ParameterError, match="coarsening factor"):
        hopper_ads.coarsen_flow(vessel, 1.5)


def test_fig09_shades_the_credible_interval_and_fig11_the_band():
    import matplotlib

    matplotlib.use("Agg")
    from granseg.plotting import hopper

    post = uncertainty.posterior(SWEEP, family(SWEEP), family(2e-3)[0], sigma=0.05)
    result = {"percolation_lengths": list(SWEEP), "errors": list(np.linspace(1, 2, SWEEP.size)),
              "S_opt": SWEEP[0], "error_opt": 1.0, "reference_kind": "test",
              "synthetic_twin": False, "posterior": post}
    ax = hopper.calibration(result).axes[0]
    spans = [p for p in ax.patches if p.get_alpha() == 0.3]
    assert len(spans) == 1
    ext = spans[0].get_window_extent().transformed(ax.transData.inverted()).intervalx
    assert tuple(ext) == pytest.approx((post["lower"] * 1e3, post["upper"] * 1e3))
    m = np.linspace(0.1, 0.9, 5)
    b = {**uncertainty.bands([(m, m * 0 + k) for k in range(5)]), "level": 0.9, "label": "b"}
    fig = hopper.curves([("run", m, m * 0 + 2.0)], title="t", bands=[b])
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert "b: 90 % band" in labels and "band median" in labels


def test_coverage_study_calibrates_every_twin_and_counts_the_covered():
    """On the small emptying vessel: a sweep on a 2x coarser grid, twins on the vessel's grid
    at a true S between swept values; every twin is calibrated, the count matches the rows,
    and the grid discrepancy measured at the swept S is the same for all."""
    from granseg import coverage
    from granseg.progress import Progress

    lines = []
    r = coverage.coverage_study(
        funnel_vessel(t_last=4.0), sweep=[0.5e-3, 1e-3, 2e-3, 4e-3], truths=[1.4e-3, 2.8e-3],
        seeds=[1, 2], discrepancy_S=2e-3, diffusivity=1e-8, initial_fines=0.2, noise=0.01,
        sample_fraction=0.1, coarsen=2, twin_coarsen=1, output_every=0.1,
        posterior={"grid_points": 201}, progress=Progress(lines.append, every=0.1))
    s, rows = r["summary"], r["rows"]
    assert s["n"] == len(rows) == 4 and s["runs"] == 7
    assert s["covered"] == sum(row["covered"] for row in rows)
    assert s["discrepancy_sigma"] > 0 and s["discrepancy_log_S"] >= 0
    for row in rows:
        assert 0.5e-3 <= row["lower_m"] < row["median_m"] < row["upper_m"] <= 4e-3
        assert row["covered"] == (row["lower_m"] <= row["true_percolation_length_m"]
                                  <= row["upper_m"])
    assert lines and "100.0 % done" in lines[-1]


def test_posterior_band_of_the_log_linear_family_is_b_times_the_spread_of_log_S():
    sigma = 0.05
    ref = family(2e-3)[0] + sigma * np.random.default_rng(4).standard_normal(A.size)
    post = uncertainty.posterior(SWEEP, family(SWEEP), ref, sigma=sigma, n_grid=2001)
    m = np.linspace(0.05, 0.95, A.size)
    b = uncertainty.posterior_band(SWEEP, [(m, x) for x in family(SWEEP)], post, n=4000, seed=2)
    u, sd = exact(ref, sigma)
    assert np.allclose(b["median"], A + B * u, atol=0.02 * sd)
    assert np.allclose(b["width"], 2 * Z90 * sd * np.abs(B), rtol=0.06)
