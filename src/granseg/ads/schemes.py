"""Registry of ADS schemes: each turns a :class:`~granseg.ads.problem.Problem` into a stepper.

A stepper offers ``dt_limit`` (the largest stable step, s, with ``bound`` naming the active
bound), ``step(c, t, dt)`` advancing the fines concentration in place (returning
``max |dc/dt|`` over material cells, 1/s) and ``uses_projection`` (whether it transports with
the projected face fluxes). Names are the public ``--scheme`` values. The schemes are defined in
:mod:`granseg.ads.finite_volume` and :mod:`granseg.ads.lax_wendroff`; this registry imports
them, never the reverse.
"""

from __future__ import annotations

from ..errors import ParameterError
from .finite_volume import FiniteVolumeScheme
from .lax_wendroff import LaxWendroffScheme

#: Default scheme: conservative, bounded without clipping, second order on smooth solutions.
DEFAULT_SCHEME = "muscl-vanleer"

SCHEMES: dict[str, object] = {
    s.name: s
    for s in (
        FiniteVolumeScheme(
            "muscl-vanleer", order=2, stages=4, limiter="vanleer",
            description="FV, MUSCL + van Leer limiter, limited two-point percolation flux, "
            "central diffusion, SSPRK(4,2); conservative, bounded without clipping, 2nd order",
        ),
        FiniteVolumeScheme(
            "muscl-vanleer-rk2", order=2, stages=2, limiter="vanleer",
            description="as muscl-vanleer with two-stage SSPRK(2,2) (Shu-Osher Heun)",
        ),
        FiniteVolumeScheme(
            "muscl-minmod", order=2, stages=4, limiter="minmod",
            description="as muscl-vanleer with the more diffusive minmod limiter",
        ),
        FiniteVolumeScheme(
            "upwind", order=1, stages=1,
            description="FV, first-order upwind advection and percolation, forward Euler",
        ),
        LaxWendroffScheme(
            "liu-lax-wendroff", backend="numba", alternative=DEFAULT_SCHEME,
            description="paper eqs. (6)-(20) as published (boundary copy, clipping), numba",
        ),
        LaxWendroffScheme(
            "liu-lax-wendroff-numpy", backend="numpy", alternative=DEFAULT_SCHEME,
            description="paper eqs. (6)-(20), plain NumPy reference of liu-lax-wendroff",
        ),
    )
}


def get(name: str):
    """The scheme registered as ``name``; :class:`ParameterError` naming the choices if unknown.

    A scheme object (anything with ``prepare``) is returned as it is, so studies can run
    unregistered variants.
    """
    if hasattr(name, "prepare"):
        return name
    try:
        return SCHEMES[name]
    except (KeyError, TypeError):
        raise ParameterError(
            f"unknown scheme {name!r}; choose one of {', '.join(SCHEMES)}"
        ) from None
