"""Initial fines fields of a filled hopper: well mixed (the paper) or heap filled.

A hopper filled from a central pour point builds its load as a sequence of heaps; on each heap's
surface the fine particles percolate into the bed near the pour point while the coarse ones roll
down the slope towards the wall (filling segregation; Shinohara, Shoji & Tanaka, Ind. Eng. Chem.
Process Des. Dev. 11, 1972, 369). The load is then radially stratified: rich in fines along the
fill axis, poor by the wall. Its discharge signature differs from that of a
well-mixed load, so granseg offers both as the initial state of a hopper ADS run.

The heap-fill model is the simplest with that structure and one parameter, the amplitude ``a``
(stated, not measured: no filling data are available to granseg):

    c0(r, z) = c_mean (1 + a phi(r / R(z))),

with ``R(z)`` the material's radius at height ``z`` and ``phi`` a quadratic profile, ``+1`` on
the axis, of zero mean over each horizontal layer: ``phi = 1 - 2 xi^2`` under the axisymmetric
balance (weights ``r dr``), ``phi = 1 - 3 xi^2`` under the planar one (weights ``dr``). On the
grid the profile's discrete weighted mean over each row is removed, so every layer, and the
load, holds exactly ``c_mean`` of fines; ``a = 0`` is the well-mixed fill. A value of ``c0``
outside ``[0, 1]`` is refused, naming the amplitude that causes it.
"""

from __future__ import annotations

import numpy as np

from .errors import ParameterError

FILLS = ("well_mixed", "heap")


def heap_fill(material_fraction, x, *, mean: float, amplitude: float,
              geometry: str = "axisymmetric", threshold: float = 0.5) -> np.ndarray:
    """Heap-filled initial fines concentration on a hopper grid (see module docstring).

    Parameters
    ----------
    material_fraction : array, shape (ny, nx)
        Material fraction of each cell at t = 0 (the flow file's first sample).
    x : array, shape (nx,)
        Cell-centre radii (m), ``x = r >= 0``.
    mean : float
        Fines fraction of the load, in (0, 1).
    amplitude : float
        ``a >= 0``: the fines excess on the axis as a share of ``mean``.
    geometry : {"axisymmetric", "planar"}
        Balance the zero-mean condition uses (cell weights ``r`` or ``1``).
    threshold : float
        Cells with ``material_fraction >= threshold`` hold material.

    Returns
    -------
    ndarray, shape (ny, nx)
        ``c0`` in [0, 1] on material cells, ``mean`` elsewhere (ignored by the solver).
    """
    mf = np.asarray(material_fraction, float)
    r = np.asarray(x, float)
    if mf.ndim != 2 or mf.shape[1] != r.size:
        raise ParameterError(f"material_fraction has shape {mf.shape}, expected (ny, {r.size})")
    if not 0.0 < mean < 1.0:
        raise ParameterError(f"mean fines fraction must lie in (0, 1), got {mean!r}")
    if not (np.isfinite(amplitude) and amplitude >= 0.0):
        raise ParameterError(f"heap-fill amplitude must be >= 0, got {amplitude!r}")
    if geometry not in ("axisymmetric", "planar"):
        raise ParameterError(f"geometry must be axisymmetric or planar, got {geometry!r}")
    k = 2.0 if geometry == "axisymmetric" else 3.0
    c = np.full(mf.shape, float(mean))
    dx = float(r[1] - r[0]) if r.size > 1 else 1.0
    for j in range(mf.shape[0]):
        on = mf[j] >= threshold
        if not on.any():
            continue
        R = float(r[on].max()) + 0.5 * dx  # outer edge of the row's material
        phi = 1.0 - k * (r[on] / R) ** 2
        w = mf[j, on] * (r[on] if geometry == "axisymmetric" else 1.0)
        phi -= float(np.sum(w * phi) / np.sum(w))
        c[j, on] = mean * (1.0 + amplitude * phi)
    lo, hi = float(c.min()), float(c.max())
    if lo < 0.0 or hi > 1.0:
        raise ParameterError(
            f"heap-fill amplitude {amplitude!r} with mean {mean!r} gives fines fractions "
            f"{lo:.3g}..{hi:.3g} outside [0, 1]")
    return c


def initial_fines(fill: dict | None, material_fraction, x, *, mean: float,
                  geometry: str = "axisymmetric"):
    """The ``initial_fines`` argument of an ADS run for a fill description ``{"model":
    "well_mixed"}`` (or ``None``: the number ``mean``) or ``{"model": "heap", "amplitude": a}``
    (the array of :func:`heap_fill`)."""
    model = "well_mixed" if fill is None else fill.get("model", "well_mixed")
    if model == "well_mixed":
        return float(mean)
    if model == "heap":
        return heap_fill(material_fraction, x, mean=mean, amplitude=float(fill["amplitude"]),
                         geometry=geometry)
    raise ParameterError(f"fill model must be one of {FILLS}, got {model!r}")


def describe(fill: dict | None) -> str:
    """A fill description for tables and file attributes: ``well-mixed`` or ``heap (a = 0.5)``."""
    model = "well_mixed" if fill is None else fill.get("model", "well_mixed")
    if model == "well_mixed":
        return "well-mixed"
    if model == "heap":
        return f"heap (a = {float(fill['amplitude']):g})"
    raise ParameterError(f"fill model must be one of {FILLS}, got {model!r}")
