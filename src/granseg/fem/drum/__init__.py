"""The rotating-drum scene: steady plane granular flow with a computed free surface.

Physics. A drum of radius ``R`` filled to ``fill_fraction`` rotates counter-clockwise at ``omega``
about its axis; gravity is ``-g e_y``. In the lab frame the flow is steady: the bed is lifted by
the wall and flows down a thin surface layer. Unknowns are velocity and pressure of an
incompressible regularised viscoplastic continuum (:mod:`granseg.fem.rheology`: Drucker–Prager
matched to the Mohr–Coulomb angle, or μ(I)) with inertia, solved with Taylor–Hood P2/P1 elements
and Newton's method (:mod:`granseg.fem.forms`), after continuation in the regularisation rate
lambda and in the viscosity floor eta_min. The drum wall has no penetration and regularised Coulomb
friction ``mu_w`` against the rotating wall. The pressure that sets the yield stress and the wall's
normal stress is, by default, the lithostatic estimate ``rho g cos(theta) d`` (d the distance below
the current computed surface, theta its chord angle; exact for a uniform inclined layer): with the
solved pressure in the yield stress Newton's method did not converge on this problem
(``yield_pressure="solved"`` keeps that option). The momentum balance uses the solved pressure. The
free surface is traction-free and **computed**: it must be a streamline of the steady flow
(kinematic condition ``u . n = 0``). It is found by quasi-steady pseudo-time steps of the surface
polyline with its normal velocity, ``dX/dtau = (u . n) n``, a steady Newton solve after each step
on the moved mesh (harmonic mesh motion with the wall vertices sliding on the circle; gmsh
remeshing if an element would invert), with the contact points sliding on the wall and a uniform
normal shift restoring the material area after each step. Steady state is declared when ``max |u .
n| / max |u|`` on the surface falls below ``kinematic_tol``.

Elastic constants and dilation. E, nu and the dilation angle psi of the paper's Mohr–Coulomb model
do not enter: the flow is isochoric and rigid-plastic. Their effect is measured, not argued, by
``check_elastic_constants`` (:mod:`granseg.fem.elastic`, :mod:`granseg.fem.evp_layer`;
``results/drum/flow/elastic_check.json``), which re-solves the stored state on its own mesh and
free surface with ``div u = sin(psi) gamma_dot - u . grad(p) / K`` and compares a 1-D
elasto-viscoplastic flowing layer with the rigid one; the measured changes are in that file
and the README, not here (numbers in docstrings go stale).

Definitions of the reported figures:

- ``delta0_m``: flowing-layer thickness, the depth below the free surface, along the surface normal,
  at which the lab-frame streamwise velocity changes sign (the layer base of the thin-layer
  kinematics); maximum over stations along the surface. ``delta_centre_m`` is its value at the
  surface midpoint.
- ``repose_angle_deg``: dynamic angle of repose, the slope of a least-squares line through the
  surface points in the central half of the surface (``|s| < L / 2``); the chord angle is also
  given.
- ``kinematic_residual``: ``max |u . n| / max |u|`` over the surface vertices, the contact points
  excluded (the contact lines are velocity singularities of a rotating wall).

Public API: :class:`DrumParameters`, :func:`solve_drum` -> :class:`DrumSolution`,
:func:`summary`, :func:`write_outputs`, :func:`restore_drum` (a stored run read back),
:func:`surface_profile`, :func:`figure4_data`, :func:`write_initial_mesh` and
:func:`read_initial_mesh` (the starting mesh of :func:`starting_mesh` as the mesh step stores it
and the solve reads it); the mesh study of Table 1 is
:func:`granseg.studies.mesh_convergence.drum_mesh_study`.
"""

from __future__ import annotations

from .measures import (  # noqa: F401
    figure4_data,
    layer_depth,
    lens_surface_velocity,
    summary,
    surface_frame,
    surface_profile,
)
from .output import (  # noqa: F401
    export_fields,
    read_initial_mesh,
    run,
    write_figure4,
    write_initial_mesh,
    write_outputs,
)
from .params import (  # noqa: F401
    DrumParameters,
    params_from_config,
)
from .restore import restore_drum  # noqa: F401
from .solve import (  # noqa: F401
    DrumSolution,
    flow_problem,
    kinematic_residual,
    solve_drum,
    starting_mesh,
    starting_mesh_record,
)
from .surface import (  # noqa: F401
    initial_surface,
    lithostatic_pressure,
    section_area,
)
