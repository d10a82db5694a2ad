"""The drum's free surface as a polyline from wall to wall: the initial chord, the area it encloses,
its redistribution and the normal shift that restores the fill area, and the lithostatic
pressure below it."""

from __future__ import annotations

import numpy as np

from .params import DrumParameters


def _chord_offset(R, fill):
    """Signed distance c of a chord above the centre leaving ``fill`` of the disk below it."""
    target = fill * np.pi * R**2
    lo, hi = -R, R
    for _ in range(80):
        c = 0.5 * (lo + hi)
        area = 0.5 * np.pi * R**2 + R**2 * np.arcsin(c / R) + c * np.sqrt(R**2 - c**2)
        lo, hi = (c, hi) if area < target else (lo, c)
    return 0.5 * (lo + hi)


def initial_surface(params: DrumParameters) -> np.ndarray:
    """Straight surface at ``initial_angle`` holding ``fill_fraction`` of the disk: (n, 2) m."""
    R = params.radius
    c = _chord_offset(R, params.fill_fraction)
    a = np.radians(params.initial_angle)
    t = np.array([np.cos(a), np.sin(a)])
    m = np.array([-np.sin(a), np.cos(a)])
    half = np.sqrt(R**2 - c**2)
    n = max(8, int(np.ceil(2 * half / params.size_surface))) + 1
    s = np.linspace(-half, half, n)
    return c * m + s[:, None] * t


def _normals(X):
    """Outward unit normals at polyline vertices (material below / to the right of travel)."""
    d = np.diff(X, axis=0)
    seg = np.column_stack([-d[:, 1], d[:, 0]])
    seg /= np.linalg.norm(seg, axis=1)[:, None]
    n = np.zeros_like(X)
    n[:-1] += seg
    n[1:] += seg
    return n / np.linalg.norm(n, axis=1)[:, None]


def section_area(X, R) -> float:
    """Area (m2) below the surface polyline ``X`` (ends on the circle) inside the circle."""
    x, y = X[:, 0], X[:, 1]
    poly = 0.5 * np.sum(x[:-1] * y[1:] - x[1:] * y[:-1])
    th_r = np.arctan2(y[-1], x[-1])
    th_l = np.arctan2(y[0], x[0])
    span = (th_r - th_l) % (2 * np.pi)
    return float(abs(poly - 0.5 * R**2 * span))


def _redistribute(X, n, R):
    """n points equally spaced in arc length along polyline X, ends projected on the circle."""
    seg = np.linalg.norm(np.diff(X, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    si = np.linspace(0.0, s[-1], n)
    Y = np.column_stack([np.interp(si, s, X[:, 0]), np.interp(si, s, X[:, 1])])
    for k in (0, -1):
        Y[k] *= R / np.hypot(*Y[k])
    return Y


def _shift(X, delta, R):
    """Move the surface by ``delta`` (m) along its normals; the ends slide on the circle."""
    n = _normals(X)
    Y = X + delta * n
    for k in (0, -1):
        tc = np.array([-X[k, 1], X[k, 0]]) / R
        c = float(tc @ n[k])
        c = np.sign(c) * max(abs(c), 0.2) if c != 0 else 0.2
        Y[k] = X[k] + delta / c * tc
        Y[k] *= R / np.hypot(*Y[k])
    return Y


def _restore_area(X, target, R):
    """Uniform normal shift restoring the section area to ``target`` (two secant steps)."""
    L = float(np.sum(np.linalg.norm(np.diff(X, axis=0), axis=1)))
    d = (target - section_area(X, R)) / L
    Y = _shift(X, d, R)
    for _ in range(3):
        err = target - section_area(Y, R)
        if abs(err) < 1e-10 * target:
            break
        Y = _shift(Y, err / L, R)
    return Y


def lithostatic_pressure(surface: np.ndarray, density: float, gravity: float):
    """``x -> rho g cos(theta) d(x)`` (Pa): d the distance (m) to the surface polyline, theta
    its chord angle; the pressure of a uniform layer inclined at theta."""
    A = surface[:-1]
    B = surface[1:]
    AB = B - A
    L2 = np.sum(AB**2, axis=1)
    chord = surface[-1] - surface[0]
    cos_t = abs(chord[0]) / np.hypot(*chord)

    def p(x):
        P = np.stack([x[0].ravel(), x[1].ravel()], axis=1)
        best = np.full(P.shape[0], np.inf)
        for k in range(0, A.shape[0], 64):
            a, ab, l2 = A[k:k + 64], AB[k:k + 64], L2[k:k + 64]
            ap = P[:, None, :] - a[None]
            tt = np.clip(np.sum(ap * ab[None], axis=2) / l2[None], 0.0, 1.0)
            d = np.linalg.norm(ap - tt[..., None] * ab[None], axis=2)
            best = np.minimum(best, d.min(axis=1))
        return (density * gravity * cos_t * best).reshape(x[0].shape)

    return p
