"""Beverloo fit and figure of the hopper discharge-rate study (granseg.studies.beverloo)."""

import numpy as np
import pytest

from granseg.plotting import fem as fem_plots
from granseg.studies import beverloo

RHO, G, D = 1500.0, 9.8, 2.24e-3


def _rates(C, n, k, D0):
    return C * RHO * np.sqrt(G) * (np.asarray(D0) - k * D) ** n


@pytest.mark.parametrize("C, n", [(0.58, 2.5), (1.1, 2.3)])
def test_fit_recovers_exact_power_law(C, n):
    D0 = np.array([0.020, 0.025, 0.030])
    n_fit, c_fit, c25 = beverloo.fit_beverloo(D0, _rates(C, n, 1.5, D0), RHO, G, 1.5, D)
    assert n_fit == pytest.approx(n, rel=1e-10)
    assert c_fit == pytest.approx(C, rel=1e-10)
    if n == 2.5:
        assert c25 == pytest.approx(C, rel=1e-10)
    else:  # C at exponent 5/2 is a geometric mean over the outlets, not the fitted C
        assert abs(c25 - C) > 0.05


def test_fit_detects_wrong_empty_annulus():
    """Rates following k = 1.5 fitted with k = 0 give a steeper exponent than 5/2."""
    D0 = np.array([0.020, 0.025, 0.030])
    n0, _, _ = beverloo.fit_beverloo(D0, _rates(0.58, 2.5, 1.5, D0), RHO, G, 0.0, D)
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


def test_beverloo_figure_draws_the_free_fall_arch():
    arch = fem_plots.beverloo_figure([_study()]).axes[0].lines[2]
    d0 = np.asarray(arch.get_xdata()) * 1e-3 + 1.5 * D
    assert np.allclose(arch.get_ydata(), RHO * np.sqrt(G) * np.pi / 4 * d0**2.5)


def test_beverloo_figure_draws_the_correlations_panel():
    """With the correlations recorded, panel (b) draws the model's Fr and each anchor, and
    the rate ratio text."""
    from granseg import discharge

    D0 = [0.020, 0.025, 0.030]
    studies = [_study(scene=s, half_angle_deg=a, orifice_froude=[f] * 3,
                      flow_modes=[m] * 3,
                      correlations_froude=discharge.correlations(a, D0, D, m == "mass"))
               for s, a, f, m in (("hopper55", 55.0, 1.0, "funnel"), ("hopper15", 15.0, 1.4,
                                                                       "mass"))]
    fig = fem_plots.beverloo_figure(studies, discharge.compare_rates(studies))
    ax = fig.axes[1]
    labels = [ln.get_label() for ln in ax.lines]
    assert "Johanson, mass flow (hopper15)" in labels
    assert "Johanson, mass flow (hopper55)" not in labels
    assert "Brown & Richards (hopper55)" in labels
    assert np.allclose(ax.lines[0].get_ydata(), discharge.beverloo_froude(np.array(D0), D))
    fem55 = next(ln for ln in ax.lines if ln.get_label().startswith("hopper55 FEM"))
    assert np.allclose(fem55.get_ydata(), 1.0)
    assert "W(15 deg) / W(55 deg)" in ax.texts[0].get_text()
