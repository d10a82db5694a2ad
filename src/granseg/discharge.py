"""Discharge-rate correlations for hoppers, in orifice Froude number form.

The mass discharge rate W of a hopper with a circular outlet of diameter D0 is compared through
the orifice Froude number, the mean orifice speed at bulk density over the free-fall speed:

.. math:: Fr = \\frac{W}{\\rho_b \\, (\\pi D_0^2/4) \\sqrt{g D_0}}

(:func:`orifice_froude`); Fr = 1 is Hagen's free-fall arch over the whole orifice. The anchors,
formulae as commonly quoted in the literature (the originals were not checked here; see the
project's reference facts), each with its range of validity:

- **Beverloo** (Beverloo, Leniger & van de Velde, Chem. Eng. Sci. 15, 1961): flat-bottomed bins,
  ``W = C rho_b sqrt(g) (D0 - k d)^(5/2)``, C = 0.58, k = 1.5, so
  ``Fr = C (4/pi) (1 - k d / D0)^(5/2)``; with k = 0 (no empty annulus) ``Fr = 0.74``.
- **Rose & Tanaka** (The Engineer 202, 1956): a conical hopper discharges faster than a flat
  bottom by ``F = (tan theta tan phi_d)^(-0.35)`` for ``theta < 90 deg - phi_d``, else 1; theta
  the cone half-angle from the vertical, phi_d the angle of the stagnant-zone boundary of the flat
  bottom to the horizontal (not measured here: a stated range).
- **Brown & Richards** (minimum-energy solution, Trans. Instn Chem. Engrs 38, 1960), cone,
  no annulus: ``Fr = sqrt[(1 - cos^(3/2) theta) / (2 sin^3 theta)]`` (``1/sqrt 2`` flat).
- **Johanson** (Trans. SME 232, 1965), mass flow in a cone, cohesionless, no air effects:
  ``W = rho_b A sqrt(D0 g / (4 tan theta))``, so ``Fr = 1 / (2 sqrt(tan theta))``; valid only
  where the hopper discharges in mass flow.
"""

from __future__ import annotations

import numpy as np

from .errors import ParameterError

BEVERLOO_C, BEVERLOO_K = 0.58, 1.5
#: Rose & Tanaka's stagnant-zone angle phi_d (deg to the horizontal), a stated range [assumed]
ROSE_TANAKA_PHI_D = (45.0, 60.0)

SOURCES = {
    "beverloo": "Beverloo, Leniger & van de Velde, Chem. Eng. Sci. 15 (1961): "
                "W = C rho_b sqrt(g) (D0 - k d)^(5/2), C = 0.58, k = 1.5; flat-bottomed bins",
    "beverloo_k0": "Beverloo's law with k = 0 (no empty annulus): Fr = 0.58 (4/pi)",
    "rose_tanaka": "Rose & Tanaka, The Engineer 202 (1956): Beverloo times "
                   "F = (tan theta tan phi_d)^-0.35 for theta < 90 deg - phi_d, else 1; "
                   f"phi_d {ROSE_TANAKA_PHI_D[0]:g}-{ROSE_TANAKA_PHI_D[1]:g} deg [assumed]",
    "brown_richards": "Brown & Richards, Trans. Instn Chem. Engrs 38 (1960), minimum-energy "
                      "solution for a cone: Fr = sqrt[(1 - cos^1.5 theta) / (2 sin^3 theta)]",
    "johanson": "Johanson, Trans. SME 232 (1965), mass flow in a cone: "
                "Fr = 1 / (2 sqrt(tan theta)); mass flow only",
    "note": "formulae as commonly quoted; the original papers were not checked",
}


def _angle(theta_deg) -> np.ndarray:
    t = np.asarray(theta_deg, float)
    if np.any(~np.isfinite(t)) or np.any(t <= 0.0) or np.any(t > 90.0):
        raise ParameterError(f"cone half-angle theta={theta_deg!r} deg must be in (0, 90]")
    return np.radians(t)


def orifice_froude(W, D0, density, gravity):
    """Mean orifice speed over the free-fall speed, Fr = W / (ρ π D0²/4 √(g D0)).

    Fr = 1 is Hagen's free-fall arch at full bulk density: material falls freely from an arch
    of height D0/2 (speed √(g D0)) across the whole orifice. Beverloo's C = 0.58 with k = 1.5
    corresponds to Fr = 0.58 (4/π) (1 − k d/D0)^{5/2}, lower because the measured flow has an
    empty annulus of width ~k d/2 and dilates at the orifice."""
    D0 = np.asarray(D0, float)
    return np.asarray(W, float) / (density * np.pi / 4 * D0**2 * np.sqrt(gravity * D0))


def beverloo_froude(D0, d, C: float = BEVERLOO_C, k: float = BEVERLOO_K):
    """Beverloo's law as an orifice Froude number, ``C (4/pi) (1 - k d / D0)^(5/2)``."""
    return C * 4.0 / np.pi * np.clip(1.0 - k * d / np.asarray(D0, float), 0.0, None) ** 2.5


def rose_tanaka_factor(theta_deg, phi_d_deg):
    """Rose & Tanaka's hopper factor ``(tan theta tan phi_d)^-0.35`` (theta < 90 - phi_d),
    else 1."""
    t, p = _angle(theta_deg), np.radians(np.asarray(phi_d_deg, float))
    return np.where(t < np.pi / 2 - p, (np.tan(t) * np.tan(p)) ** -0.35, 1.0)


def brown_richards_froude(theta_deg):
    """Brown & Richards' minimum-energy cone, ``sqrt[(1 - cos^1.5 t) / (2 sin^3 t)]``."""
    t = _angle(theta_deg)
    return np.sqrt((1.0 - np.cos(t) ** 1.5) / (2.0 * np.sin(t) ** 3))


def johanson_froude(theta_deg):
    """Johanson's mass-flow cone, ``1 / (2 sqrt(tan theta))``."""
    t = _angle(theta_deg)
    return 1.0 / (2.0 * np.sqrt(np.tan(t)))


def correlations(theta_deg: float, D0, d: float, mass_flow: bool,
                 phi_d=ROSE_TANAKA_PHI_D) -> dict:
    """Orifice Froude number of every anchor for a cone of half-angle ``theta_deg`` and the
    outlets ``D0`` (m), particle diameter ``d`` (m): lists per outlet (Rose & Tanaka as a
    ``[low, high]`` pair over ``phi_d``; Johanson ``None`` unless ``mass_flow``)."""
    D0 = np.atleast_1d(np.asarray(D0, float))
    bev = beverloo_froude(D0, d)
    f = sorted(float(rose_tanaka_factor(theta_deg, p)) for p in phi_d)
    n = D0.size
    return {
        "beverloo": bev.tolist(),
        "beverloo_k0": [float(beverloo_froude(1.0, 0.0, k=0.0))] * n,
        "rose_tanaka": [[float(b * f[0]), float(b * f[-1])] for b in bev],
        "brown_richards": [float(brown_richards_froude(theta_deg))] * n,
        "johanson": [float(johanson_froude(theta_deg))] * n if mass_flow else [None] * n,
    }


def rate_ratio_range(theta_a: float, theta_b: float, phi_d=ROSE_TANAKA_PHI_D) -> dict:
    """Ratio W(theta_a) / W(theta_b) at equal outlet that each anchor predicts (Beverloo 1;
    Rose & Tanaka over ``phi_d``; Brown & Richards; Johanson only if both are mass flow, so
    not given) and their overall range."""
    rt = [float(rose_tanaka_factor(theta_a, p) / rose_tanaka_factor(theta_b, p)) for p in phi_d]
    out = {"beverloo": 1.0, "rose_tanaka": [min(rt), max(rt)],
           "brown_richards": float(brown_richards_froude(theta_a)
                                   / brown_richards_froude(theta_b))}
    vals = [1.0, *rt, out["brown_richards"]]
    out["range"] = [min(vals), max(vals)]
    return out


def compare_rates(studies: list[dict]) -> list[dict]:
    """The model's rate ratio between hoppers of different cone angles at each common outlet
    (records of :func:`granseg.studies.beverloo.beverloo_study` with ``half_angle_deg`` and
    ``scene``), the shallower cone over the steeper, beside :func:`rate_ratio_range`."""
    out = []
    by_angle = sorted(studies, key=lambda s: s["half_angle_deg"])
    for i, a in enumerate(by_angle):
        for b in by_angle[i + 1:]:
            if a["half_angle_deg"] == b["half_angle_deg"]:
                continue
            wb = dict(zip(b["outlet_diameters_m"], b["discharge_rates_kg_s"], strict=True))
            common = [(d, w, wb[d]) for d, w in zip(a["outlet_diameters_m"],
                                                    a["discharge_rates_kg_s"], strict=True)
                      if d in wb]
            anchors = rate_ratio_range(a["half_angle_deg"], b["half_angle_deg"])
            ratios = [wa / wbb for _, wa, wbb in common]
            out.append({
                "scenes": [a["scene"], b["scene"]],
                "half_angles_deg": [a["half_angle_deg"], b["half_angle_deg"]],
                "outlet_diameters_m": [d for d, *_ in common],
                "model_ratio": ratios,
                "correlations": anchors,
                "model_within_range": [anchors["range"][0] <= r <= anchors["range"][1]
                                       for r in ratios],
            })
    return out


def compare(W: float, *, D0: float, d: float, density: float, gravity: float,
            half_angle_deg: float, mass_flow: bool, phi_d=ROSE_TANAKA_PHI_D) -> dict:
    """A computed rate ``W`` (kg/s) through an outlet ``D0`` (m) against each anchor, and the
    one it is closest to.

    Returns
    -------
    dict
        ``froude`` (of W), ``rows``: ``[{name, source, froude, W_kg_s, ratio}]`` with
        ``ratio = W / W_anchor`` (Rose & Tanaka at both ends of ``phi_d``; Johanson only in
        mass flow), and ``closest`` (the row with the smallest ``|log ratio|``).
    """
    rows = [("Beverloo (C = 0.58, k = 1.5)", "beverloo", float(beverloo_froude(D0, d))),
            ("Beverloo without annulus (k = 0)", "beverloo_k0",
             float(beverloo_froude(D0, d, k=0.0)))]
    rows += [(f"Rose & Tanaka (phi_d = {p:g} deg)", "rose_tanaka",
              float(beverloo_froude(D0, d) * rose_tanaka_factor(half_angle_deg, p)))
             for p in phi_d]
    rows.append(("Brown & Richards (minimum energy)", "brown_richards",
                 float(brown_richards_froude(half_angle_deg))))
    if mass_flow:
        rows.append(("Johanson (mass flow)", "johanson", float(johanson_froude(half_angle_deg))))
    w_of = lambda fr: fr * density * np.pi / 4 * D0**2 * np.sqrt(gravity * D0)  # noqa: E731
    out = [{"name": n, "source": SOURCES[key], "froude": fr, "W_kg_s": w_of(fr),
            "ratio": W / w_of(fr) if fr > 0 else np.inf} for n, key, fr in rows]
    closest = min(out, key=lambda r: abs(np.log(r["ratio"])) if 0 < r["ratio"] < np.inf
                  else np.inf)
    return {"froude": float(orifice_froude(W, D0, density, gravity)), "rows": out,
            "closest": closest}
