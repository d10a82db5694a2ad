"""Beverloo fit and figure of the hopper discharge-rate study (granseg.fem.hopper)."""

import numpy as np
import pytest

from granseg.fem import hopper
from granseg.plotting import fem as fem_plots

RHO, G, D = 1500.0, 9.8, 2.24e-3


def _rates(C, n, k, D0):
    return C * RHO * np.sqrt(G) * (np.asarray(D0) - k * D) ** n


@pytest.mark.parametrize("C, n", [(0.58, 2.5), (1.1, 2.3)])
def test_fit_recovers_exact_power_law(C, n):
    D0 = np.array([0.020, 0.025, 0.030])
    n_fit, c_fit, c25 = hopper._fit_beverloo(D0, _rates(C, n, 1.5, D0), RHO, G, 1.5, D)
    assert n_fit == pytest.approx(n, rel=1e-10)
    assert c_fit == pytest.approx(C, rel=1e-10)
    if n == 2.5:
        assert c25 == pytest.approx(C, rel=1e-10)
    else:  # C at exponent 5/2 is a geometric mean over the outlets, not the fitted C
        assert abs(c25 - C) > 0.05


def test_fit_detects_wrong_empty_annulus():
    """Rates following k = 1.5 fitted with k = 0 give a steeper exponent than 5/2."""
    D0 = np.array([0.020, 0.025, 0.030])
    n0, _, _ = hopper._fit_beverloo(D0, _rates(0.58, 2.5, 1.5, D0), RHO, G, 0.0, D)
    assert n0 > 2.6


def _study(**extra):
    """A beverloo_study record with rates C = 1.1, n = 2.3 on 20/25/30 mm outlets."""
    D0 = [0.020, 0.025, 0.030]
    return {"scene": "hopper55", "rheology": "drucker_prager", "outlet_diameters_m": D0,
            "discharge_rates_kg_s": list(_rates(1.1, 2.3, 1.5, D0)),
            "beverloo_reference_kg_s": list(_rates(0.58, 2.5, 1.5, D0)), "beverloo_k": 1.5,
            "particle_diameter_m": D, "fitted_exponent": 2.3, "C_at_exponent_2.5": 1.1,
            "beverloo_C_reference": 0.58, **extra}


def test_beverloo_figure_draws_each_study():
    study = _study(orifice_froude=[0.9, 1.0, 1.1])
    fig = fem_plots.beverloo_figure([study])
    ax = fig.axes[0]
    model = ax.lines[0].get_ydata()
    assert np.allclose(model, study["discharge_rates_kg_s"])
    ref = ax.lines[1]  # Beverloo line evaluated on its own abscissae
    a = np.asarray(ref.get_xdata()) * 1e-3
    assert np.allclose(ref.get_ydata(), 0.58 * RHO * np.sqrt(G) * a**2.5)


def test_orifice_froude_is_one_for_the_free_fall_arch():
    """W = rho pi/4 D0^2 sqrt(g D0) (free fall from an arch of height D0/2 over the whole
    orifice) is Fr = 1; Beverloo's law at C = 0.58, k = 1.5 lies well below it."""
    D0 = np.array([0.020, 0.025, 0.030])
    w_arch = RHO * np.pi / 4 * D0**2 * np.sqrt(G * D0)
    assert np.allclose(hopper.orifice_froude(w_arch, D0, RHO, G), 1.0, rtol=1e-12)
    fr_bev = hopper.orifice_froude(_rates(0.58, 2.5, 1.5, D0), D0, RHO, G)
    assert np.allclose(fr_bev, 0.58 * 4 / np.pi * (1 - 1.5 * D / D0) ** 2.5, rtol=1e-12)
    assert np.all(fr_bev < 0.6)


def test_beverloo_figure_draws_the_free_fall_arch():
    arch = fem_plots.beverloo_figure([_study()]).axes[0].lines[2]
    d0 = np.asarray(arch.get_xdata()) * 1e-3 + 1.5 * D
    assert np.allclose(arch.get_ydata(), RHO * np.sqrt(G) * np.pi / 4 * d0**2.5)
