"""Projected face fluxes computed once per flow field and shared by the runs on it.

Projecting a transient hopper field (every sample on the union of its material cells, then on
the cells of each interval, :func:`granseg.ads.problem.projected_fluxes`) takes seconds, and
it depends on the flow and the material threshold only, not on ``D``, ``S``, the initial
state or the percolation direction. :func:`project_flow` computes it for a flow as
:func:`granseg.ads.solve` would (on the box holding its material) and :func:`write_projection`
writes it to a file; ``solve(..., projection=...)`` takes either instead of projecting again
and gives the same numbers. Each result carries a fingerprint of what it was computed from
(:func:`granseg.ads.problem.fingerprint`), and ``solve`` refuses one made from another flow.
"""

from __future__ import annotations

from pathlib import Path

from .problem import crop, material_box, projected_fluxes, save_projection
from .solver import MATERIAL_THRESHOLD, as_flow


def project_flow(flow, material_threshold: float = MATERIAL_THRESHOLD) -> dict:
    """The projected face fluxes of ``flow`` (a FlowField, path or dataset) as arrays."""
    full = as_flow(flow)
    return projected_fluxes(crop(full, material_box(full, material_threshold)),
                            float(material_threshold))


def write_projection(flow, path, material_threshold: float = MATERIAL_THRESHOLD) -> Path:
    """:func:`project_flow` written to ``path`` (``.npz``, atomically)."""
    return save_projection(path, project_flow(flow, material_threshold))
