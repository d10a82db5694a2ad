"""Regularised viscoplastic rheologies for dense granular flow (shared by drum and hoppers).

Incompressible dense flow with a pressure-dependent yield stress is written as a generalised
Newtonian fluid, deviatoric stress ``tau = 2 eta D(u)``, with the effective viscosity

.. math::

    \\eta = \\frac{\\mu p_+ + c_{eff}}{\\sqrt{\\dot\\gamma^2 + \\lambda^2}} + \\eta_{min},
    \\qquad \\dot\\gamma^2 = 2\\, D:D ,

so that ``|tau| = sqrt(tau:tau / 2) -> mu p + c_eff`` once ``gamma_dot >> lambda`` (Drucker–Prager
yield) and the material creeps with viscosity ``~ mu p / lambda`` below yield. ``gamma_dot`` is
defined so that it equals ``|du/dy|`` in simple shear; ``D`` includes the hoop strain rate
``u_r / r`` in axisymmetric flow, so these functions are geometry-agnostic: the weak forms compute
``gamma_dot^2`` and call the rheology.

Mohr–Coulomb matching. For plane, isochoric flow (dilation angle ~ 0) the Mohr–Coulomb criterion
``(s1 - s3)/2 = (s1 + s3)/2 sin(phi) + c cos(phi)`` is exactly the Drucker–Prager criterion above
with ``p`` the in-plane mean pressure (the mixed formulation's Lagrange multiplier in 2-D) and
``mu = sin(phi)``, ``c_eff = c cos(phi)`` (``matching="plane_strain"``, default). ``"tan"`` gives
``mu = tan(phi)``, ``c_eff = c`` (simple-shear-on-a-plane reading) for comparison. Elastic constants
(E, nu) do not enter: the flow is rate-controlled and the elastic strains ``~ p / E ~ 1e-4`` are
negligible next to the flowing strains; dilation is zero (isochoric; the paper has 0.1 deg). The
measured effect of both on the drum is in :mod:`granseg.fem.elastic`.

The μ(I) rheology (Jop, Forterre & Pouliquen, Nature 441, 2006) is the second, selectable model:
``mu(I) = mu_s + (mu_2 - mu_s) / (I0 / I + 1)``, ``I = gamma_dot d / sqrt(p / rho_p)``, with
Jop et al.'s glass-bead values ``mu_2 - mu_s = tan(32.76 deg) - tan(20.9 deg)``, ``I0 = 0.279``
unless given.

Public API (stable; imported by the drum and hopper scenes)
-----------------------------------------------------------
``friction_coefficient(phi_deg, matching)``, ``DruckerPrager(...)``, ``MuI(...)``,
``make_rheology(name, **kw)``; every rheology has ``.viscosity(gamma_dot_sq, p)`` returning
``(eta, d eta / d gamma_dot_sq, d eta / d p)`` (arrays, SI units) for Newton linearisation, and
``.describe()`` (a dict of attributes for output files). ``coulomb_wall(slip, pn, mu_w, eps)``
returns the regularised Coulomb wall traction and its derivatives.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..errors import ParameterError

MATCHINGS = ("plane_strain", "tan")


def friction_coefficient(phi_deg: float, matching: str = "plane_strain") -> float:
    """Drucker–Prager friction coefficient ``mu`` matched to Mohr–Coulomb angle ``phi_deg`` (deg).

    ``plane_strain``: ``mu = sin(phi)`` (exact for plane isochoric flow);
    ``tan``: ``mu = tan(phi)``.
    """
    if not 0.0 < phi_deg < 90.0:
        raise ParameterError(f"friction angle must be in (0, 90) deg, got {phi_deg!r}")
    if matching == "plane_strain":
        return float(np.sin(np.radians(phi_deg)))
    if matching == "tan":
        return float(np.tan(np.radians(phi_deg)))
    raise ParameterError(f"matching must be one of {MATCHINGS}, got {matching!r}")


def positive_part(p, floor: float = 0.0, smoothing: float = 0.0, form: str = "root"):
    """``max(p, floor)`` (Pa) and its derivative; smoothed over ``smoothing`` (Pa) if > 0.

    The smooth forms keep Newton's method quadratic where the pressure changes sign (free
    surfaces, contact lines, the orifice), with ``q = p - floor`` and ``s = smoothing``:
    ``form="root"``, ``floor + (q + sqrt(q^2 + s^2)) / 2`` (the drum's rheology and wall law),
    within ``s / 2`` of the sharp value; ``form="softplus"``, ``floor + s ln(1 + e^(q/s))`` (the
    hoppers' pressure in the viscosity and the wall friction), within ``s ln 2``.
    """
    q = np.asarray(p, float) - floor
    if smoothing > 0.0:
        if form == "softplus":
            z = q / smoothing
            return floor + smoothing * np.logaddexp(0.0, z), 0.5 * (1.0 + np.tanh(0.5 * z))
        if form != "root":
            raise ParameterError(f"positive part form must be 'root' or 'softplus', got {form!r}")
        root = np.sqrt(q**2 + smoothing**2)
        return floor + 0.5 * (q + root), 0.5 * (1.0 + q / root)
    active = q > 0
    return np.where(active, q, 0.0) + floor, active.astype(float)


def check_positive(name: str, value: float, allow_zero: bool = False) -> float:
    """``value`` as a float; :class:`ParameterError` unless it is finite and > 0 (>= 0 with
    ``allow_zero``)."""
    value = float(value)
    ok = value >= 0.0 if allow_zero else value > 0.0
    if not (ok and np.isfinite(value)):
        raise ParameterError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return value


@dataclass(frozen=True)
class DruckerPrager:
    """Regularised rigid-plastic Drucker–Prager viscosity matched to Mohr–Coulomb.

    Parameters
    ----------
    friction_angle : float
        Internal friction angle phi (deg).
    cohesion : float
        Cohesion c (Pa).
    density : float
        Bulk density rho (kg m-3); used by callers for gravity and inertia.
    regularisation : float
        lambda (s-1); converged velocity fields need lambda far below the imposed rates.
    matching : str
        ``"plane_strain"`` (mu = sin phi) or ``"tan"`` (mu = tan phi).
    viscosity_min : float
        eta_min (Pa s) added for conditioning where p -> 0 (free surface).
    viscosity_max : float
        Upper cap (Pa s) on the plastic part; ``inf`` for none.
    pressure_floor : float
        p_+ = max(p, pressure_floor) (Pa); tensile pressures carry no friction.
    pressure_smoothing : float
        Width (Pa) of a smooth positive part (see :func:`positive_part`); 0 = sharp.
    """

    friction_angle: float = 23.6
    cohesion: float = 0.0
    density: float = 1500.0
    regularisation: float = 0.03
    matching: str = "plane_strain"
    viscosity_min: float = 1e-2
    viscosity_max: float = np.inf
    pressure_floor: float = 0.0
    pressure_smoothing: float = 0.0

    def __post_init__(self):
        friction_coefficient(self.friction_angle, self.matching)
        check_positive("cohesion", self.cohesion, allow_zero=True)
        check_positive("density", self.density)
        check_positive("regularisation", self.regularisation)
        check_positive("viscosity_min", self.viscosity_min, allow_zero=True)
        if not self.viscosity_max > 0:
            raise ParameterError(f"viscosity_max must be > 0, got {self.viscosity_max!r}")
        check_positive("pressure_floor", self.pressure_floor, allow_zero=True)
        check_positive("pressure_smoothing", self.pressure_smoothing, allow_zero=True)

    name = "drucker_prager"

    @property
    def mu(self) -> float:
        """Friction coefficient (1)."""
        return friction_coefficient(self.friction_angle, self.matching)

    @property
    def cohesion_eff(self) -> float:
        """Cohesive yield stress c_eff (Pa)."""
        if self.matching == "plane_strain":
            return self.cohesion * float(np.cos(np.radians(self.friction_angle)))
        return self.cohesion

    def with_regularisation(self, lam: float) -> DruckerPrager:
        """A copy with regularisation ``lam`` (s-1), for continuation."""
        return DruckerPrager(**{**asdict(self), "regularisation": lam})

    def viscosity(self, gamma_dot_sq, p):
        """Effective viscosity and its derivatives.

        Parameters
        ----------
        gamma_dot_sq : array
            ``2 D:D`` (s-2).
        p : array
            Pressure (Pa), compressive positive.

        Returns
        -------
        eta, deta_dg2, deta_dp : arrays
            Pa s, Pa s3, s (zero derivatives where a cap or floor is active).
        """
        g2 = np.asarray(gamma_dot_sq, float)
        pp, dpp = positive_part(p, self.pressure_floor, self.pressure_smoothing)
        gr = np.sqrt(g2 + self.regularisation**2)
        eta_p = (self.mu * pp + self.cohesion_eff) / gr
        deta_dg2 = -0.5 * eta_p / gr**2
        deta_dp = self.mu * dpp / gr
        capped = eta_p > self.viscosity_max
        if np.any(capped):
            eta_p = np.where(capped, self.viscosity_max, eta_p)
            deta_dg2 = np.where(capped, 0.0, deta_dg2)
            deta_dp = np.where(capped, 0.0, deta_dp)
        return eta_p + self.viscosity_min, deta_dg2, deta_dp

    def describe(self) -> dict:
        """Attributes recording the model in output files."""
        d = {f"rheology_{k}": v for k, v in asdict(self).items()}
        d.update(rheology="drucker_prager", rheology_mu=self.mu)
        return d


#: Jop, Forterre & Pouliquen (Nature 441, 2006), glass beads: mu_s = tan 20.9 deg,
#: mu_2 = tan 32.76 deg, I0 = 0.279.
JOP_DELTA_MU = float(np.tan(np.radians(32.76)) - np.tan(np.radians(20.9)))
JOP_I0 = 0.279


@dataclass(frozen=True)
class MuI:
    """Regularised μ(I) viscosity ``eta = mu(I) p_+ / gamma_r + eta_min``.

    ``gamma_r = sqrt(gamma_dot^2 + lambda^2)`` and ``I = gamma_r d sqrt(rho_p / p_+)``.

    Parameters
    ----------
    friction_angle : float
        phi (deg); ``mu_s`` is matched to it as for :class:`DruckerPrager`.
    particle_diameter : float
        d (m).
    particle_density : float
        rho_p (kg m-3), the grain material density in ``I``.
    delta_mu : float
        mu_2 - mu_s (1), Jop et al. by default.
    inertial_number_0 : float
        I0 (1).
    density : float
        Bulk density (kg m-3).
    regularisation, matching, viscosity_min, pressure_floor
        As for :class:`DruckerPrager`; ``pressure_floor`` must be > 0 (I diverges at p = 0).
    """

    friction_angle: float = 23.6
    particle_diameter: float = 1e-3
    particle_density: float = 2500.0
    delta_mu: float = JOP_DELTA_MU
    inertial_number_0: float = JOP_I0
    density: float = 1500.0
    regularisation: float = 0.03
    matching: str = "tan"
    viscosity_min: float = 1e-2
    pressure_floor: float = 1.0
    cohesion: float = 0.0
    pressure_smoothing: float = 0.0

    name = "mu_i"

    def __post_init__(self):
        friction_coefficient(self.friction_angle, self.matching)
        for k in ("particle_diameter", "particle_density", "delta_mu", "inertial_number_0",
                  "density", "regularisation", "pressure_floor"):
            check_positive(k, getattr(self, k))
        check_positive("viscosity_min", self.viscosity_min, allow_zero=True)
        if self.cohesion != 0.0:
            raise ParameterError(f"mu(I) is cohesionless here; cohesion={self.cohesion!r}")

    @property
    def mu(self) -> float:
        """Static friction coefficient mu_s (1)."""
        return friction_coefficient(self.friction_angle, self.matching)

    def with_regularisation(self, lam: float) -> MuI:
        """A copy with regularisation ``lam`` (s-1), for continuation."""
        return MuI(**{**asdict(self), "regularisation": lam})

    def viscosity(self, gamma_dot_sq, p):
        """Effective viscosity and derivatives; same contract as :meth:`DruckerPrager.viscosity`."""
        g2 = np.asarray(gamma_dot_sq, float)
        pp, dpp = positive_part(p, self.pressure_floor, self.pressure_smoothing)
        gr = np.sqrt(g2 + self.regularisation**2)
        inertial = gr * self.particle_diameter * np.sqrt(self.particle_density / pp)
        i0 = self.inertial_number_0
        mu = self.mu + self.delta_mu * inertial / (i0 + inertial)
        dmu_di = self.delta_mu * i0 / (i0 + inertial) ** 2
        eta = mu * pp / gr
        deta_dgr = pp / gr**2 * (dmu_di * inertial - mu)
        deta_dg2 = deta_dgr / (2.0 * gr)
        deta_dp = dpp * (mu - 0.5 * dmu_di * inertial) / gr
        return eta + self.viscosity_min, deta_dg2, deta_dp

    def inertial_number(self, gamma_dot_sq, p):
        """I (1) for diagnostics."""
        pp = np.maximum(np.asarray(p, float), self.pressure_floor)
        return np.sqrt(np.asarray(gamma_dot_sq, float)) * self.particle_diameter * np.sqrt(
            self.particle_density / pp)

    def describe(self) -> dict:
        """Attributes recording the model in output files."""
        d = {f"rheology_{k}": v for k, v in asdict(self).items()}
        d.update(rheology="mu_i", rheology_mu=self.mu)
        return d


RHEOLOGIES = {"drucker_prager": DruckerPrager, "mu_i": MuI}


def make_rheology(name: str, **kwargs):
    """Build a rheology by name (``drucker_prager`` or ``mu_i``) from keyword parameters."""
    try:
        cls = RHEOLOGIES[name]
    except KeyError:
        raise ParameterError(f"rheology must be one of {tuple(RHEOLOGIES)}, got {name!r}") from None
    try:
        return cls(**kwargs)
    except TypeError as exc:
        raise ParameterError(f"bad parameter for rheology {name!r}: {exc}") from None


def coulomb_wall(slip, pn, mu_w: float, eps: float, pressure_smoothing: float = 0.0):
    """Regularised Coulomb wall friction ``t = mu_w pn_+ s / sqrt(s^2 + eps^2)``.

    Parameters
    ----------
    slip : array
        Tangential velocity of the material relative to the wall, ``s`` (m s-1).
    pn : array
        Normal (compressive) stress on the wall (Pa); tension carries no friction.
    mu_w : float
        Wall friction coefficient (1).
    eps : float
        Regularisation velocity (m s-1): below it the wall sticks viscously.
    pressure_smoothing : float
        Width (Pa) of the smooth positive part of ``pn`` (0 = sharp).

    Returns
    -------
    t, dt_ds, dt_dpn : arrays
        Magnitude of the resisting traction (Pa, opposing ``s``) and its derivatives.
    """
    s = np.asarray(slip, float)
    pp, dpp = positive_part(pn, 0.0, pressure_smoothing)
    root = np.sqrt(s**2 + eps**2)
    phi = s / root
    t = mu_w * pp * phi
    dt_ds = mu_w * pp * eps**2 / root**3
    dt_dpn = mu_w * phi * dpp
    return t, dt_ds, dt_dpn


@dataclass(frozen=True)
class Newtonian:
    """Constant viscosity (Pa s) fluid of ``density`` (kg m-3); for verification problems."""

    viscosity_value: float = 1.0
    density: float = 1.0

    name = "newtonian"

    def viscosity(self, gamma_dot_sq, p):
        """``(eta, 0, 0)`` broadcast to the shape of ``gamma_dot_sq``."""
        z = np.zeros_like(np.asarray(gamma_dot_sq, float))
        return z + self.viscosity_value, z, z

    def describe(self) -> dict:
        return {"rheology": "newtonian", "rheology_viscosity": self.viscosity_value}
