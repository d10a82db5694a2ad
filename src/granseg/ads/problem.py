"""The discrete ADS problem: a flow field discretised for the schemes.

:class:`Problem` gathers what every scheme needs: grid, material mask, projected face fluxes,
face shear rates and raw cell velocities at each flow sample time, ``D`` (a number, or a cell
field ``Dc`` per sample) and ``S``. Flow quantities, and the face conductances of a ``D`` field,
are linearly interpolated in time between samples and clamped outside the sampled range
(:func:`time_weights`, :func:`at_time`). :func:`build_problem` discretises a contract flow field
(with the moving-material fluxes of a transient field, :func:`_volume_change`);
:func:`material_box` and :func:`crop` cut a flow to the box holding its material;
:func:`diffusivity_field` validates a ``D`` field.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .. import io
from ..errors import ContractError, ParameterError
from .grid import Grid, Projector


@dataclass
class Problem:
    """Discrete ADS problem (SI units; arrays indexed ``[sample, y, x]``)."""

    grid: Grid
    active: np.ndarray
    times: np.ndarray
    Fx: np.ndarray
    Fy: np.ndarray
    gy: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    D: float
    S: float
    shear: str
    outlet: np.ndarray | None = None
    sink: np.ndarray | None = None
    m0: np.ndarray | None = None
    parts: dict | None = None
    #: cell diffusivity field ``(1 or nt, ny, nx)`` (m^2/s, 0 outside material) or None (``D``)
    Dc: np.ndarray | None = None
    #: percolation direction (:data:`granseg.ads.grid.DIRECTIONS`); with ``"shear_normal"``
    #: ``gy`` holds the y-face percolation rates (shear rate times the direction factor,
    #: :meth:`Grid.face_percolation`) and ``gx`` the signed x-face rates ``(nt, ny, nx + 1)``
    direction: str = "gravity"
    gx: np.ndarray | None = None

    @property
    def transient(self) -> bool:
        return self.times.size > 1

    def interval(self, t: float) -> int:
        """Sample interval holding ``t``: ``k`` for ``[t_k, t_k+1)``, -1 before, nt-1 after."""
        ts = self.times
        if t < ts[0]:
            return -1
        if t >= ts[-1]:
            return ts.size - 1
        return int(np.searchsorted(ts, t, side="right") - 1)

    @property
    def nt(self) -> int:
        return self.times.size

    def weights(self, t: float) -> tuple[int, int, float]:
        """Samples ``k0, k1`` and weight ``a`` of ``k1`` for time ``t`` (clamped)."""
        return time_weights(self.times, t)

    def at(self, arr: np.ndarray, t: float) -> np.ndarray:
        return at_time(arr, self.times, t)


def time_weights(ts: np.ndarray, t: float) -> tuple[int, int, float]:
    """Samples ``k0, k1`` of the sample times ``ts`` around ``t`` and the weight ``a`` of
    ``k1`` (linear in time, clamped to the first and last sample)."""
    if ts.size == 1 or t <= ts[0]:
        return 0, 0, 0.0
    if t >= ts[-1]:
        return ts.size - 1, ts.size - 1, 0.0
    k = int(np.searchsorted(ts, t, side="right") - 1)
    return k, k + 1, float((t - ts[k]) / (ts[k + 1] - ts[k]))


def at_time(arr: np.ndarray, ts: np.ndarray, t: float) -> np.ndarray:
    """``arr`` (samples along its first axis, at times ``ts``) linearly interpolated at ``t``."""
    k0, k1, a = time_weights(ts, t)
    if a == 0.0:
        return arr[k0]
    return (1.0 - a) * arr[k0] + a * arr[k1]


def _divergence_stats(grid, Fx, Fy, active):
    div = grid.divergence(Fx, Fy)
    tot = np.abs(Fx).sum() + np.abs(Fy).sum()
    rel = float(np.abs(div[active]).sum() / tot) if tot > 0 else 0.0
    per_s = float(np.max(np.abs(div[active]) / grid.V[active], initial=0.0))
    return rel, per_s


def diffusivity_field(value, flow: io.FlowField, threshold: float) -> np.ndarray:
    """A validated diffusivity cell field ``(1 or nt, ny, nx)`` (m^2/s) from an array ``value``.

    ``value`` has shape ``(ny, nx)`` (constant in time) or ``(nt, ny, nx)`` on the flow's time
    axis. On the material cells (``material_fraction >= threshold`` at any sample) every value
    must be finite and >= 0, else :class:`ParameterError` names the first bad value and its
    place; elsewhere values are not used (NaN allowed) and set to 0.
    """
    try:
        d = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"diffusivity must be a number or an array of numbers (m2 s-1), got {value!r}"
        ) from None
    ny, nx = flow.shape
    nt = flow.material_fraction.shape[0]
    if d.shape == (ny, nx):
        d = d[None]
    elif d.ndim != 3 or d.shape[1:] != (ny, nx) or d.shape[0] not in (1, nt):
        raise ParameterError(
            f"diffusivity field has shape {d.shape}, expected ({ny}, {nx}) or ({nt}, {ny}, {nx}) "
            "(y, x) on the flow grid, optionally on the flow's time axis"
        )
    active = (flow.material_fraction >= threshold).any(axis=0)
    bad = active[None] & ~(np.isfinite(d) & (d >= 0))
    if bad.any():
        k, i, j = (int(a[0]) for a in np.nonzero(bad))
        raise ParameterError(
            f"diffusivity field has value {float(d[k, i, j])!r} at sample {k}, y={flow.y[i]:.6g} "
            f"m, x={flow.x[j]:.6g} m inside the material; expected a finite number >= 0 (m2 s-1)"
        )
    return np.where(active[None], d, 0.0)


def build_problem(flow: io.FlowField, *, D, S: float, shear: str, threshold: float,
                  project: bool = True, direction: str = "gravity", projected=None):
    """Discretise ``flow``: material mask, projected face fluxes, face shear; plus diagnostics.

    ``direction`` ``"gravity"`` (the paper) keeps the y-face shear rates ``gy`` and no x-face
    percolation; ``"shear_normal"`` sets ``gy`` and ``gx`` to the percolation rates of
    :meth:`Grid.face_percolation` (Gray-Thornton direction).

    ``D`` is a number (m^2/s) or a validated cell field ``(1 or nt, ny, nx)`` on ``flow``'s grid
    (:func:`diffusivity_field`); a field is kept as ``Problem.Dc`` and ``Problem.D`` is then its
    largest value. ``projected`` holds the projected fluxes of this flow and threshold
    (:func:`projected_fluxes`, as computed here when None; its fingerprint is checked).
    """
    Dc = None
    if np.ndim(D) > 0:
        Dc = np.ascontiguousarray(D, dtype=float)
        D = float(Dc.max(initial=0.0))
    grid, active = _material(flow, threshold)
    ox, oy = grid.open_faces(active)
    nt = flow.material_fraction.shape[0]
    if project:
        pf = projected_fluxes(flow, threshold) if projected is None else projected
        if projected is not None and pf["fingerprint"] != fingerprint(flow, threshold):
            raise ContractError(
                f"projected fluxes {pf.get('path', '')!s} were computed from another flow field "
                f"or material threshold than {flow.path or 'this flow field'!s} at "
                f"{threshold!r}: compute them again (granseg.ads.write_projection)")
        Fxs, Fys = pf["Fx"], pf["Fy"]
    else:
        pf = None
        Fxs, Fys = zip(*(grid.face_fluxes(flow.velocity_x[k], flow.velocity_y[k], ox, oy)
                         for k in range(nt)), strict=True)
    before = [_divergence_stats(grid, Fxs[k], Fys[k], active) for k in range(nt)] \
        if pf is None else pf["before"]
    gys, gxs = [], []
    for k in range(nt):
        if direction == "gravity":
            gys.append(grid.face_shear(flow.velocity_x[k], flow.velocity_y[k], active, oy,
                                       shear))
        else:
            gx, gy = grid.face_percolation(flow.velocity_x[k], flow.velocity_y[k], active, ox,
                                           oy, shear, direction)
            gxs.append(gx)
            gys.append(gy)
    outlet = _outlet(flow, active)
    problem = Problem(
        grid=grid, active=active, times=np.asarray(flow.time, float), Fx=np.array(Fxs),
        Fy=np.array(Fys), gy=np.array(gys), vx=flow.velocity_x, vy=flow.velocity_y, D=D, S=S,
        shear=shear, outlet=outlet, Dc=Dc, direction=direction,
        gx=np.array(gxs) if gxs else None,
    )
    imbalance = 0.0
    if pf is not None and nt > 1:
        fa, fb, g = (tuple(zip(pf[f"{n}_x"], pf[f"{n}_y"], strict=True))
                     for n in ("fa", "fb", "g"))
        problem.parts = {k: (fa[i], fb[i], g[i], pf["sink"][i])
                         for i, k in enumerate(range(-1, nt))}
        problem.m0, imbalance = pf["m0"], float(pf["imbalance"])
    diag = {
        "flow_divergence_before_projection_rel_l1": float(max(b[0] for b in before)),
        "flow_divergence_before_projection_max_per_s": float(max(b[1] for b in before)),
        "flow_divergence_after_projection_rel_l1": float(max(
            (a[0] for a in pf["after"]), default=np.nan)) if pf is not None else np.nan,
        "material_components": int(pf["ncomp"]) if pf is not None else -1,
        "material_volume_imbalance_rel": imbalance,
    }
    return problem, diag


def _material(flow: io.FlowField, threshold: float):
    """The grid of ``flow`` and its material cells (those with ``material_fraction >=
    threshold`` at any sample)."""
    grid = Grid(flow.x, flow.y, flow.geometry, flow.periodic_x)
    phi = flow.material_fraction
    active = (phi >= threshold).any(axis=0) if phi.shape[0] > 1 else phi[0] >= threshold
    if not active.any():
        raise ContractError(
            f"{flow.path or 'flow field'}: no cell has material_fraction >= {threshold!r}"
        )
    return grid, active


def _outlet(flow: io.FlowField, active: np.ndarray):
    outlet = None if flow.outlet is None else (flow.outlet & active)
    return outlet if outlet is not None and outlet.any() else None


#: Version of the layout of :func:`projected_fluxes`, part of every fingerprint.
PROJECTION_FORMAT = 1


def fingerprint(flow: io.FlowField, threshold: float) -> str:
    """SHA-256 of what :func:`projected_fluxes` depends on: the grid, geometry, times,
    velocities, material fractions and outlet of ``flow``, the threshold and the format."""
    h = hashlib.sha256(f"{PROJECTION_FORMAT} {flow.geometry} {bool(flow.periodic_x)} "
                       f"{float(threshold)!r}".encode())
    for a in (flow.x, flow.y, flow.time, flow.velocity_x, flow.velocity_y,
              flow.material_fraction, flow.outlet):
        h.update(b"none" if a is None else np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def projected_fluxes(flow: io.FlowField, threshold: float) -> dict:
    """The part of :func:`build_problem` that depends only on ``flow`` and ``threshold``, as
    arrays: each sample's face fluxes made divergence-free on the material (``Fx, Fy``), the
    divergence before and after (``before``, ``after``: ``(nt, 2)``, relative L1 and max per
    s), the material's connected components (``ncomp``), its ``fingerprint`` and, for a
    transient field, the moving-material fluxes of every interval ``k = -1 .. nt - 1``
    stacked (``fa_x, fa_y, fb_x, fb_y, g_x, g_y, sink``; :func:`_volume_change`), ``m0`` and
    the volume ``imbalance``."""
    grid, active = _material(flow, threshold)
    ox, oy = grid.open_faces(active)
    proj = Projector(grid, active, ox, oy)
    nt = flow.material_fraction.shape[0]
    Fxs, Fys, before, after = [], [], [], []
    for k in range(nt):
        Fx, Fy = grid.face_fluxes(flow.velocity_x[k], flow.velocity_y[k], ox, oy)
        before.append(_divergence_stats(grid, Fx, Fy, active))
        Fx, Fy = proj.project(Fx, Fy)
        after.append(_divergence_stats(grid, Fx, Fy, active))
        Fxs.append(Fx)
        Fys.append(Fy)
    out = {"fingerprint": fingerprint(flow, threshold), "Fx": np.array(Fxs),
           "Fy": np.array(Fys), "before": np.array(before), "after": np.array(after),
           "ncomp": proj.ncomp}
    if nt > 1:
        parts, m0, imbalance = _volume_change(grid, active, np.asarray(flow.time, float),
                                              _outlet(flow, active), flow)
        names = ("fa_x", "fa_y", "fb_x", "fb_y", "g_x", "g_y", "sink")
        fa, _, _, sink = parts[-1]
        for n, a in zip(names, (*fa, *fa, *fa, sink), strict=True):
            out[n] = np.empty((nt + 1,) + a.shape)
        for i, k in enumerate(range(-1, nt)):  # moved into the stacks as they fill
            (ax, ay), (bx, by), (gx, gy), sink = parts.pop(k)
            for n, a in zip(names, (ax, ay, bx, by, gx, gy, sink), strict=True):
                out[n][i] = a
        out["m0"], out["imbalance"] = m0, imbalance
    return out


def save_projection(path, arrays: dict) -> Path:
    """Write :func:`projected_fluxes` ``arrays`` to ``path`` (``.npz``, atomically)."""
    path = Path(path)
    with io.atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **arrays)
    return path


def load_projection(path) -> dict:
    """The arrays :func:`save_projection` wrote (``path`` added, for messages)."""
    try:
        with np.load(path) as z:
            out = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise ContractError(f"{path}: not a projected-fluxes file ({exc})") from None
    out["fingerprint"] = str(out.get("fingerprint", ""))
    out["path"] = str(path)
    return out


def _volume_change(grid, act, ts, outlet, flow: io.FlowField):
    """The fluxes of a transient field whose material moves: ``(parts, m0, imbalance)``.

    The file's material volume ``m = phi V`` is linear in time between samples. On interval
    ``k`` only cells holding material at ``t_k`` or ``t_{k+1}`` take part; there the face fluxes
    are ``(1 - a) P_k F(t_k) + a P_k F(t_{k+1}) + G_k``: the divergence-free projections (on that
    interval's cells) of the sampled velocities plus a gradient field ``G_k`` whose divergence is
    ``-dm/dt - s``; the sink ``s`` (outlet cells, shared in proportion to cell volume) discharges
    what the connected material loses. The computed ``m`` then follows the file's. Before the
    first and after the last sample the end samples are used with ``G = 0``. ``parts[k]`` is
    ``(fa, fb, g, sink)`` (the face-flux pairs at both ends, ``G_k``, ``s``); ``m0`` the
    material volume at ``t = 0``; ``imbalance`` the relative material-volume change that no
    outlet could take (0 for a consistent field).
    """
    V = grid.V
    m_file = np.clip(flow.material_fraction, 0.0, 1.0) * V[None] * act[None]
    nt = ts.size
    outlet = outlet if outlet is not None else np.zeros(grid.shape, bool)
    cache = {}

    fluxes = {}

    def projector(mask):
        key = mask.tobytes()
        if key not in cache:
            ox, oy = grid.open_faces(mask)
            cache[key] = (Projector(grid, mask, ox, oy), ox, oy, key)
        return cache[key]

    def projected(k, proj, ox, oy, key):
        # one projection (and one copy in memory) per sample and distinct material mask
        if (k, key) not in fluxes:
            Fx, Fy = grid.face_fluxes(flow.velocity_x[k], flow.velocity_y[k], ox, oy)
            fluxes[(k, key)] = proj.project(Fx, Fy)
        return fluxes[(k, key)]

    parts = {}
    lost, total = 0.0, float(m_file[0].sum())
    for k in range(-1, nt):
        ka, kb = max(k, 0), min(k + 1, nt - 1)
        mask = act & ((m_file[ka] > 0) | (m_file[kb] > 0))
        if not mask.any():
            mask = act
        proj, ox, oy, key = projector(mask)
        fa = projected(ka, proj, ox, oy, key)
        fb = projected(kb, proj, ox, oy, key)
        sink = np.zeros(grid.shape)
        g = (np.zeros_like(fa[0]), np.zeros_like(fa[1]))
        if 0 <= k < nt - 1:
            mdot = (m_file[kb] - m_file[ka]) / (ts[kb] - ts[ka])
            labels = np.full(grid.shape, -1)
            labels[mask] = proj.labels
            for comp in range(proj.ncomp):
                in_c = labels == comp
                loss = -float(mdot[in_c].sum())
                out_c = in_c & outlet
                if loss > 0 and out_c.any():
                    sink[out_c] = loss * V[out_c] / V[out_c].sum()
                else:
                    lost += abs(loss) * (ts[kb] - ts[ka])
            g = proj.project(g[0], g[1], target=np.where(mask, -mdot - sink, 0.0))
        parts[k] = (fa, fb, g, sink)
    return parts, at_time(m_file, ts, 0.0), lost / total if total > 0 else 0.0


def material_box(flow: io.FlowField, threshold: float) -> tuple[slice, slice]:
    """Index box of the rows and columns holding material cells (all columns if periodic)."""
    phi = flow.material_fraction
    act = (phi >= threshold).any(axis=0)
    if not act.any():
        raise ContractError(
            f"{flow.path or 'flow field'}: no cell has material_fraction >= {threshold!r}"
        )
    rows = np.nonzero(act.any(axis=1))[0]
    cols = np.nonzero(act.any(axis=0))[0]
    # keep at least two cells per direction so the cropped grid still defines its spacing
    r0, r1 = rows[0], max(rows[-1] + 1, rows[0] + 2)
    c0, c1 = cols[0], max(cols[-1] + 1, cols[0] + 2)
    if r1 > act.shape[0]:
        r0, r1 = act.shape[0] - 2, act.shape[0]
    if c1 > act.shape[1]:
        c0, c1 = act.shape[1] - 2, act.shape[1]
    if flow.periodic_x:
        c0, c1 = 0, act.shape[1]
    return slice(r0, r1), slice(c0, c1)


def crop(flow: io.FlowField, sl: tuple[slice, slice]) -> io.FlowField:
    """The part of ``flow`` inside the index box ``sl`` (cells outside hold no material)."""
    sy, sx = sl
    return replace(
        flow, x=flow.x[sx], y=flow.y[sy],
        velocity_x=np.ascontiguousarray(flow.velocity_x[:, sy, sx]),
        velocity_y=np.ascontiguousarray(flow.velocity_y[:, sy, sx]),
        material_fraction=np.ascontiguousarray(flow.material_fraction[:, sy, sx]),
        outlet=None if flow.outlet is None else flow.outlet[sy, sx],
    )

