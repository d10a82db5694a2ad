"""Analytic bulk flow fields on the contract's regular grid of cell centres.

Each function returns a contract flow-field dataset built by :func:`granseg.io.flow_dataset`;
write it with :func:`granseg.io.write_netcdf`. Velocities are zero outside the material.

* :func:`sheared_layer` - a layer of thickness ``h`` in uniform simple shear, ``v_x = gamma y``,
  ``v_y = 0`` (``y`` from 0 at the bottom wall to ``h``), the set-up of the steady logistic profile
  and of the time-dependent Gray-Thornton problem.
* :func:`lens_drum` - thin-layer ("lens") kinematics of a half-full rotating drum (Khakhar, Ottino
  and Lueptow lineage; granseg facts sheet Sec. 1): ``x`` along the free surface (-L..L, L = R),
  ``y`` normal to it (0 at the surface), layer depth ``delta(x) = delta0 sqrt(1 - x^2/L^2)``,
  in the layer ``v_x = gamma (delta + y)``, ``v_y = omega x y / delta`` with uniform
  ``gamma = omega L^2 / delta0^2``; below the layer clockwise solid-body rotation
  ``v_x = omega y``, ``v_y = -omega x``. The field is not divergence-free at the layer base
  (``v_x`` jumps there); the ADS solver projects face fluxes to be discretely divergence-free.
* :func:`solid_body_rotation` - a full disk rotating counter-clockwise, ``v_x = -omega y``,
  ``v_y = omega x``.

``material_fraction`` is the area fraction of each cell inside the material region, estimated
by sampling each cell on a ``sub x sub`` lattice of points.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ParameterError
from ..io import flow_dataset

if TYPE_CHECKING:
    import xarray as xr


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ParameterError(f"{name} must be a positive finite number, got {value!r}")
    return value


def _count(name: str, value: int, minimum: int = 2) -> int:
    if int(value) != value or value < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _centres(lo: float, hi: float, n: int) -> np.ndarray:
    h = (hi - lo) / n
    return lo + h * (np.arange(n) + 0.5)


def _area_fraction(inside, x: np.ndarray, y: np.ndarray, sub: int = 6) -> np.ndarray:
    """Fraction of each cell ``(ny, nx)`` where ``inside(X, Y)`` holds (``sub x sub`` samples)."""
    dx, dy = x[1] - x[0], y[1] - y[0]
    off = (np.arange(sub) + 0.5) / sub - 0.5
    frac = np.zeros((y.size, x.size))
    X, Y = np.meshgrid(x, y)
    for oy in off:
        for ox in off:
            frac += inside(X + ox * dx, Y + oy * dy)
    return frac / sub**2


def sheared_layer(
    *, height: float, length: float, shear_rate: float, nx: int, ny: int,
    geometry: str = "planar", periodic_x: bool = True,
) -> xr.Dataset:
    """A full layer in uniform simple shear between walls at ``y = 0`` and ``y = height``.

    Parameters
    ----------
    height, length : float
        Layer thickness and extent along ``x`` (radius when axisymmetric), m.
    shear_rate : float
        Uniform shear rate ``dv_x/dy``, 1/s; ``v_x = shear_rate * y``, ``v_y = 0``.
    nx, ny : int
        Number of cells along ``x`` and ``y`` (>= 2 each).
    geometry : {"planar", "axisymmetric"}
        In an axisymmetric field ``x`` is the radius and ``v_x`` the radial velocity (then the field
        is not divergence-free; the solver's projection makes it so). Must not be periodic.
    periodic_x : bool
        Periodic along ``x`` (planar only).
    """
    h = _positive("height", height)
    L = _positive("length", length)
    g = float(shear_rate)
    if not np.isfinite(g):
        raise ParameterError(f"shear_rate must be finite, got {shear_rate!r}")
    nx, ny = _count("nx", nx), _count("ny", ny)
    if geometry == "axisymmetric" and periodic_x:
        raise ParameterError("an axisymmetric sheared layer cannot be periodic in x (r)")
    x = _centres(0.0, L, nx)
    y = _centres(0.0, h, ny)
    vx = np.broadcast_to(g * y[:, None], (ny, nx)).copy()
    return flow_dataset(
        x, y, vx, np.zeros((ny, nx)), np.ones((ny, nx)), geometry=geometry,
        periodic_x=periodic_x, title="uniformly sheared layer",
        what="analytic sheared layer (granseg.flows.analytic.sheared_layer)",
        flow_shear_rate_per_s=g, flow_height_m=h, flow_length_m=L,
    )


def lens_drum(*, radius: float, delta0: float, omega: float, nx: int, ny: int) -> xr.Dataset:
    """Thin-layer ("lens") kinematics of a half-full drum on a grid covering the whole disk.

    Parameters
    ----------
    radius : float
        Drum radius ``R = L``, m. The grid spans ``[-R, R]`` in both ``x`` and ``y``; the material
        is the lower half disk ``y <= 0``, ``x^2 + y^2 <= R^2``.
    delta0 : float
        Maximum flowing-layer thickness (at ``x = 0``), m; must be below ``radius``.
    omega : float
        Drum angular speed, rad/s (> 0); the surface flows towards ``+x``.
    nx, ny : int
        Number of cells along ``x`` and ``y``.

    Notes
    -----
    ``gamma = omega R^2 / delta0^2``; in the layer ``-delta(x) < y <= 0``:
    ``v_x = gamma (delta(x) + y)``, ``v_y = omega x y / delta(x)`` (equal to the solid-body ``v_y``
    at the layer base); below: ``v_x = omega y``, ``v_y = -omega x``.
    """
    R = _positive("radius", radius)
    d0 = _positive("delta0", delta0)
    w = _positive("omega", omega)
    if d0 >= R:
        raise ParameterError(f"delta0={d0!r} m must be below radius={R!r} m")
    nx, ny = _count("nx", nx), _count("ny", ny)
    x = _centres(-R, R, nx)
    y = _centres(-R, R, ny)
    X, Y = np.meshgrid(x, y)
    gamma = w * R**2 / d0**2
    delta = d0 * np.sqrt(np.clip(1.0 - X**2 / R**2, 0.0, None))
    in_layer = (Y > -delta) & (Y <= 0.0) & (delta > 0)
    safe = np.where(delta > 0, delta, 1.0)
    vx = np.where(in_layer, gamma * (delta + Y), w * Y)
    vy = np.where(in_layer, w * X * Y / safe, -w * X)
    phi = _area_fraction(lambda a, b: (b <= 0.0) & (a**2 + b**2 <= R**2), x, y)
    vx = np.where(phi > 0, vx, 0.0)
    vy = np.where(phi > 0, vy, 0.0)
    return flow_dataset(
        x, y, vx, vy, phi, title="half-full rotating drum, thin-layer (lens) kinematics",
        what="analytic lens drum (granseg.flows.analytic.lens_drum)",
        flow_radius_m=R, flow_delta0_m=d0, flow_omega_rad_per_s=w, flow_shear_rate_per_s=gamma,
    )


def solid_body_rotation(*, radius: float, omega: float, nx: int, ny: int) -> xr.Dataset:
    """A full disk of radius ``radius`` (m) in counter-clockwise solid-body rotation.

    ``v_x = -omega y``, ``v_y = omega x`` (omega in rad/s) inside the disk, on a grid spanning
    ``[-R, R]`` in ``x`` and ``y`` with ``nx`` by ``ny`` cells. One revolution takes
    ``2 pi / omega`` s, after which any concentration field returns to its initial state.
    """
    R = _positive("radius", radius)
    w = float(omega)
    if not np.isfinite(w):
        raise ParameterError(f"omega must be finite, got {omega!r}")
    nx, ny = _count("nx", nx), _count("ny", ny)
    x = _centres(-R, R, nx)
    y = _centres(-R, R, ny)
    X, Y = np.meshgrid(x, y)
    phi = _area_fraction(lambda a, b: a**2 + b**2 <= R**2, x, y)
    vx = np.where(phi > 0, -w * Y, 0.0)
    vy = np.where(phi > 0, w * X, 0.0)
    return flow_dataset(
        x, y, vx, vy, phi, title="disk in solid-body rotation",
        what="analytic solid-body rotation (granseg.flows.analytic.solid_body_rotation)",
        flow_radius_m=R, flow_omega_rad_per_s=w,
    )
