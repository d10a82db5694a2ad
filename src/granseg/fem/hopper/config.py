"""Hopper run parameters (:class:`HopperConfig`), the paper's two scenes and Jenike's
mass-flow bound."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ...errors import ParameterError
from ..hopper_mesh import (
    HopperGeometry,
)
from ..rheology import DruckerPrager, MuI

SCENES = {"hopper55": (55.0, 0.105), "hopper15": (15.0, 0.210)}


#: Flow-mode index (wall speed over axis speed, :func:`flow_mode_index`) above which a hopper is
#: said to discharge in mass flow.
MASS_FLOW_INDEX = 0.3


ASSUMED = "outlet_diameter=0.025 m, no cylindrical section, conical fill to the stated fill height"


@dataclass(frozen=True)
class HopperConfig:
    """Parameters of a hopper discharge run (SI units; angles in degrees).

    Geometry defaults follow the paper (half-angle, fill height) and, where it is silent, the
    assumed values recorded in :data:`ASSUMED`. Material: Table 4 of the paper.
    """

    half_angle_deg: float = 55.0
    fill_height: float = 0.105
    outlet_diameter: float = 0.025
    cylinder_height: float | None = None
    density: float = 1500.0
    friction_angle: float = 18.4
    cohesion: float = 0.0
    wall_friction: float = 0.31
    gravity: float = 9.8
    rheology: str = "drucker_prager"
    matching: str = "plane_strain"
    particle_diameter: float = 2.24e-3
    particle_density: float = 2520.0
    regularisation: float = 0.01
    viscosity_min: float = 0.2
    friction_eps: float = 1e-3
    pressure_smoothing: float = 5.0
    friction_eps_continuation: bool = True
    mesh_size: float = 0.005
    outlet_refine: float = 0.4
    surface_points: int = 33
    surface_scheme: str = "upwind"
    step_height: float | None = None
    step_mass_fraction: float = 0.03
    stop_mass_fraction: float = 0.003
    stop_rate_fraction: float = 0.02
    max_stages: int = 1200
    steady_window: tuple[float, float] = (0.1, 0.5)
    grid_dx: float = 1e-3
    export_samples: int = 60
    newton_tol: float = 1e-6
    newton_maxiter: int = 40
    assumed: str = ASSUMED

    def __post_init__(self):
        for name in ("density", "gravity", "regularisation", "friction_eps", "mesh_size",
                     "grid_dx", "particle_diameter", "particle_density"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(f"{name}={v!r} must be positive")
        if self.wall_friction < 0:
            raise ParameterError(f"wall_friction={self.wall_friction!r} must be >= 0")
        if not 0.0 <= self.stop_mass_fraction < 1.0:
            raise ParameterError(f"stop_mass_fraction={self.stop_mass_fraction!r} not in [0, 1)")
        if not 0.0 <= self.stop_rate_fraction < 1.0:
            raise ParameterError(f"stop_rate_fraction={self.stop_rate_fraction!r} not in [0, 1)")
        if self.surface_points < 4:
            raise ParameterError(f"surface_points={self.surface_points!r} must be >= 4")
        if self.surface_scheme not in ("upwind", "central"):
            raise ParameterError(f"surface_scheme={self.surface_scheme!r}; expected upwind or "
                                 "central")
        if self.rheology not in ("drucker_prager", "mu_i"):
            raise ParameterError(f"rheology={self.rheology!r}; expected drucker_prager or mu_i")
        _ = self.geometry  # validates the geometry

    @property
    def geometry(self) -> HopperGeometry:
        return HopperGeometry(self.half_angle_deg, self.outlet_diameter, self.fill_height,
                              self.cylinder_height)

    def material(self, lam: float | None = None):
        """The rheology object at regularisation ``lam`` (1/s; default the configured one)."""
        lam = self.regularisation if lam is None else lam
        if self.rheology == "mu_i":
            return MuI(friction_angle=self.friction_angle, particle_diameter=self.particle_diameter,
                       particle_density=self.particle_density, density=self.density,
                       regularisation=lam, matching=self.matching,
                       viscosity_min=self.viscosity_min)
        return DruckerPrager(friction_angle=self.friction_angle, cohesion=self.cohesion,
                             density=self.density, regularisation=lam, matching=self.matching,
                             viscosity_min=self.viscosity_min)

    def attrs(self) -> dict:
        """Flat run parameters for file attributes (``assumed`` included)."""
        out = {}
        for k, v in asdict(self).items():
            out[f"hopper_{k}"] = "none" if v is None else (list(v) if isinstance(v, tuple) else v)
        out["assumed"] = self.assumed
        return out


def scene_config(scene: str, **overrides) -> HopperConfig:
    """Default configuration of scene ``hopper55`` or ``hopper15``, with keyword overrides."""
    if scene not in SCENES:
        raise ParameterError(f"scene={scene!r}; expected one of {tuple(SCENES)}")
    angle, height = SCENES[scene]
    return HopperConfig(half_angle_deg=angle, fill_height=height, **overrides)


def jenike_critical_angle(wall_friction: float, effective_angle_deg: float) -> float:
    """Jenike's conical mass-flow bound θ_c (deg) (approximation used by Leung et al. 2019).

    β = ½[φ_w + asin(sin φ_w / sin δ)], θ_c = 90° − ½ acos[(1 − sin δ)/(2 sin δ)] − β, with
    φ_w = atan μ_w. Returns NaN where the formula has no solution (δ too small).
    """
    phi_w = np.arctan(wall_friction)
    sd = np.sin(np.radians(effective_angle_deg))
    with np.errstate(invalid="ignore"):
        beta = 0.5 * (phi_w + np.arcsin(np.sin(phi_w) / sd))
        theta = np.pi / 2 - 0.5 * np.arccos((1 - sd) / (2 * sd)) - beta
    return float(np.degrees(theta))
