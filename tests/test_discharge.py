"""Hopper discharge-rate correlations as orifice Froude numbers (granseg.discharge), checked
against their closed forms at angles where they are known."""

import numpy as np
import pytest

from granseg import discharge
from granseg.errors import ParameterError

RHO, G, D = 1500.0, 9.8, 2.24e-3


def test_orifice_froude_is_one_for_the_free_fall_arch():
    """W = rho pi/4 D0^2 sqrt(g D0) (free fall from an arch of height D0/2 over the whole
    orifice) is Fr = 1; Beverloo's law at C = 0.58, k = 1.5 lies well below it."""
    D0 = np.array([0.020, 0.025, 0.030])
    w_arch = RHO * np.pi / 4 * D0**2 * np.sqrt(G * D0)
    assert np.allclose(discharge.orifice_froude(w_arch, D0, RHO, G), 1.0, rtol=1e-12)
    w_bev = 0.58 * RHO * np.sqrt(G) * (D0 - 1.5 * D) ** 2.5
    fr_bev = discharge.orifice_froude(w_bev, D0, RHO, G)
    assert np.allclose(fr_bev, discharge.beverloo_froude(D0, D), rtol=1e-12)
    assert np.all(fr_bev < 0.6)
    assert discharge.beverloo_froude(0.025, D, k=0.0) == pytest.approx(0.58 * 4 / np.pi)


def test_brown_richards_flat_bottom_and_cones():
    """Flat bottom (90 deg): (1 - 0) / 2 -> 1/sqrt 2; the closed form at 15 deg."""
    assert discharge.brown_richards_froude(90.0) == pytest.approx(1 / np.sqrt(2), rel=1e-12)
    t = np.radians(15.0)
    exact = np.sqrt((1 - np.cos(t) ** 1.5) / (2 * np.sin(t) ** 3))
    assert discharge.brown_richards_froude(15.0) == pytest.approx(exact, rel=1e-12)
    assert discharge.brown_richards_froude(15.0) == pytest.approx(1.21, abs=0.005)
    assert discharge.brown_richards_froude(55.0) == pytest.approx(0.72, abs=0.005)
    # steeper cones discharge faster (the formula has a shallow minimum near 60 deg, 0.2 %
    # below the flat bottom)
    fr = discharge.brown_richards_froude(np.array([10.0, 15.0, 30.0, 45.0, 55.0]))
    assert np.all(np.diff(fr) < 0)


def test_johanson_and_rose_tanaka():
    # tan 45 deg = 1: Fr = 1/2
    assert discharge.johanson_froude(45.0) == pytest.approx(0.5, rel=1e-12)
    assert discharge.johanson_froude(15.0) == pytest.approx(0.966, abs=0.001)
    # Rose & Tanaka: (tan theta tan phi_d)^-0.35 below 90 - phi_d, 1 above
    assert discharge.rose_tanaka_factor(15.0, 45.0) == pytest.approx(
        np.tan(np.radians(15.0)) ** -0.35, rel=1e-12)
    assert discharge.rose_tanaka_factor(55.0, 45.0) == 1.0
    assert discharge.rose_tanaka_factor(44.9, 45.0) > 1.0
    with pytest.raises(ParameterError, match="theta=95"):
        discharge.johanson_froude(95)


def test_correlations_and_rate_ratio_of_the_two_hoppers():
    c15 = discharge.correlations(15.0, [0.02, 0.025], D, mass_flow=True)
    c55 = discharge.correlations(55.0, [0.02, 0.025], D, mass_flow=False)
    assert c55["johanson"] == [None, None] and c15["johanson"][0] == pytest.approx(0.966, 1e-3)
    lo, hi = c15["rose_tanaka"][1]
    assert 1.3 < lo / c15["beverloo"][1] < hi / c15["beverloo"][1] < 1.6
    assert c55["rose_tanaka"][1] == [c55["beverloo"][1]] * 2  # no factor at 55 deg
    r = discharge.rate_ratio_range(15.0, 55.0)
    assert r["range"][0] == 1.0  # Beverloo has no angle dependence
    assert r["range"][1] == pytest.approx(1.21 / 0.717, rel=0.01)  # Brown & Richards
    studies = [{"scene": "a", "half_angle_deg": 55.0, "outlet_diameters_m": [0.02, 0.025],
                "discharge_rates_kg_s": [0.2, 0.36]},
               {"scene": "b", "half_angle_deg": 15.0, "outlet_diameters_m": [0.025, 0.03],
                "discharge_rates_kg_s": [0.51, 0.81]}]
    (cmp,) = discharge.compare_rates(studies)
    assert cmp["scenes"] == ["b", "a"] and cmp["outlet_diameters_m"] == [0.025]
    assert cmp["model_ratio"] == [pytest.approx(0.51 / 0.36)]
    assert cmp["model_within_range"] == [True]
