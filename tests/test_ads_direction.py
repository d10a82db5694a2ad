"""The percolation direction option (granseg.ads.grid.Grid.face_percolation): the paper's
direction along gravity and the Gray-Thornton / Fan et al. direction along the gravity component
normal to the local shear plane, ``S gamma c (1 - c) (g . n) n``.

(a) the x-face percolation flux reproduces the exact steady segregation-diffusion profile with
the observed order of the y-face one (the 1-D balance transposed); (b) a horizontal shear flow
gives the paper's result to the last bit; (c) a vertical stream percolates nothing; (d) a
moving-material (hopper-like) discharge with x-face percolation conserves both species to
1e-12 and stays in [0, 1]; the compiled kernels agree with their reference forms bit for bit;
the paper's scheme refuses the option."""

from dataclasses import replace

import numpy as np
import pytest
from test_hopper_ads_solver import _march_both, funnel_vessel

import granseg.ads as ads
from granseg import io as gio
from granseg.ads import problem as prob_mod
from granseg.ads import solver as ads_solver
from granseg.ads import verification as v
from granseg.ads.finite_volume import FVStepper
from granseg.ads.grid import Grid
from granseg.ads.problem import build_problem
from granseg.errors import ParameterError
from granseg.flows import analytic


def _transposed_logistic(scheme, n, monkeypatch, **extra):
    """The steady logistic balance of :func:`granseg.ads.verification.steady_logistic` along
    x: a closed box of ``n`` columns at rest, no y-face percolation, and x-face percolation
    of rate ``-gamma`` (leftward, towards x = 0) on the open x-faces; error against the exact
    cell averages as in the y case."""
    p = v.LAYER
    h = p["h"]
    real = ads_solver.build_problem

    def leftward(*a, **k):
        prob, diag = real(*a, **k)
        ox, _ = prob.grid.open_faces(prob.active)
        gx = np.where(ox, -p["gamma"], 0.0)[None]
        return replace(prob, gy=np.zeros_like(prob.gy), gx=gx, direction="shear_normal"), diag

    monkeypatch.setattr(ads_solver, "build_problem", leftward)
    flow = analytic.sheared_layer(height=2 * h / n, length=h, shear_rate=0.0, nx=n, ny=2,
                                  periodic_x=False)
    ds = ads.solve(flow, diffusivity=p["D"], percolation_length=p["S"], initial_fines=p["c0"],
                   t_end=40.0, steady_tol=1e-9, scheme=scheme, **extra)
    monkeypatch.setattr(ads_solver, "build_problem", real)
    c = ds["concentration_small"].isel(time=-1).values
    assert np.array_equal(c[0], c[1])  # no y-dependence
    Pe = p["S"] * p["gamma"] * h / p["D"]
    A = (1 - np.exp(-Pe * (1 - p["c0"]))) / (np.exp(Pe * p["c0"]) - 1)
    z = np.arange(n + 1) / n
    exact = v._logistic_cell_average(z[:-1], z[1:], Pe, A)
    return float(np.mean(np.abs(c[0] - exact))), ds


@pytest.mark.parametrize("scheme, lo, hi", [(ads.DEFAULT_SCHEME, 1.8, 3.0),
                                            ("upwind", 0.8, 1.2)])
def test_x_face_percolation_reproduces_the_exact_steady_profile_like_the_y_faces(
        scheme, lo, hi, monkeypatch):
    grids = [12, 24, 48]
    ex = [_transposed_logistic(scheme, n, monkeypatch)[0] for n in grids]
    ey = [v.steady_logistic(scheme, n)["error"] for n in grids]
    ox, oy = v._fit_order(grids, ex), v._fit_order(grids, ey)
    assert lo <= ox <= hi, (ex, ox)
    assert abs(ox - oy) < 0.05, (ox, oy)
    np.testing.assert_allclose(ex, ey, rtol=1e-4)
    _, ds = _transposed_logistic(scheme, 24, monkeypatch)
    assert abs(ds.attrs["fines_relative_change"]) <= 1e-12
    c = ds["concentration_small"].values
    assert np.nanmin(c) >= 0.0 and np.nanmax(c) <= 1.0


@pytest.mark.parametrize("geometry, periodic", [("planar", True), ("planar", False),
                                                ("axisymmetric", False)])
@pytest.mark.parametrize("shear", ["dvx_dy", "magnitude"])
def test_horizontal_shear_gives_the_papers_result_to_the_last_bit(geometry, periodic, shear):
    flow = analytic.sheared_layer(height=0.01, length=0.004, shear_rate=10.0, nx=6, ny=24,
                                  geometry=geometry, periodic_x=periodic)
    kw = {"diffusivity": 1e-6, "percolation_length": 5e-4, "initial_fines": 0.3,
          "t_end": 0.5, "output_every": 0.25, "shear": shear}
    paper = ads.solve(flow, **kw)
    gt = ads.solve(flow, direction="shear_normal", **kw)
    assert np.array_equal(paper.concentration_small.values, gt.concentration_small.values,
                          equal_nan=True)
    assert paper.attrs["dt_s"] == gt.attrs["dt_s"]
    assert (paper.attrs["percolation_direction"], gt.attrs["percolation_direction"]) == (
        "gravity", "shear_normal")
    c = paper.concentration_small.values[-1]
    assert np.nanmax(c) - np.nanmin(c) > 0.05  # it does segregate


def _vertical_stream(nx=16, ny=20, w=0.01, gamma=10.0, v0=0.05):
    """A closed box of material in a purely vertical, sheared stream ``v_y = -(v0 + gamma x)``,
    ``v_x = 0`` (streamlines along gravity)."""
    x = (np.arange(nx) + 0.5) * w / nx
    y = (np.arange(ny) + 0.5) * w / ny
    vy = -(v0 + gamma * x)[None, :] * np.ones((ny, 1))
    return gio.flow_dataset(x=x, y=y, velocity_x=np.zeros((1, ny, nx)),
                            velocity_y=vy[None], material_fraction=np.ones((1, ny, nx)),
                            geometry="planar", periodic_x=False, title="vertical stream",
                            what="test")


def test_a_vertical_stream_percolates_nothing_along_the_shear_normal():
    flow = ads_solver.as_flow(_vertical_stream())
    common = {"D": 0.0, "S": 1e-3, "shear": "magnitude", "threshold": 0.5}
    paper, _ = build_problem(flow, **common)
    gt, _ = build_problem(flow, direction="shear_normal", **common)
    assert paper.gx is None and paper.gy.max() == pytest.approx(10.0)  # |dv_y/dx| = gamma
    assert not gt.gx.any() and not gt.gy.any()
    kw = {"diffusivity": 0.0, "percolation_length": 1e-3, "initial_fines": 0.3, "t_end": 0.2,
          "shear": "magnitude"}
    c_gt = ads.solve(flow, direction="shear_normal", **kw).concentration_small.values[-1]
    c_paper = ads.solve(flow, **kw).concentration_small.values[-1]
    # the same bits as with no percolation at all (S = 0, same step): only advection acts,
    # which keeps the uniform state to round-off
    dt = ads.solve(flow, direction="shear_normal", **kw).attrs["dt_s"]
    c_none = ads.solve(flow, **{**kw, "percolation_length": 0.0}, dt=dt)
    assert np.array_equal(c_gt, c_none.concentration_small.values[-1])
    assert np.max(np.abs(c_gt - 0.3)) <= 1e-10
    assert np.max(np.abs(c_paper - 0.3)) > 0.05


def test_an_inclined_stream_percolates_normal_to_its_streamlines():
    """A uniform stream down a slope at angle theta: (g . n) n has x-component
    sin(theta) cos(theta) away from the downhill side's normal and y-component -cos^2(theta)."""
    theta = np.deg2rad(30.0)
    nx = ny = 8
    x = (np.arange(nx) + 0.5) * 1e-3
    y = (np.arange(ny) + 0.5) * 1e-3
    X, Y = np.meshgrid(x, y)
    s = 1.0 + 100.0 * (Y * np.cos(theta) + X * np.sin(theta))  # speed grows along n
    vx, vy = -s * np.cos(theta), -s * np.sin(theta)  # down the slope towards -x
    g = Grid(x, y)
    act = np.ones((ny, nx), bool)
    ox, oy = g.open_faces(act)
    gx, gy = g.face_percolation(vx, vy, act, ox, oy, "dvx_dy", "shear_normal")
    gy0 = g.face_shear(vx, vy, act, oy, "dvx_dy")
    gx0 = g.face_shear_x(vx, vy, act, ox, "dvx_dy")
    np.testing.assert_allclose(gy[oy], gy0[oy] * np.cos(theta) ** 2, rtol=1e-12)
    np.testing.assert_allclose(gx[ox], gx0[ox] * np.sin(theta) * np.cos(theta), rtol=1e-12)
    assert (gx[ox] > 0).all()  # n = (sin, -cos) into the bed: fines move +x, down


@pytest.mark.parametrize("geometry", ["axisymmetric", "planar"])
@pytest.mark.parametrize("scheme", ["muscl-vanleer", "upwind"])
def test_moving_material_discharge_with_x_face_percolation_conserves_and_stays_bounded(
        geometry, scheme, monkeypatch):
    """The funnel vessel emptying through its outlet with the Gray-Thornton direction: the
    x-faces percolate (nonzero ``Wx``), both species' inventories (vessel plus discharged)
    change by <= 1e-12, every concentration stays in [0, 1], the compiled step equals its
    NumPy form bit for bit, and the outflow differs from the paper direction's."""
    flow = funnel_vessel(geometry=geometry)
    real = build_problem

    def gt(*a, **k):
        return real(*a, **{**k, "direction": "shear_normal"})

    monkeypatch.setattr(prob_mod, "build_problem", gt)
    (a, ca, ra), (b, cb, rb) = _march_both(flow, 1e-8, 1e-3, 0.2, scheme, 4.0)
    monkeypatch.undo()
    assert a.Wx is not None and np.abs(a.Wx).max() > 0
    for x, y in ((a.q, b.q), (a.m, b.m), (ca, cb), (ra, rb)):
        assert np.array_equal(x, y, equal_nan=True)
    kw = {"diffusivity": 1e-8, "percolation_length": 1e-3, "initial_fines": 0.2,
          "t_end": 4.0, "output_every": 0.5, "scheme": scheme}
    ds = ads.solve(flow, direction="shear_normal", **kw)
    assert abs(ds.attrs["fines_relative_change"]) <= 1e-12
    assert abs(ds.attrs["large_relative_change"]) <= 1e-12
    c = ds.concentration_small.values
    assert np.nanmin(c) >= 0.0 and np.nanmax(c) <= 1.0
    f = ds.discharged_fines_fraction.values
    assert np.nanmin(f) >= 0.0 and np.nanmax(f) <= 1.0
    paper = ads.solve(flow, **kw).discharged_fines_fraction.values
    assert not np.allclose(f, paper, equal_nan=True)


def test_fused_step_with_x_face_percolation_is_the_reference_step_bit_for_bit(reference_step):
    flow = ads_solver.as_flow(analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75,
                                                 nx=40, ny=40))
    problem, _ = build_problem(flow, D=1e-5, S=5e-4, shear="dvx_dy", threshold=0.5,
                               direction="shear_normal")
    problem = replace(problem, times=np.array([0.0, 1.0]),
                      Fx=np.stack([problem.Fx[0], 0.5 * problem.Fx[0]]),
                      Fy=np.stack([problem.Fy[0], 0.5 * problem.Fy[0]]),
                      gy=np.stack([problem.gy[0], 2.0 * problem.gy[0]]),
                      gx=np.stack([problem.gx[0], 2.0 * problem.gx[0]]))
    assert np.abs(problem.gx).max() > 0
    for scheme in ("muscl-vanleer", "upwind"):
        st = FVStepper(ads.SCHEMES[scheme], problem)
        rng = np.random.default_rng(3)
        a = np.where(problem.active, rng.uniform(0.05, 0.95, problem.active.shape), 0.0)
        b = a.copy()
        dt = 0.9 * st.dt_limit
        for k in range(12):
            t = 0.1 + k * dt
            tm = t + 0.5 * dt
            rb = reference_step(b, st.invm, st.act, problem.at(problem.Fx, tm), st.Kx,
                                problem.at(st.Wx, tm), problem.at(problem.Fy, tm), st.Ky,
                                problem.at(st.Wy, tm), st.no_sink, False, st.scheme.order,
                                st.scheme.lim, dt, st.scheme.stages)
            ra = st.step(a, t, dt)
            assert ra == rb
        assert np.array_equal(a, b)
        assert 0.0 <= a[problem.active].min() and a[problem.active].max() <= 1.0


def test_implicit_steady_solver_finds_the_explicit_steady_state_with_x_faces(monkeypatch):
    """The implicit solver's Jacobian carries the x-face percolation: the same steady state."""
    for scheme in ("upwind", ads.DEFAULT_SCHEME):
        ex, _ = _transposed_logistic(scheme, 24, monkeypatch)
        im, _ = _transposed_logistic(scheme, 24, monkeypatch, steady_solver="implicit")
        assert im == pytest.approx(ex, rel=1e-3)


def test_the_papers_scheme_and_an_unknown_direction_are_refused_in_one_line():
    flow = analytic.sheared_layer(height=0.01, length=0.004, shear_rate=10.0, nx=4, ny=8)
    kw = {"diffusivity": 1e-6, "percolation_length": 5e-4, "initial_fines": 0.3,
          "t_end": 0.1}
    with pytest.raises(ParameterError, match="along gravity only") as info:
        ads.solve(flow, scheme="liu-lax-wendroff", direction="shear_normal", **kw)
    assert "\n" not in str(info.value)
    with pytest.raises(ParameterError, match="direction must be one of"):
        ads.solve(flow, direction="normal", **kw)
