"""Beverloo study: the steady-phase discharge rate of the FEM hopper flow for several outlet
diameters, fitted to W = C rho sqrt(g) (D0 - k d)^n, beside the published discharge-rate
correlations (:mod:`granseg.discharge`)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .. import discharge
from ..discharge import orifice_froude
from ..errors import ConvergenceError
from ..fem.hopper import MASS_FLOW_INDEX, HopperConfig, run_discharge


def fit_beverloo(D0, W, density, gravity, k, d):
    """Fit W = C ρ √g (D0 − k d)^n: returns (n, C at the fitted n, C at n = 5/2)."""
    a = np.asarray(D0) - k * d
    n, lnc = np.polyfit(np.log(a), np.log(np.asarray(W) / (density * np.sqrt(gravity))), 1)
    c25 = float(np.exp(np.mean(np.log(np.asarray(W) / (density * np.sqrt(gravity) * a**2.5)))))
    return float(n), float(np.exp(lnc)), c25


def beverloo_study(cfg: HopperConfig, diameters=(0.020, 0.025, 0.030), *, k: float = 1.5,
                   discharged_fraction: float = 0.15, log=None, progress=None) -> dict:
    """Steady-phase discharge rates for several outlet diameters and the Beverloo fit.

    Each run opens the outlet and discharges ``discharged_fraction`` of its mass (the rate is
    steady from the opening on, cf. ``discharge.csv`` of a full run); W is the median over those
    stages. A stage after the opening that fails to converge ends that run at its last converged
    stage (``stages`` and ``end_reasons`` record it); a run needs one stage beyond the opening.
    Fits: W = C ρ √g (D0 − k d)^n with n free, C at n = 5/2, and the same with k = 0; the
    orifice Froude number of each run (:func:`granseg.discharge.orifice_froude`) beside the
    correlations of :func:`granseg.discharge.correlations` (Beverloo with and without k d,
    Rose & Tanaka, Brown & Richards, and Johanson where the run is in mass flow).
    ``progress`` (a :class:`granseg.progress.Progress`) hears each run as its part of the study,
    the settling and opening solves as 60 % of a run (their measured share in the full run: the
    run discharges a few stages only).
    """
    rates, walls, spread, stages, reasons, modes = [], [], [], [], [], []
    for i, D0 in enumerate(diameters):
        c = replace(cfg, outlet_diameter=float(D0), stop_mass_fraction=1 - discharged_fraction,
                    steady_window=(0.0, 1.0))
        part = None if progress is None else progress.part(
            i, len(diameters), f"outlet {i + 1} of {len(diameters)}, D0 = {D0 * 1e3:.1f} mm")
        r = run_discharge(c, keep_snapshots=False, log=log, stop_on_failure=True,
                          progress=part, opening_share=0.6)
        if len(r.rates) < 2:
            raise ConvergenceError(f"Beverloo study, outlet_diameter={D0!r}: only the opening "
                                   f"converged ({r.end_reason})")
        rates.append(r.steady_rate())
        spread.append(float(np.ptp(r.rates) / np.mean(r.rates)))
        walls.append(r.wall_time_s)
        stages.append(len(r.rates))
        reasons.append(r.end_reason)
        modes.append("mass" if r.index[0] > MASS_FLOW_INDEX else "funnel")
    n, c_fit, c25 = fit_beverloo(diameters, rates, cfg.density, cfg.gravity, k,
                                  cfg.particle_diameter)
    n0, _, c0 = fit_beverloo(diameters, rates, cfg.density, cfg.gravity, 0.0,
                              cfg.particle_diameter)
    return {
        "outlet_diameters_m": [float(d) for d in diameters],
        "discharge_rates_kg_s": rates,
        "rate_relative_spread": spread,
        "beverloo_reference_kg_s": [
            float(0.58 * cfg.density * np.sqrt(cfg.gravity) * (d - k * cfg.particle_diameter)
                  ** 2.5) for d in diameters],
        "beverloo_k": k,
        "particle_diameter_m": cfg.particle_diameter,
        "orifice_froude": [float(f) for f in orifice_froude(rates, diameters, cfg.density,
                                                            cfg.gravity)],
        "beverloo_froude": [float(f) for f in orifice_froude(
            [0.58 * cfg.density * np.sqrt(cfg.gravity) * (d - k * cfg.particle_diameter) ** 2.5
             for d in diameters], diameters, cfg.density, cfg.gravity)],
        "fitted_exponent": n,
        "fitted_C_free_exponent": c_fit,
        "C_at_exponent_2.5": c25,
        "fitted_exponent_k0": n0,
        "C_at_exponent_2.5_k0": c0,
        "beverloo_C_reference": 0.58,
        "flow_modes": modes,
        "correlations_froude": discharge.correlations(
            cfg.half_angle_deg, diameters, cfg.particle_diameter,
            mass_flow=all(m == "mass" for m in modes)),
        "correlation_sources": discharge.SOURCES,
        "wall_time_s": walls,
        "stages": stages,
        "end_reasons": reasons,
    }
