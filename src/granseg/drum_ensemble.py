"""The drum's prediction ensemble: the steady centre-line profile (Fig. 6) with a band.

The drum has no calibration of its own: the paper takes D and S from Schlick et al.'s DEM
(16.1 mm2/s, 0.29 mm) with no stated uncertainty. The ensemble therefore draws both from stated
priors, log-uniform within a factor of their configured values: for D the spread of the
shear-rate diffusion correlation's coefficient (0.04-0.11 in the literature granseg cites, about
a factor 2 [literature, factor assumed]); for S the range the paper's own sensitivity study
spans (Fig. 7: a factor 2 each way [assumed]). Member ``k`` uses the ``k``-th pair of uniforms
of ``numpy.random.default_rng(seed)``, so it does not depend on the member count. Each member is
a steady ADS run of the drum table (role ``ensemble``) on a scaled grid for cost; the band is
the pointwise equal-tailed quantile of the members' centre-line profiles
(:func:`granseg.uncertainty.bands`), and the grid's effect is measured by the baseline (D, S)
run on the members' grid against the full-grid baseline.
"""

from __future__ import annotations

import numpy as np

from .config import run_label
from .errors import ParameterError
from .plotting.profiles import centre_line
from .uncertainty import bands

#: Depths (delta / R0) on which the band is reported: the surface to the wall.
DEPTHS = np.linspace(-1.0, 0.0, 101)


def members(diffusivity: float, percolation_length: float, *, n: int, seed: int,
            diffusivity_factor: float, percolation_factor: float) -> list[dict]:
    """``n`` members ``{"member", "diffusivity", "percolation_length"}`` (SI units), each
    log-uniform in ``[x / f, x f]`` about its configured value."""
    if n < 1 or diffusivity_factor < 1 or percolation_factor < 1:
        raise ParameterError(f"drum ensemble needs members >= 1 and factors >= 1, got {n!r}, "
                             f"{diffusivity_factor!r}, {percolation_factor!r}")
    u = np.random.default_rng(seed).random((n, 2))
    D = diffusivity * diffusivity_factor ** (2 * u[:, 0] - 1)
    S = percolation_length * percolation_factor ** (2 * u[:, 1] - 1)
    return [{"member": k, "diffusivity": float(D[k]), "percolation_length": float(S[k])}
            for k in range(n)]


def member_runs(drum: dict) -> dict[str, dict]:
    """Run-table entries (``granseg.config.drum_runs`` form) of the members configured in
    ``drum["ensemble"]`` (role ``ensemble``) and of the baseline D and S on the members' grid
    (role ``ensemble_central``, the grid's effect); none without that block."""
    ens = drum.get("ensemble")
    if not ens:
        return {}
    seg, f = drum["segregation"], float(ens["grid_factor"])
    solver = drum["ads"].get("steady_solver", "explicit")
    runs = {run_label(seg["diffusivity"], seg["percolation_length"], f): {
        "diffusivity": float(seg["diffusivity"]),
        "percolation_length": float(seg["percolation_length"]), "grid_factor": f,
        "steady_solver": solver, "snapshot_run": False, "roles": ["ensemble_central"]}}
    for m in members(seg["diffusivity"], seg["percolation_length"], n=int(ens["members"]),
                     seed=int(ens["seed"]), diffusivity_factor=float(ens["diffusivity_factor"]),
                     percolation_factor=float(ens["percolation_factor"])):
        runs[run_label(m["diffusivity"], m["percolation_length"], f)] = {
            "diffusivity": m["diffusivity"], "percolation_length": m["percolation_length"],
            "grid_factor": f, "steady_solver": solver, "snapshot_run": False,
            "roles": ["ensemble"]}
    return runs


def profile(ds, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """A run's steady centre-line c_s on :data:`DEPTHS` (NaN outside the sampled line)."""
    z, c, _ = centre_line(ds, radius)
    z, c = np.asarray(z, float), np.asarray(c, float)
    ok = np.isfinite(z) & np.isfinite(c)
    order = np.argsort(z[ok])
    zs, cs = z[ok][order], c[ok][order]
    return DEPTHS, np.interp(DEPTHS, zs, cs, left=np.nan, right=np.nan)


def centreline_band(profiles, level: float = 0.9) -> dict:
    """Median and ``level`` band of member profiles ``[(depths, c), ...]`` on their common
    depths (those every member samples)."""
    curves = []
    for z, c in profiles:
        ok = np.isfinite(c)
        curves.append((np.asarray(z)[ok], np.asarray(c)[ok]))
    return bands(curves, level)


def grid_effect(coarse, fine) -> float:
    """Mean |c_coarse - c_fine| over the depths both profiles sample."""
    (_, a), (_, b) = coarse, fine
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.mean(np.abs(a[ok] - b[ok])))
