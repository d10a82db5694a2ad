"""Work-precision and stability-map helpers: metrics on known fields, real tiny runs."""

import numpy as np
import pytest

from granseg.studies import common, stability
from granseg.studies import work_precision as wp


def test_restrict_and_field_error_on_known_fields():
    fine = np.arange(16.0).reshape(4, 4)
    fine[0, 0] = np.nan  # not material
    r = wp.restrict(fine, 2)
    assert r[0, 0] == pytest.approx((1 + 4 + 5) / 3)
    assert r[1, 1] == pytest.approx((10 + 11 + 14 + 15) / 4)
    coarse = r + 0.25
    assert wp.field_error(coarse, fine) == pytest.approx(0.25)
    with pytest.raises(ValueError, match="multiple"):
        wp.field_error(np.zeros((3, 3)), fine)


def test_fit_order_recovers_a_power_law():
    n = np.array([8, 16, 32, 64])
    assert wp.fit_order(n, 3.0 * n**-2.0) == pytest.approx(2.0)


def _rows(scheme, const, times):
    return [{"case": "lens-drum", "scheme": scheme, "role": "study", "wall_time_s": t,
             "error": const / t} for t in times]


def test_equal_time_ratio_interpolates_and_extrapolates():
    rows = _rows("a", 1.0, [1, 2, 4, 8]) + _rows("b", 20.0, [2, 4, 8, 16])
    r = wp.equal_time_ratio(rows, "a", "b")
    assert not r["extrapolated"]
    assert r["ratio_min"] == pytest.approx(0.05) and r["ratio_max"] == pytest.approx(0.05)
    assert r["overlap_s"] == pytest.approx((2.0, 8.0))
    assert r["share_at_target"] == 1.0 and r["target_from_s"] == pytest.approx(2.0)
    r = wp.equal_time_ratio(rows, "a", "b", target=0.01)
    assert r["share_at_target"] == 0.0 and np.isnan(r["target_from_s"])
    rows = _rows("a", 1.0, [1, 2]) + _rows("b", 3.0, [10, 20])
    r = wp.equal_time_ratio(rows, "a", "b")
    assert r["extrapolated"] and r["ratio_median"] == pytest.approx(1 / 3)


def test_exact_rows_converge_for_the_default_scheme():
    rows = wp.ads_exact_rows([8, 16, 32, 64], ["muscl-vanleer"])
    logistic = [r for r in rows if r["case"] == "steady-logistic"]
    assert [r["resolution"] for r in logistic] == [8, 16, 32, 64]
    assert logistic[0]["observed_order"] > 1.5
    assert all(r["wall_time_s"] > 0 and r["mass_error"] < 1e-10 for r in rows)


def test_exact_rows_read_from_the_verification_table_are_the_runs_they_replace(tmp_path):
    """The exact-solution runs the ADS verification made are this study's runs: read back
    from the verification table they give the errors a run here gives, to the last bit; the
    runs the table lacks (here the Gray-Thornton ones) still run here."""
    from granseg import io
    from granseg.ads import verification as v

    fn, lab = v.CASES["steady-logistic"]
    table = tmp_path / "ads.csv"
    io.write_csv(v._rows("muscl-vanleer", "steady-logistic", fn, [8, 16], lab), table,
                 columns=v.COLUMNS)
    measured = wp.verification_runs(common.read_csv(table))
    assert set(measured) == {("muscl-vanleer", "steady-logistic", 8),
                             ("muscl-vanleer", "steady-logistic", 16)}
    assert wp.ads_exact_cost([8, 16], ["muscl-vanleer"], measured) == pytest.approx(
        wp.RUN_COST["gray-thornton"](8) + wp.RUN_COST["gray-thornton"](16))
    read = wp.ads_exact_rows([8, 16], ["muscl-vanleer"], measured=measured)
    ran = wp.ads_exact_rows([8, 16], ["muscl-vanleer"])
    for a, b in zip(read, ran, strict=True):
        assert (a["case"], a["resolution"]) == (b["case"], b["resolution"])
        for k in ("error", "mass_error", "min_c", "max_c", "observed_order"):
            assert a[k] == b[k]
        assert a["timed_by"] == ("ADS verification" if a["case"] == "steady-logistic"
                                 else "work-precision study")
        assert a["wall_time_s"] > 0 and a["cpu_time_s"] > 0


def test_drum_rows_use_both_references():
    prob = dict(radius=0.075, delta0=14.8e-3, omega=0.75, diffusivity=16.1e-6,
                percolation_length=0.29e-3, initial_fines=0.5, t_end=0.5)
    rows = wp.ads_drum_rows([8, 12, 16, 24], 48, ["muscl-vanleer", "liu-lax-wendroff"], **prob)
    refs = [r for r in rows if r["role"] == "reference"]
    assert {r["scheme"] for r in refs} == {"muscl-vanleer", "liu-lax-wendroff", "muscl-minmod"}
    study = [r for r in rows if r["role"] == "study"]
    assert len(study) == 8
    assert all(r["error_vs_muscl-vanleer"] > 0 and r["error_vs_liu-lax-wendroff"] > 0
               and r["error_vs_muscl-minmod"] > 0 for r in study)
    # the conservation bound: zero (round-off) for the conservative scheme, not for the paper's
    bound = {r["scheme"]: r["error_lower_bound_conservation"] for r in study}
    assert bound["muscl-vanleer"] < 1e-12 < bound["liu-lax-wendroff"]
    assert all(r["error_lower_bound_conservation"] <= r["error_vs_muscl-vanleer"] + 1e-12
               for r in study)
    default = [r["error"] for r in study if r["scheme"] == "muscl-vanleer"]
    assert default[-1] < default[0]
    with pytest.raises(ValueError, match="multiple"):
        wp.ads_drum_rows([10], 48, ["muscl-vanleer"], **prob)


def test_drum_runs_timed_in_fresh_processes(monkeypatch):
    """Each study run is timed again in fresh processes: a row reports the median of its
    timings and their range, the references are timed once, and a process whose run ends in
    another field is refused."""
    prob = dict(radius=0.075, delta0=14.8e-3, omega=0.75, diffusivity=16.1e-6,
                percolation_length=0.29e-3, initial_fines=0.5, t_end=0.2)
    seen = {}
    real = wp.fresh_process_times

    def spy(runs, problem, processes, digests=None):
        seen["times"] = real(runs, problem, processes, digests)
        return seen["times"]

    monkeypatch.setattr(wp, "fresh_process_times", spy)
    rows = wp.ads_drum_rows([8, 12], 24, ["upwind", common.LW_FLUX_VARIANT],
                            timing_processes=3, **prob)
    study = [r for r in rows if r["role"] == "study"]
    assert len(seen["times"]) == 2 and all(len(t) == 4 for t in seen["times"])
    for i, r in enumerate(study):
        walls = [t[i][0] for t in seen["times"]]
        assert r["timing_processes"] == 3
        assert r["wall_time_s_min"] <= r["wall_time_s"] <= r["wall_time_s_max"]
        # three timings, the two fresh ones among them: min, median and max are those three
        three = [r["wall_time_s_min"], r["wall_time_s"], r["wall_time_s_max"]]
        for w in walls:
            assert w in three
            three.remove(w)
    assert all("timing_processes" not in r for r in rows if r["role"] == "reference")
    runs = [("upwind", 8)]
    with pytest.raises(RuntimeError, match="another field"):
        real(runs, prob, 1, ["0" * 40])
    c, _, _ = wp.drum_run(8, "upwind", **prob)
    assert len(real(runs, prob, 1, [wp.field_digest(c)])[0]) == 1


def test_stability_rows_record_failures_and_verdicts(tmp_path):
    """A rejected step and a forced step both become rows with the error's message; a good
    run is bounded and conservative."""
    from granseg.flows import analytic

    flow = analytic.lens_drum(radius=0.075, delta0=14.8e-3, omega=0.75, nx=16, ny=16)
    coef = {k: stability.DRUM[k] for k in ("diffusivity", "percolation_length", "initial_fines")}
    ok = stability.run_case("ads", "t", "p", 1, "muscl-vanleer", "16x16", flow, t_end=0.5,
                            **coef)
    assert ok["bounded"] and ok["conservative"] and ok["failure_mode"] == ""
    bad = stability.run_case("ads", "t", "p", 1, "muscl-vanleer", "16x16", flow, t_end=0.5,
                             dt=10.0, **coef)
    assert bad["failure_mode"] == "StabilityError" and "stability limit" in bad["message"]
    forced = stability.forced_run(flow, "muscl-vanleer", 3.0, t_end=1.0, **coef)
    assert forced["failure_mode"] == "StabilityError" and "left [0, 1]" in forced["message"]
    path = common.write_csv([ok, bad], tmp_path / "map.csv")
    back = common.read_csv(path)
    assert back[0]["bounded"] == "true" and back[1]["failure_mode"] == "StabilityError"


def test_froude_omega():
    assert stability.froude_omega(1e-2, 0.075) ** 2 * 0.075 / 9.8 == pytest.approx(1e-2)


def test_study_figures_from_rows():
    from granseg.plotting import studies

    ads = [{"case": c, "scheme": s, "role": "study", "resolution": str(n),
            "wall_time_s": str(0.01 * n), "error": str(1.0 / n),
            "error_vs_liu-lax-wendroff": str(2.0 / n)}
           for c in ("steady-logistic", "lens-drum") for s in ("a", "b") for n in (8, 16, 32)]
    fem = [{"case": "fem-drum", "role": "study", "resolution": str(h), "wall_time_s": str(1 / h),
            "error": "0.1", "velocity_l2_rel": "0.2", "profile_error": "0.01"}
           for h in (0.012, 0.009)]
    fig = studies.figure_work_precision(ads, fem)
    assert len(fig.axes) == 3
    rows = [{"study": "ads", "case": "x", "value": "1", "scheme": "a",
             "failure_mode": m, "converged": ""}
            for m in ("", "clipping (bounded only by clipping)", "StabilityError")]
    assert [studies.outcome(r) for r in rows] == ["ok", "clipped", "stopped with error"]
    assert studies.figure_stability_map(rows) is not None


def test_fem_cases_with_the_same_parameters_run_once(monkeypatch):
    """The base case on two axes of the FEM map (lambda = 0.03 s-1 and cohesion = 0 Pa are
    both the base parameters) is one run: the second row takes it over and says so."""
    from types import SimpleNamespace

    import granseg.fem.drum as fd

    calls = []

    def fake_solve(p, progress=None):
        calls.append(p)
        return SimpleNamespace(u=np.zeros(3), history={"newton_total": 7, "surface_steps": 3,
                                                       "newton_iterations": [2, 3, 2]})

    monkeypatch.setattr(fd, "solve_drum", fake_solve)
    monkeypatch.setattr(fd, "summary", lambda sol: {"kinematic_residual": 0.0,
                                                    "area_error": 1e-4, "delta0_m": 0.013,
                                                    "repose_angle_deg": 24.0})
    rows = stability.fem_rows(lambdas=(0.03,), angles=(), cohesions=(0.0, 50.0), froudes=(),
                              coarse=(), cfls=())
    assert len(calls) == 2 and len(rows) == 3
    lam, c0, c50 = rows
    assert c0["parameter"].startswith("cohesion") and c0["value"] == 0.0
    assert "same parameters" in c0["message"] and "same parameters" not in c50["message"]
    for k in ("converged", "iterations", "time_to_solution_s", "fines_relative_change"):
        assert c0[k] == lam[k]
