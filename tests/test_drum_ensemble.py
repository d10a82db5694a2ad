"""The drum's Fig. 6 ensemble: reproducible members within their priors, run-table entries,
and the band and grid effect of centre-line profiles."""

import numpy as np
import pytest

from granseg import drum_ensemble as de
from granseg.errors import ParameterError


def test_members_are_reproducible_and_log_uniform_within_their_factors():
    a = de.members(16.1e-6, 0.29e-3, n=400, seed=7, diffusivity_factor=2.0,
                   percolation_factor=3.0)
    b = de.members(16.1e-6, 0.29e-3, n=5, seed=7, diffusivity_factor=2.0,
                   percolation_factor=3.0)
    assert a[:5] == b  # member k does not depend on the member count
    D = np.array([m["diffusivity"] for m in a])
    S = np.array([m["percolation_length"] for m in a])
    assert D.min() >= 16.1e-6 / 2 and D.max() <= 16.1e-6 * 2
    assert S.min() >= 0.29e-3 / 3 and S.max() <= 0.29e-3 * 3
    # log-uniform: log(x / x0) / log(f) uniform on [-1, 1], mean 0 and variance 1/3
    for x, x0, f in ((D, 16.1e-6, 2.0), (S, 0.29e-3, 3.0)):
        u = np.log(x / x0) / np.log(f)
        assert abs(u.mean()) < 0.1 and u.var() == pytest.approx(1 / 3, abs=0.05)
    with pytest.raises(ParameterError, match="0.5"):
        de.members(1e-6, 1e-3, n=2, seed=0, diffusivity_factor=0.5, percolation_factor=2.0)


def test_member_runs_are_steady_runs_on_the_members_grid_with_the_central_run():
    drum = {"segregation": {"diffusivity": 16.1e-6, "percolation_length": 0.29e-3},
            "ads": {"steady_solver": "implicit"},
            "ensemble": {"members": 3, "seed": 1, "grid_factor": 0.5, "diffusivity_factor": 2.0,
                         "percolation_factor": 2.0, "level": 0.9}}
    runs = de.member_runs(drum)
    central = [k for k, v in runs.items() if v["roles"] == ["ensemble_central"]]
    assert central == ["D16.1_S0.29_g0.5"] and len(runs) == 4
    assert all(v["grid_factor"] == 0.5 and v["steady_solver"] == "implicit"
               for v in runs.values())
    assert de.member_runs({**drum, "ensemble": None}) == {}


def test_band_of_profiles_and_grid_effect():
    z = de.DEPTHS
    profiles = [(z, 0.5 + a * z) for a in np.linspace(-0.2, 0.2, 21)]
    profiles[0][1][:5] = np.nan  # a member that does not sample the deepest points
    band = de.centreline_band(profiles, level=0.9)
    assert band["m"][0] == pytest.approx(z[5])  # only depths every member samples
    np.testing.assert_allclose(band["median"], 0.5, atol=1e-12)
    # quantiles of a + z over a uniform grid of slopes: width 0.9 * 0.4 |z|
    np.testing.assert_allclose(band["width"], 0.36 * np.abs(band["m"]), atol=1e-12)
    assert de.grid_effect((z, 0.5 + 0.01 * z), (z, 0.5 + 0.0 * z)) == pytest.approx(
        0.01 * np.mean(np.abs(z)))
