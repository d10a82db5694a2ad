"""Advection-diffusion-segregation (ADS) solver for the fines concentration.

Public API: :data:`SCHEMES` (name -> scheme), :data:`DEFAULT_SCHEME`, :func:`solve` (flow field
-> concentration dataset), :func:`run` (file -> file, atomic) and the verification suite
:mod:`granseg.ads.verification`. Modules: :mod:`~granseg.ads.grid` (finite-volume grid, face
fluxes, projection), :mod:`~granseg.ads.schemes` (registry), :mod:`~granseg.ads.kernels`
(numba loops), :mod:`~granseg.ads.lw_numpy`, :mod:`~granseg.ads.stepping` (problem, steppers,
time marching), :mod:`~granseg.ads.steady` (implicit steady solver), :mod:`~granseg.ads.solver`.
"""

from . import verification
from .schemes import DEFAULT_SCHEME, SCHEMES
from .solver import run, solve

__all__ = ["DEFAULT_SCHEME", "SCHEMES", "run", "solve", "verification"]
