"""Table 1: FEM mesh convergence of the drum and hopper flows, with one metric for both.

Each study solves its scene on successively finer meshes and compares a velocity profile of each
level with that of the next finer level by the paper's "averaged velocity difference",

    d = mean_i |v_coarse(x_i) - v_fine(x_i)| / mean_i |v_fine(x_i)|

(:func:`averaged_difference`): the drum at ``n_points`` equally spaced streamwise stations of
the free surface (``|x| <= 0.9 L``, the streamwise surface speed), the hopper at ``n_points``
points across the orifice (the downward speed of the open-outlet flow). A ratio of means, not a
mean of ratios, so a point where the speed vanishes (the orifice edge) does not dominate it.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..fem import drum, hopper
from ..progress import members

METRIC = "mean |v_coarse - v_fine| / mean |v_fine|"


def averaged_difference(coarse, fine) -> float:
    """The paper's averaged velocity difference of two profiles at the same points."""
    c, f = np.asarray(coarse, float), np.asarray(fine, float)
    return float(np.mean(np.abs(c - f)) / np.mean(np.abs(f)))


def _compare(levels: list[dict]) -> None:
    for a, b in zip(levels[:-1], levels[1:], strict=True):
        a["difference_to_finer"] = averaged_difference(a["profile_m_s"], b["profile_m_s"])
    levels[-1]["difference_to_finer"] = None


def _parts(progress, sizes):
    """Reporters for the levels, each weighted by its element count (~ 1 / h^2)."""
    return members(progress, [h**-2 for h in sizes],
                   [f"level {i + 1} of {len(sizes)}, h = {h:g} m" for i, h in enumerate(sizes)])


def drum_mesh_study(params: drum.DrumParameters, sizes, n_points: int = 10,
                    progress=None) -> dict:
    """Table 1 drum rows: the steady drum flow for each element size in ``sizes`` (m, the
    flowing layer's ``size_surface``), compared by the streamwise surface speed at
    ``n_points`` stations. A level that is another level's warm start is solved once."""
    sizes = sorted((float(h) for h in sizes), reverse=True)
    levels, solved = [], {}
    for h, part in zip(sizes, _parts(progress, sizes), strict=True):
        level = replace(params, size_surface=h)
        warm = None if level.warm_start_size is None else solved.get(level.warm_start_size)
        sol = drum.solve_drum(level, progress=part, warm_start=warm)
        solved[h] = sol
        *_, L, _, _ = drum.surface_frame(sol)
        prof = drum.surface_profile(sol, n_stations=n_points)
        xs = np.linspace(-0.9 * L, 0.9 * L, n_points)
        levels.append({"element_size_m": h, "elements": sol.drum.elements,
                       "wall_time_s": sol.wall_time_s,
                       "delta0_m": float(np.nanmax(prof["delta"])),
                       "profile_m_s": np.interp(xs, prof["x"], prof["u_s"]).tolist()})
    _compare(levels)
    return {"levels": levels, "metric": METRIC,
            "compared": f"streamwise surface velocity at {n_points} stations"}


def hopper_mesh_study(cfg: hopper.HopperConfig, sizes, n_points: int = 10,
                      progress=None) -> dict:
    """Table 1 hopper rows: the settled, then opened, vessel (the open-outlet flow) for each
    element size in ``sizes`` (m), compared by the downward speed at ``n_points`` points
    across the orifice; the wall time is that of the settle and open-outlet solves."""
    sizes = sorted((float(h) for h in sizes), reverse=True)
    levels = []
    for h, part in zip(sizes, _parts(progress, sizes), strict=True):
        c = replace(cfg, mesh_size=h)
        t0 = time.perf_counter()
        flow, x, _ = hopper.open_outlet_state(c, progress=part)
        wall = time.perf_counter() - t0
        _, v = hopper.outlet_profile(c, flow, x, n_points)
        levels.append({"element_size_m": h, "elements": int(flow.mesh.nelements),
                       "wall_time_s": wall, "profile_m_s": v.tolist(),
                       "discharge_rate_kg_s": c.density * flow.flux(x, "outlet")})
    _compare(levels)
    return {"levels": levels, "metric": METRIC,
            "compared": f"downward speed at {n_points} points across the outlet"}


def table1_rows(study: dict, scene: str) -> list[dict]:
    """Rows of ``results/tables/table1.csv`` (:data:`granseg.plotting.fem.TABLE_01_FIELDS`)."""
    rows = []
    for r in study["levels"]:
        d = r["difference_to_finer"]
        rows.append({"scene": scene, "element_size_m": r["element_size_m"],
                     "elements": r["elements"], "wall_time_s": r["wall_time_s"],
                     "difference_to_finer": "" if d is None else d,
                     "compared": study["compared"], "delta0_m": r.get("delta0_m", ""),
                     "discharge_rate_kg_s": r.get("discharge_rate_kg_s", "")})
    return rows
