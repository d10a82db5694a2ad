"""ADS schemes against exact solutions (each case states its exact solution in
granseg.ads.verification); observed orders by log-log fits, conservation, boundedness."""

import numpy as np
import pytest

import granseg.ads as ads
from granseg.ads import verification as v


def test_steady_logistic_profile_second_order_for_default_scheme():
    """c(z) = 1/(1 + A e^{Pe z}), Pe = S gamma h / D = 5, c0 = 0.3: order >= 1.8 over 3 grids."""
    grids = [12, 24, 48]
    errors = [v.steady_logistic(ads.DEFAULT_SCHEME, n)["error"] for n in grids]
    order = v._fit_order(grids, errors)
    assert order >= 1.8, (errors, order)
    assert errors[-1] < 1e-4


def test_steady_logistic_upwind_is_first_order():
    grids = [12, 24, 48]
    errors = [v.steady_logistic("upwind", n)["error"] for n in grids]
    assert 0.8 < v._fit_order(grids, errors) < 1.2


@pytest.mark.parametrize("scheme", ["muscl-vanleer", "muscl-minmod", "upwind"])
def test_gray_thornton_shocks_bounded_and_placed(scheme):
    """D = 0: pure-fines layer below y = w c0 t, pure-large above y = h - w (1 - c0) t; the
    computed fronts lie within two cells of these, with no value outside [0, 1]."""
    r = v.gray_thornton(scheme, 40)
    assert r["front_error_cells"] < 2.0
    assert r["min_c"] >= 0.0 and r["max_c"] <= 1.0
    assert r["mass_error"] < 1e-12


def test_gray_thornton_plateau_has_no_overshoot():
    """Between the fronts the exact solution is c0: below the mid-point of the two fronts the
    computed c never drops under c0 (it only rises towards the fines layer), above it c never
    exceeds c0 (it only falls towards the pure-large layer), i.e. no over- or undershoot."""
    from granseg.flows import analytic

    p = v.LAYER
    ny, w, h, c0 = 60, p["S"] * p["gamma"], p["h"], p["c0"]
    t = 0.3 * h / w
    flow = analytic.sheared_layer(height=h, length=h / ny, shear_rate=p["gamma"], nx=2, ny=ny)
    ds = ads.solve(flow, diffusivity=0.0, percolation_length=p["S"], initial_fines=c0,
                   t_end=t)
    c = ds["concentration_small"].isel(time=-1).values[:, 0]
    y = ds.y.values
    mid = 0.5 * (w * c0 * t + h - w * (1 - c0) * t)
    assert np.all(c[y < mid] >= c0 - 1e-12) and np.all(c[y > mid] <= c0 + 1e-12)
    assert c.min() >= 0.0 and c.max() <= 1.0


@pytest.mark.parametrize("geometry, n", [("planar", 40), ("axisymmetric", 20)])
@pytest.mark.parametrize("scheme", ["muscl-vanleer", "upwind"])
def test_closed_vessel_conserves_each_species(geometry, n, scheme):
    """sum c V and sum (1 - c) V are constant to round-off (<= 1e-12 relative); a uniform
    state stays uniform in the projected (divergence-free) field."""
    r = v.closed_vessel(scheme, n, geometry, t_end=0.5)
    assert r["mass_error"] <= 1e-12
    assert r["error"] <= (1e-12 if geometry == "planar" else 1e-9)
    assert r["min_c"] >= 0.0 and r["max_c"] <= 1.0


def test_rotating_blob_stays_bounded_without_clipping():
    """A c = 1 disk in solid-body rotation returns after one turn; the default scheme (which has
    no clipping) keeps every value in [0, 1] up to round-off, and refining reduces the error."""
    coarse = v.rotating_blob(ads.DEFAULT_SCHEME, 32)
    fine = v.rotating_blob(ads.DEFAULT_SCHEME, 64)
    for r in (coarse, fine):
        assert r["min_c"] >= -1e-15 and r["max_c"] <= 1.0 + 1e-15
        assert r["mass_error"] <= 1e-12
    assert fine["error"] < 0.75 * coarse["error"]


def test_paper_scheme_numpy_and_numba_agree():
    """The plain-NumPy and the numba implementations of eq. (6) give the same field."""
    a = v.rotating_blob("liu-lax-wendroff", 24, turns=0.25)
    b = v.rotating_blob("liu-lax-wendroff-numpy", 24, turns=0.25)
    assert a["error"] == pytest.approx(b["error"], rel=1e-12, abs=1e-15)
    from granseg.flows import analytic

    flow = analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=32, ny=32)
    out = [ads.solve(flow, diffusivity=16.1e-6, percolation_length=0.29e-3, initial_fines=0.5,
                     t_end=0.2, scheme=s)["concentration_small"].values
           for s in ("liu-lax-wendroff", "liu-lax-wendroff-numpy")]
    np.testing.assert_allclose(out[0], out[1], rtol=0, atol=1e-13)


def test_emptying_vessel_case_is_exact_for_finite_volume_schemes():
    r = v.emptying_vessel(ads.DEFAULT_SCHEME, 6)
    assert r["error"] < 1e-10 and r["mass_error"] < 1e-13


def test_run_cases_rows_cover_every_scheme_and_case(monkeypatch):
    small = {"steady-logistic": [6, 12], "gray-thornton-shocks": [6, 12],
             "closed-vessel-planar": [12], "closed-vessel-axisymmetric": [6],
             "rotating-blob": [12], "emptying-vessel": [4], "steady-logistic-implicit": [6, 12]}
    monkeypatch.setattr(v, "GRIDS", {k: (g, g) for k, g in small.items()})
    rows = v.run_cases(quick=True)
    assert {(r["scheme"], r["case"]) for r in rows} == {
        (s, c) for s in ads.SCHEMES for c in v.CASES}
    assert all(set(r) == set(v.COLUMNS) for r in rows)
    ok = [r for r in rows if not r["note"].startswith("not applicable")]
    assert all(np.isfinite(r["error"]) and r["wall_time_s"] > 0 for r in ok)
    na = [r for r in rows if r["note"].startswith("not applicable")]
    assert {r["case"] for r in na} <= {"closed-vessel-axisymmetric", "emptying-vessel",
                                       "steady-logistic-implicit"}
    assert all(r["scheme"].startswith("liu-lax-wendroff") for r in na)
