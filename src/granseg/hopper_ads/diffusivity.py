"""Diffusivity closures of the hopper ADS runs from the flow's strain rate.

``D = A <gamma> d^2`` with ``<gamma>`` the volume- and time-averaged strain-rate magnitude over
the flowing cells (``gamma >= gamma_min``), ``d`` the mean particle diameter and ``A`` a
dimensionless coefficient of the shear-induced self-diffusion correlation (Bridgwater 1980,
Powder Technol. 25, 165; Utter & Behringer 2004, Phys. Rev. E 69, 031308: ``A ~ 0.04-0.11``)
(:func:`shear_diffusivity`); or the same correlation as a field, ``D(x, t) = A gamma(x, t) d^2``
(:func:`shear_diffusivity_field`), with ``gamma`` the cell strain-rate magnitude at every flow
sample, which :func:`granseg.ads.solve` interpolates linearly in time like the velocity. The
strain rate is that of the exported flow (its axisymmetric hoop term included) under either
balance.
"""

from __future__ import annotations

import numpy as np

from .. import io
from ..ads.grid import Grid
from ..ads.solver import as_flow
from ..errors import ContractError, ParameterError
from .flows import open_flow


def shear_diffusivity(flow, *, coefficient: float, diameter: float,
                      gamma_min: float = 0.1) -> tuple[float, float]:
    """``(D, <gamma>)``: ``D = A <gamma> d^2`` (m^2/s) from the flow's strain-rate magnitude.

    ``<gamma>`` (1/s) is the volume-weighted mean over all samples of the cells holding material
    (``material_fraction >= 0.5``) whose strain-rate magnitude is at least ``gamma_min``.
    """
    for name, v in (("coefficient", coefficient), ("diameter", diameter)):
        if not np.isfinite(v) or v <= 0:
            raise ParameterError(f"{name} must be a positive number, got {v!r}")
    f = as_flow(open_flow(flow))
    grid = Grid(f.x, f.y, f.geometry, f.periodic_x)
    num = den = 0.0
    for k in range(f.velocity_x.shape[0]):
        act = f.material_fraction[k] >= 0.5
        _, oy = grid.open_faces(act)
        g = grid.face_shear(f.velocity_x[k], f.velocity_y[k], act, oy, "magnitude")
        gc = 0.5 * (g[1:, :] + g[:-1, :])
        sel = act & (gc >= gamma_min)
        num += float((gc * grid.V)[sel].sum())
        den += float(grid.V[sel].sum())
    if den == 0:
        raise ContractError(f"no material cell has a strain rate >= {gamma_min!r} 1/s")
    mean = num / den
    return coefficient * mean * diameter**2, mean


def cell_shear_rate(flow, threshold: float = 0.5) -> np.ndarray:
    """Strain-rate magnitude ``sqrt(2 D:D)`` (1/s) of every cell at every sample ``(nt, ny, nx)``.

    At sample ``k`` the material cells are those with ``material_fraction >= threshold``; the
    face values are those of the scalar model (:meth:`granseg.ads.grid.Grid.face_shear`,
    ``"magnitude"``), and a cell's value is the mean over its open y-faces (faces to another
    material cell; a closed face carries no shear value). Cells without such a face (outside the
    material at that sample, or a lone cell) take the value of the nearest cell that has one, so
    a cell the free surface is about to cross holds its neighbour's rate, not 0.
    """
    from scipy.ndimage import distance_transform_edt

    f = flow if isinstance(flow, io.FlowField) else as_flow(open_flow(flow))
    grid = Grid(f.x, f.y, f.geometry, f.periodic_x)
    out = np.zeros(f.velocity_x.shape)
    for k in range(out.shape[0]):
        act = f.material_fraction[k] >= threshold
        _, oy = grid.open_faces(act)
        g = grid.face_shear(f.velocity_x[k], f.velocity_y[k], act, oy, "magnitude")
        n = oy[1:, :].astype(int) + oy[:-1, :]
        valid = act & (n > 0)
        if not valid.any():
            raise ContractError(f"flow sample {k}: no material cell has a material neighbour "
                                "along y (no strain rate can be evaluated)")
        gc = np.where(valid, (g[1:, :] + g[:-1, :]) / np.maximum(n, 1), 0.0)
        _, (i, j) = distance_transform_edt(~valid, return_indices=True)
        out[k] = gc[i, j]
    return out


def shear_diffusivity_field(flow, *, coefficient: float, diameter: float,
                            floor: float | None = None,
                            cap: float | None = None) -> tuple[np.ndarray, dict]:
    """``(D, stats)``: the field ``D(x, t) = A gamma(x, t) d^2`` (m^2/s, ``(nt, ny, nx)``).

    ``gamma`` is :func:`cell_shear_rate`, ``A = coefficient``, ``d = diameter`` (m). Optional
    ``floor`` and ``cap`` (m^2/s) bound ``D`` from below and above (None: not bounded); the
    solver needs neither (``D = 0`` in stagnant cells is stable, and the time step follows the
    local ``D``). ``stats`` holds the min, volume-weighted mean and max of ``D`` and ``gamma``
    over the material cells of all samples (``material_fraction >= 0.5``) and the settings.
    """
    for name, v in (("coefficient", coefficient), ("diameter", diameter)):
        if not np.isfinite(v) or v <= 0:
            raise ParameterError(f"{name} must be a positive number, got {v!r}")
    for name, v in (("floor", floor), ("cap", cap)):
        if v is not None and (not np.isfinite(v) or v < 0):
            raise ParameterError(f"{name} must be a non-negative number (m2 s-1), got {v!r}")
    if floor is not None and cap is not None and floor > cap:
        raise ParameterError(f"floor {floor!r} m2/s exceeds cap {cap!r} m2/s")
    f = as_flow(open_flow(flow))
    gamma = cell_shear_rate(f)
    D = coefficient * gamma * diameter**2
    if floor is not None or cap is not None:
        D = np.clip(D, floor, cap)
    grid = Grid(f.x, f.y, f.geometry, f.periodic_x)
    sel = f.material_fraction >= 0.5
    w = np.broadcast_to(grid.V, D.shape)[sel]
    stats = {"coefficient": coefficient, "diameter_m": diameter, "floor_m2_per_s": floor,
             "cap_m2_per_s": cap}
    for name, a in (("D", D), ("gamma", gamma)):
        v = a[sel]
        stats.update({f"{name}_min": float(v.min()), f"{name}_max": float(v.max()),
                      f"{name}_mean": float(np.sum(v * w) / np.sum(w))})
    return D, stats
