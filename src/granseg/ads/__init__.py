"""Advection-diffusion-segregation (ADS) solver for the fines concentration.

Public API: :data:`SCHEMES` (name -> scheme), :data:`DEFAULT_SCHEME`, :func:`solve` (flow field
-> concentration dataset), :func:`run` (file -> file, atomic; read and written with netCDF4
itself, so a run from the command line never imports xarray) and the verification suite
:mod:`granseg.ads.verification`.

Modules, each importing only those listed before it:

- :mod:`~granseg.ads.grid`: finite-volume grid, face fluxes, shear, projection;
- :mod:`~granseg.ads.problem`: the discrete problem (a flow field discretised for the schemes);
- :mod:`~granseg.ads.fv_kernels`, :mod:`~granseg.ads.moving_kernels`,
  :mod:`~granseg.ads.lw_kernels`: the compiled (numba) loops; :mod:`~granseg.ads.lw_numpy`: the
  paper's update in plain NumPy;
- :mod:`~granseg.ads.cut_cell`: thin-cell merging and redistribution of an emptying vessel;
- :mod:`~granseg.ads.finite_volume`: the finite-volume schemes and their steppers;
- :mod:`~granseg.ads.lax_wendroff`: the paper's Lax-Wendroff scheme and its stepper;
- :mod:`~granseg.ads.schemes`: the registry of named schemes (imports the schemes, never the
  reverse);
- :mod:`~granseg.ads.stepping`: time marching; :mod:`~granseg.ads.steady`: the implicit steady
  solver;
- :mod:`~granseg.ads.solver`: :func:`solve` and :func:`run`; :mod:`~granseg.ads.projection`:
  projected fluxes computed once per flow; :mod:`~granseg.ads.verification`.
"""

from . import verification
from .projection import project_flow, write_projection
from .schemes import DEFAULT_SCHEME, SCHEMES
from .solver import run, solve

__all__ = ["DEFAULT_SCHEME", "SCHEMES", "project_flow", "run", "solve", "verification",
           "write_projection"]
