"""Discharged samples, x_i/x_f, the reference CSV contract, the S calibration and its
synthetic-twin recovery, on the small synthetic emptying vessel of test_hopper_ads_solver."""

import numpy as np
import pytest
from test_hopper_ads_solver import funnel_vessel

from granseg import hopper_ads
from granseg.errors import ContractError, ParameterError
from granseg.progress import Progress


@pytest.fixture(scope="module")
def vessel():
    return funnel_vessel(t_last=6.0)


def run(flow, S, c0=0.2, geometry="axisymmetric", D=1e-8):
    return hopper_ads.run_discharge(flow, diffusivity=D, percolation_length=S,
                                    initial_fines=c0, geometry=geometry, output_every=0.1)


def test_samples_account_for_every_species_over_the_discharge(vessel):
    ds = run(vessel, 1e-3)
    s = hopper_ads.discharge_samples(ds, 0.05)
    m, q = hopper_ads.cumulative(ds)
    full = int(m[-1] / 0.05)
    assert s["m_mid"].size == full + (m[-1] - 0.05 * full >= 0.2 * 0.05)
    # fines in the samples + the rest of the discharge + fines left in the vessel = initial
    V = 2 * np.pi * ds.x.values[None, :] * 1e-6 * np.ones((ds.sizes["y"], 1))
    c_end = np.nan_to_num(ds["concentration_small"].values[-1])
    phi_end = vessel["material_fraction"].values[-1]
    total = float((0.2 * vessel["material_fraction"].values[0] * V).sum())
    inside = float((c_end * phi_end * V).sum())
    out = q[-1] * float((vessel["material_fraction"].values[0] * V).sum())
    assert (inside + out) / total == pytest.approx(1.0, abs=5e-3)
    assert abs(ds.attrs["fines_relative_change"]) < 1e-12
    # samples tile the discharge: their fines add up to Q at the last sample's end
    size = s["m_end"] - s["m_start"]
    assert np.sum(s["fines"] * size) == pytest.approx(np.interp(s["m_end"][-1], m, q), rel=1e-9)


def _discharge(m_end, n=40, xf=0.1):
    """A synthetic ADS result: M(t) rising to ``m_end`` in ``n`` outputs, the outflow fines
    fraction rising linearly from 0.05 to 0.15 (so each sample's x_i is known exactly)."""
    import xarray as xr
    m = np.linspace(0.0, m_end, n + 1)
    f = 0.05 + 0.1 * m  # fines fraction of the output interval ending at m
    ds = xr.Dataset({"discharged_mass_fraction": ("time", m),
                     "discharged_fines_fraction": ("time", f)})
    ds.attrs["initial_fines"] = xf
    return ds


@pytest.mark.parametrize("m_end", [0.9974, 0.991, 0.9965])
def test_samples_cover_the_discharge_up_to_its_last_partial_sample(m_end):
    """A FEM discharge stops with a few tenths of a per cent left: the samples still cover
    >= 97 % of the load (the partial last sample is kept), tile it without gaps, and each
    sample's fines equal the discharged fines over its range."""
    ds = _discharge(m_end)
    s = hopper_ads.discharge_samples(ds, 0.05)
    assert s["m_end"][-1] == pytest.approx(m_end) and s["m_end"][-1] >= 0.97
    assert np.allclose(s["m_start"][1:], s["m_end"][:-1]) and s["m_start"][0] == 0.0
    m, q = hopper_ads.cumulative(ds)
    want = np.diff(np.interp(np.r_[s["m_start"], s["m_end"][-1]], m, q)) / (
        s["m_end"] - s["m_start"])
    assert np.allclose(s["fines"], want, rtol=1e-12)
    assert np.allclose(s["fines_ratio"], s["fines"] / 0.1)


def test_a_sliver_of_a_last_sample_is_left_out():
    """A last partial sample below ``last_min`` of a full one is not a sample."""
    s = hopper_ads.discharge_samples(_discharge(0.955), 0.05)
    assert s["m_end"][-1] == pytest.approx(0.95)
    s = hopper_ads.discharge_samples(_discharge(0.955), 0.05, last_min=0.05)
    assert s["m_end"][-1] == pytest.approx(0.955)
    with pytest.raises(ParameterError, match="last_min"):
        hopper_ads.discharge_samples(_discharge(0.955), 0.05, last_min=0.0)


def test_planar_and_axisymmetric_balances_differ(vessel):
    a = hopper_ads.discharge_samples(run(vessel, 1e-3), 0.05)
    p = hopper_ads.discharge_samples(run(vessel, 1e-3, geometry="planar"), 0.05)
    n = min(a["m_mid"].size, p["m_mid"].size)
    assert np.max(np.abs(a["fines_ratio"][:n] - p["fines_ratio"][:n])) > 1e-3


def test_percolation_enriches_the_first_samples_and_depends_on_S(vessel):
    x0 = hopper_ads.discharge_samples(run(vessel, 0.0), 0.05)["fines_ratio"]
    x1 = hopper_ads.discharge_samples(run(vessel, 2e-3), 0.05)["fines_ratio"]
    np.testing.assert_allclose(x0, 1.0, atol=1e-6)  # no segregation: every sample is the load
    assert x1[0] > 1.01  # fines percolate towards the outlet and leave first


def test_synthetic_twin_recovers_S_within_one_sweep_step(vessel, tmp_path):
    """The twin: the model on a 2x finer grid at S = 1.5 mm plus seeded noise; the sweep on the
    coarse grid must find its optimum within one sweep step of 1.5 mm."""
    fine = hopper_ads.refine_flow(vessel, 2)
    twin = hopper_ads.discharge_samples(run(fine, 1.5e-3), 0.05)
    x = hopper_ads.add_noise(twin["fines_ratio"], 0.005, seed=7)
    path = hopper_ads.write_curve_csv(tmp_path / "twin.csv", twin["m_mid"], x, {
        "source": "synthetic twin (test)", "kind": "synthetic twin",
        "percolation_length_m": 1.5e-3, "noise": "0.005"})
    rm, rx, header = hopper_ads.read_curve_csv(path)
    sweep = [0.0, 0.5e-3, 1.0e-3, 1.5e-3, 2.0e-3, 3.0e-3]
    errors = []
    for S in sweep:
        s = hopper_ads.discharge_samples(run(vessel, S), 0.05)
        errors.append(hopper_ads.mean_abs_difference(s["m_mid"], s["fines_ratio"], rm, rx))
    opt = hopper_ads.calibrate(sweep, errors)
    assert abs(opt["S_opt"] - 1.5e-3) <= opt["step"]
    assert errors[0] > 2 * opt["error_opt"]  # the sweep discriminates
    assert "synthetic twin, S = 1.5 mm" in hopper_ads.reference_kind(header)


def test_refined_flow_keeps_volume_and_outlet(vessel):
    fine = hopper_ads.refine_flow(vessel, 2)
    assert fine.sizes["x"] == 2 * vessel.sizes["x"] and fine.attrs["geometry"] == "axisymmetric"
    assert int(fine.outlet.values.sum()) == 4 * int(vessel.outlet.values.sum())


def test_shear_diffusivity_is_A_gamma_d2(vessel):
    D, g = hopper_ads.shear_diffusivity(vessel, coefficient=0.1, diameter=2e-3, gamma_min=0.0)
    assert g > 0 and D == pytest.approx(0.1 * g * 4e-6)


def test_reference_without_provenance_is_rejected(tmp_path):
    p = tmp_path / "ref.csv"
    p.write_text("mass_fraction_discharged,fines_ratio\n0.1,1.0\n")
    with pytest.raises(ContractError, match="source"):
        hopper_ads.read_curve_csv(p)
    p.write_text("# source: x\nm,x\n0.1,1.0\n")
    with pytest.raises(ContractError, match="columns"):
        hopper_ads.read_curve_csv(p)


@pytest.mark.parametrize("bad", [{"sample_fraction": 0.0}, {"sample_fraction": 1.5}])
def test_bad_sample_size_one_line_error(vessel, bad):
    ds = run(vessel, 1e-3)
    with pytest.raises(ParameterError, match="sample_fraction"):
        hopper_ads.discharge_samples(ds, **bad)


def test_single_snapshot_is_refused(vessel):
    with pytest.raises(ContractError, match="transient"):
        run(vessel.isel(time=[0]), 1e-3)


def test_surface_layer_marks_the_top_of_each_column(vessel):
    phi = vessel["material_fraction"].values[0]
    y = vessel.y.values
    dy = float(y[1] - y[0])
    tr = hopper_ads.surface_layer(vessel, 3 * dy)
    full = phi >= 0.5
    assert set(np.unique(tr)) <= {0.0, 1.0}
    assert np.all(tr[~full] == 0)
    for j in np.nonzero(full.any(axis=0))[0]:
        rows = np.nonzero(full[:, j])[0]
        top = rows.max()
        # the three top cells of a full column (centres within 3 dy of its top face)
        assert np.array_equal(np.nonzero(tr[:, j])[0], rows[rows >= top - 2])
    with pytest.raises(ParameterError, match="depth"):
        hopper_ads.surface_layer(vessel, 0.0)


def test_surface_tracer_without_segregation_is_passive_and_conserved(vessel):
    """S = 0: the tracer is only carried; what leaves plus what stays is what was marked, and the
    arrival measure picks the first sample holding surface material."""
    tr = hopper_ads.surface_layer(vessel, 0.003)
    ds = hopper_ads.run_discharge(vessel, diffusivity=1e-8, percolation_length=0.0,
                                  initial_fines=tr, output_every=0.1)
    assert abs(ds.attrs["fines_relative_change"]) < 1e-12
    s = hopper_ads.discharge_samples(ds, 0.05, initial_fines=1.0)
    assert np.all((s["fines"] >= -1e-12) & (s["fines"] <= 1 + 1e-12))
    seg = {"m_mid": s["m_mid"], "fines_ratio": 1.0 - 0.5 * s["fines"]}
    a = hopper_ads.arrival_comparison(seg, s, coarse_drop=0.02, tracer_share=0.04)
    k = int(np.argmax(s["fines"] >= 0.04))
    assert a["surface_tracer_arrival_m"] == s["m_mid"][k]
    assert a["coarse_arrival_m"] == s["m_mid"][int(np.argmax(s["fines"] >= 0.04))]
    with pytest.raises(ParameterError, match="tracer_share"):
        hopper_ads.arrival_comparison(seg, s, coarse_drop=0.02, tracer_share=1.5)


def test_order_sensitivity_runs_every_pair_and_finds_which_excess_leaves_first(vessel):
    """In the funnel vessel the fines percolate towards the outlet, so the fines excess leaves
    before the coarse excess for every S > 0; S = 0 segregates nothing (no excess, no order)."""
    seen = []
    rows = hopper_ads.order_sensitivity(vessel, [0.0, 2e-3], [1e-8, 1e-7], initial_fines=0.2,
                                        output_every=0.1, progress=Progress(seen.append))
    assert [(r["percolation_length_m"], r["diffusivity_m2_per_s"]) for r in rows] == [
        (0.0, 1e-8), (0.0, 1e-7), (2e-3, 1e-8), (2e-3, 1e-7)]
    # each run reports its end as its quarter of the grid, with its result
    ends = [ln for ln in seen if "excess first" in ln]
    assert [ln.split(" % done")[0] for ln in ends] == [
        "progress:  25.0", "progress:  50.0", "progress:  75.0", "progress: 100.0"]
    assert "run 4 of 4, S = 0.002 m, D = 1e-07 m2/s: fines excess first" in ends[-1]
    for r in rows[:2]:
        assert r["fines_excess"] < 1e-9 and r["coarse_excess"] < 1e-9
        assert r["first"] == "none"
    for r in rows[2:]:
        assert r["first"] == "fines" and min(r["fines_excess"], r["coarse_excess"]) > 1e-4
        assert r["fines_excess_mean_m"] < r["coarse_excess_mean_m"]
        assert abs(r["fines_relative_change"]) < 1e-12


def test_order_sensitivity_without_values_is_refused(vessel):
    with pytest.raises(ParameterError, match="S and D values"):
        hopper_ads.order_sensitivity(vessel, [], [1e-8], initial_fines=0.2)


@pytest.mark.parametrize("factor", [0, 1.5, -2])
def test_refinement_factor_must_be_a_positive_integer(vessel, factor):
    with pytest.raises(ParameterError, match="refinement factor must be a positive integer"):
        hopper_ads.refine_flow(vessel, factor)
    with pytest.raises(ParameterError, match="coarsening factor must be a positive integer"):
        hopper_ads.coarsen_flow(vessel, factor)
    assert hopper_ads.refine_flow(vessel, 1.0).x.size == vessel.x.size  # a whole float is 1
