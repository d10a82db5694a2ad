"""Discharge-rate correlations of conical hoppers, compared through the orifice Froude number.

The orifice Froude number Fr = W / (ρ_b π D0²/4 √(g D0)) (:func:`granseg.fem.hopper.orifice_froude`)
puts a computed discharge rate W and the classical correlations on one scale. Sources, as
collected in the project's reference notes (formulae as commonly quoted):

* Beverloo et al., Chem. Eng. Sci. 15 (1961): W = C ρ_b √g (D0 − k d)^{5/2}, C = 0.58, k = 1.5
  (spheres), for flat-bottomed silos, valid for D0/d ≳ 6;
* the same without the empty annulus (k = 0), which incompressible continuum models approach;
* Brown & Richards' minimum-energy solution for a cone of half-angle θ:
  Fr = √[(1 − cos^{3/2} θ) / (2 sin³ θ)];
* Johanson's mass-flow solution, Fr = 1 / (2 √tan θ) (mass flow only).
"""

from __future__ import annotations

import math

BEVERLOO_C = 0.58
BEVERLOO_K = 1.5


def froude(W: float, D0: float, density: float, gravity: float) -> float:
    """Orifice Froude number of a discharge rate ``W`` (kg/s) through an outlet ``D0`` (m)."""
    return W / (density * math.pi / 4 * D0**2 * math.sqrt(gravity * D0))


def beverloo(D0: float, d: float, density: float, gravity: float, *, C: float = BEVERLOO_C,
             k: float = BEVERLOO_K) -> float:
    """Beverloo's discharge rate W = C ρ_b √g (D0 − k d)^{5/2}, kg/s (0 when D0 <= k d)."""
    return C * density * math.sqrt(gravity) * max(D0 - k * d, 0.0) ** 2.5


def compare(W: float, *, D0: float, d: float, density: float, gravity: float,
            half_angle_deg: float, mass_flow: bool) -> dict:
    """The computed rate against each correlation, and the one it is closest to.

    Returns
    -------
    dict
        ``froude`` (of W), ``rows``: ``[{name, source, froude, W_kg_s, ratio}]`` with
        ``ratio`` = W / W_correlation, and ``closest`` (the row with the smallest
        |log ratio|).
    """
    th = math.radians(half_angle_deg)
    fr_of = lambda w: froude(w, D0, density, gravity)  # noqa: E731
    w_of = lambda fr: fr * density * math.pi / 4 * D0**2 * math.sqrt(gravity * D0)  # noqa: E731
    rows = [
        ("Beverloo (C = 0.58, k = 1.5)", "Beverloo et al., Chem. Eng. Sci. 15 (1961)",
         beverloo(D0, d, density, gravity)),
        ("Beverloo without annulus (k = 0)", "Beverloo et al. (1961), k = 0",
         beverloo(D0, d, density, gravity, k=0.0)),
        ("Brown & Richards (minimum energy)", "Brown & Richards, cone half-angle",
         w_of(math.sqrt((1 - math.cos(th) ** 1.5) / (2 * math.sin(th) ** 3)))),
    ]
    if mass_flow:
        rows.append(("Johanson (mass flow)", "Johanson, 1 / (2 sqrt(tan theta))",
                     w_of(1.0 / (2.0 * math.sqrt(math.tan(th))))))
    out = [{"name": n, "source": s, "W_kg_s": w, "froude": fr_of(w),
            "ratio": W / w if w > 0 else math.inf} for n, s, w in rows]
    closest = min(out, key=lambda r: abs(math.log(r["ratio"])) if 0 < r["ratio"] < math.inf
                  else math.inf)
    return {"froude": fr_of(W), "rows": out, "closest": closest}
