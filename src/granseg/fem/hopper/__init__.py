"""Discharge of a conical hopper: quasi-static axisymmetric flow with a descending free surface.

Physics. Dense granular material (bulk density ρ) as an incompressible regularised viscoplastic
fluid, Drucker–Prager yield |τ| = μ p matched to the Mohr–Coulomb friction angle φ (μ = sin φ,
cohesion c = 0; :mod:`granseg.fem.rheology`), Coulomb friction μ_w on the cone wall, gravity g
along −z and inertia ρ (u·∇)u, which sets the flow near the orifice where the pressure (and with
it the plastic strength) falls to zero. The elastic constants and the dilation angle of the
paper's elasto-plastic model do not enter a rigid-plastic, isochoric flow model (their effect is
measured on the drum by :mod:`granseg.fem.elastic`).

Method. Hopper discharge is slow everywhere but in the orifice region, where the material
adjusts within ~D0 / √(g D0) ≈ 0.05 s, much faster than the surface descends. Each stage of the
discharge therefore solves the *steady* momentum balance (inertia included) on the current
material region (:class:`granseg.fem.axisym.AxisymFlow`, Taylor–Hood P2/P1, exact Newton),
warm-started from the previous stage; the free surface z = h(r, t) then moves by the kinematic
condition ∂h/∂t = u_z − u_r ∂h/∂r (explicit step limited by a height increment), its contact with
the wall sliding along the wall, and the vessel is remeshed (gmsh). The discharge rate is the
outlet mass flux W = ρ ∫ u·n 2π r ds; the discharged mass is W integrated with the same steps, so
the mass balance (vessel + discharged vs initial) measures the flow's discrete incompressibility
and the surface update.

Sequence: *settle* (outlet closed; the regularised rigid-plastic model's state at rest is
hydrostatic with zero velocity), *open the outlet* (traction-free orifice; Newton with
continuation in the regularisation λ), then the discharge stages. Funnel or mass flow is not
imposed; it is measured by the flow-mode index (speed next to the wall over speed on the axis at
mid-height of the cone) and compared with Jenike's conical mass-flow bound.

Numerical parameters (the regularisation λ, reached by continuation from 1 1/s; the viscosity
floor η_min, of the order of the collisional viscosity ρ d² γ̇ at the orifice and a model choice:
it changes the rate; the wall-slip scale ε; the softplus pressure scale; the Newton tolerance
relative to the gravity load) are the config's, recorded in every output.

Dimensions the paper does not give (outlet diameter, cylindrical section, fill shape) are
assumptions of the config; every output records them as ``assumed``.
"""

from __future__ import annotations

from .config import (  # noqa: F401
    ASSUMED,
    MASS_FLOW_INDEX,
    SCENES,
    HopperConfig,
    jenike_critical_angle,
    scene_config,
)
from .output import (  # noqa: F401
    contract_axes,
    load_result,
    outlet_mask,
    read_mesh,
    save_result,
    summary,
    write_mesh,
    write_outputs,
)
from .solve import (  # noqa: F401
    DischargeResult,
    run_discharge,
    starting_mesh,
    starting_mesh_record,
)
from .stage import (  # noqa: F401
    flow_mode_index,
    open_outlet_state,
    outlet_profile,
    solve_stage,
    transfer,
    velocity_at,
)
from .surface import (  # noqa: F401
    surface_rate,
)
