"""Parameters of a drum run (:class:`DrumParameters`, SI units) and their reading from the
pipeline config (:func:`params_from_config`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ..rheology import DruckerPrager, MuI


@dataclass(frozen=True)
class DrumParameters:
    """All parameters of a drum flow run (SI units; defaults from the paper, Table 2).

    Parameters
    ----------
    radius : float
        R (m).
    fill_fraction : float
        Filled share of the disk area (1).
    omega : float
        Rotation rate (rad s-1), counter-clockwise.
    gravity : float
        g (m s-2) along -y.
    density, friction_angle, cohesion : float
        Bulk density (kg m-3), Mohr–Coulomb angle (deg), cohesion (Pa).
    wall_friction : float
        Coulomb wall friction coefficient mu_w (1).
    rheology : str
        ``drucker_prager`` or ``mu_i``.
    matching : str
        Mohr–Coulomb to Drucker–Prager matching (``plane_strain``: mu = sin phi; ``tan``).
    particle_diameter, particle_density : float
        d (m) and grain density rho_p (kg m-3) of μ(I) (rho_p [assumed]).
    regularisation : float
        Final lambda (s-1); continuation starts at ``regularisation_start``.
    viscosity_min : float
        Final eta_min (Pa s). A numerical floor needed for convergence (the near-surface skin
        has p -> 0 and, with inertia, cell Reynolds numbers >> 1 without it); it also acts as
        a Newtonian "collisional" viscosity and thickens the layer, so it is a model choice:
        Drucker–Prager runs at 3 mm gave delta0 ~ 13.0 mm at 0.05 Pa s and ~ 14.4 mm at
        0.1 Pa s (the default), and did not converge at 0.03 Pa s.
    viscosity_min_start : float
        eta_min during the lambda continuation, then lowered to ``viscosity_min``.
    pressure_smoothing : float
        Width (Pa) of the smooth positive part of p in the rheology and the wall law.
    size_surface : float
        Element size (m) in the flowing layer and spacing of the surface points.
    size_wall : float or None
        Element size deep in the bed (default 2.5 size_surface).
    refine_depth : float or None
        Depth (m) refined at size_surface (default 0.3 R).
    slip_regularisation : float
        Final eps (m s-1) of the wall friction law.
    slip_regularisation_start : float
        eps at the start of the continuation, lowered with lambda (log-linearly).
    wall_penalty : float
        No-penetration penalty (Pa s m-1).
    initial_angle : float
        Initial surface tilt (deg).
    kinematic_tol : float
        Steady-state threshold of ``max|u.n| / max|u|`` on the surface (1).
    cfl : float
        Time step as a fraction of ``size_surface / max|u_surface|``.
    dt_max : float
        Largest time step (s).
    min_steps : int
        Fewest time steps before steady state may be declared.
    max_surface_steps : int
        Limit of surface updates; reaching it without steady state raises ConvergenceError.
    newton_tol, newton_max_iter : float, int
        Newton tolerance (scaled residual) and iteration limit per solve.
    warm_start_size : float or None
        If coarser than ``size_surface``: first solve on that element size and start from its
        steady surface (the wall time includes the coarse run).
    inertia : bool
        Include rho (u . grad) u.
    yield_pressure : str
        Pressure in the yield stress and the wall friction: ``lithostatic`` (``rho g cos(theta)
        d``, d the distance below the current free surface, theta its chord angle) or ``solved``
        (the mixed formulation's pressure; Newton converges poorly with it, see the report).
    """

    radius: float = 0.075
    fill_fraction: float = 0.5
    omega: float = 0.75
    gravity: float = 9.8
    density: float = 1500.0
    friction_angle: float = 23.6
    cohesion: float = 0.0
    wall_friction: float = 0.324
    rheology: str = "drucker_prager"
    matching: str = "plane_strain"
    particle_diameter: float = 1e-3
    particle_density: float = 2500.0
    regularisation: float = 0.03
    regularisation_start: float = 10.0
    viscosity_min: float = 0.1
    viscosity_min_start: float = 1.0
    pressure_smoothing: float = 5.0
    size_surface: float = 0.003
    size_wall: float | None = None
    refine_depth: float | None = None
    slip_regularisation: float = 1e-3
    slip_regularisation_start: float = 1e-2
    wall_penalty: float = 1e7
    initial_angle: float = 25.0
    kinematic_tol: float = 0.01
    cfl: float = 0.5
    dt_max: float = 0.02
    min_steps: int = 5
    max_surface_steps: int = 400
    newton_tol: float = 1e-8
    newton_max_iter: int = 60
    line_search: int = 8
    warm_start_size: float | None = 0.006
    inertia: bool = True
    yield_pressure: str = "lithostatic"

    def __post_init__(self):
        for k in ("radius", "omega", "gravity", "density", "regularisation", "size_surface",
                  "slip_regularisation", "wall_penalty", "cfl", "kinematic_tol"):
            v = getattr(self, k)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(f"{k} must be > 0, got {v!r}")
        if not 0.05 <= self.fill_fraction <= 0.95:
            raise ParameterError(
                f"fill_fraction must be in [0.05, 0.95], got {self.fill_fraction!r}")
        if not self.wall_friction >= 0:
            raise ParameterError(f"wall_friction must be >= 0, got {self.wall_friction!r}")
        if self.yield_pressure not in ("lithostatic", "solved"):
            raise ParameterError(f"yield_pressure must be lithostatic or solved, got "
                                 f"{self.yield_pressure!r}")
        if self.rheology not in ("drucker_prager", "mu_i"):
            raise ParameterError(f"rheology must be drucker_prager or mu_i, got {self.rheology!r}")
        if self.size_surface > 0.2 * self.radius:
            raise ParameterError(f"size_surface={self.size_surface!r} m is too coarse for R")

    def make_rheology(self, lam: float | None = None):
        """The rheology object at regularisation ``lam`` (s-1; default the final value)."""
        lam = self.regularisation if lam is None else lam
        common = dict(friction_angle=self.friction_angle, density=self.density,
                      regularisation=lam, matching=self.matching,
                      viscosity_min=self.viscosity_min,
                      pressure_smoothing=self.pressure_smoothing)
        if self.rheology == "drucker_prager":
            return DruckerPrager(cohesion=self.cohesion, **common)
        return MuI(particle_diameter=self.particle_diameter,
                   particle_density=self.particle_density, **common)


def params_from_config(scene: dict, **overrides) -> DrumParameters:
    """Drum parameters from the ``scenes.drum`` block of the pipeline config (SI units).

    Reads ``geometry.radius``, ``geometry.fill_fraction``, ``rotation_rate``, ``gravity``,
    ``material.{density, friction_angle, cohesion, wall_friction}`` and, if present,
    ``flow.fem.regularisation``; keyword ``overrides`` set any :class:`DrumParameters` field.
    E, nu and the dilation angle are accepted in the config but do not enter (their measured
    effect: module notes and :mod:`granseg.fem.elastic`).
    """
    g = scene.get("geometry", {})
    m = scene.get("material", {})
    fem = scene.get("flow", {}).get("fem", {}) or {}
    kw = {}
    for key, src in (("radius", g.get("radius")), ("fill_fraction", g.get("fill_fraction")),
                     ("omega", scene.get("rotation_rate")), ("gravity", scene.get("gravity")),
                     ("density", m.get("density")), ("friction_angle", m.get("friction_angle")),
                     ("cohesion", m.get("cohesion")), ("wall_friction", m.get("wall_friction")),
                     ("regularisation", fem.get("regularisation"))):
        if src is not None:
            kw[key] = float(src)
    kw.update(overrides)
    return DrumParameters(**kw)
