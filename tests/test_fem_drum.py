"""Tests of the planar Taylor–Hood flow solver and the drum scene."""

from dataclasses import replace

import numpy as np
import pytest
from skfem import Functional, MeshTri, asm

from granseg import io as gio
from granseg.errors import ConvergenceError, ParameterError
from granseg.fem import drum as fd
from granseg.fem.drum import solve as fd_solve
from granseg.fem.forms import PlanarFlow, circle_wall, vector_dofs
from granseg.fem.mesh import annulus, drum_section
from granseg.fem.rheology import DruckerPrager, Newtonian
from granseg.progress import Progress

PI = np.pi


def _exact_u(x):
    X, Y = x
    return np.array([PI * np.sin(PI * X) ** 2 * np.sin(2 * PI * Y),
                     -PI * np.sin(2 * PI * X) * np.sin(PI * Y) ** 2])


def _force(x):
    """f = -Laplace(u) + grad(p) for the exact u above and p = cos(pi x) cos(pi y), eta = 1."""
    X, Y = x
    lap1 = 2 * PI**3 * np.sin(2 * PI * Y) * (2 * np.cos(2 * PI * X) - 1)
    lap2 = -2 * PI**3 * np.sin(2 * PI * X) * (2 * np.cos(2 * PI * Y) - 1)
    return np.array([-lap1 - PI * np.sin(PI * X) * np.cos(PI * Y),
                     -lap2 - PI * np.cos(PI * X) * np.sin(PI * Y)])


def test_stokes_manufactured_solution_observed_order():
    """Stokes on the unit square, u = curl of sin^2(pi x) sin^2(pi y), p = cos(pi x) cos(pi y):
    Taylor-Hood P2/P1 gives L2 velocity order ~3 and pressure order >= 2 (log-log fit)."""
    eu, ep, hs = [], [], []
    for n in (2, 3, 4):
        m = MeshTri.init_sqsymmetric().refined(n)
        pr0 = PlanarFlow(m, Newtonian(), gravity=(0, 0), inertia=False)
        d = pr0.ubasis.get_dofs().all()
        pr = PlanarFlow(m, Newtonian(), gravity=(0, 0), inertia=False,
                        dirichlet=(d, np.zeros(d.size)), body_force=_force, pressure_gauge=True)
        r = pr.newton(tol=1e-10, max_iter=3)
        uu = pr.ubasis.interpolate(r.u)
        pp = pr.pbasis.interpolate(r.p)
        pmean = asm(Functional(lambda w: w.p), pr.pbasis, p=pp)
        eu.append(np.sqrt(asm(Functional(lambda w: np.sum((w.u - _exact_u(w.x)) ** 2, axis=0)),
                              pr.ubasis, u=uu)))
        ep.append(np.sqrt(asm(Functional(
            lambda w: (w.p - w.pmean - np.cos(PI * w.x[0]) * np.cos(PI * w.x[1])) ** 2),
            pr.pbasis, p=pp, pmean=pmean)))
        hs.append(2.0**-n)
    ou = np.polyfit(np.log(hs), np.log(eu), 1)[0]
    op = np.polyfit(np.log(hs), np.log(ep), 1)[0]
    assert 2.7 < ou < 3.4
    assert op > 1.8


@pytest.mark.parametrize("mu_w, sticks", [(1.0, True), (0.4, False)])
def test_coulomb_wall_stick_and_slip(mu_w, sticks):
    """Annular Couette flow, inner cylinder (r = 0.5) at omega = 1, outer wall (r = 1) at rest
    with Coulomb friction under normal stress 1, eta = 1. Exact: u = A r + B / r, wall shear
    2 eta B / R2^2. No slip needs mu_w >= 2/3: mu_w = 1 sticks; mu_w = 0.4 slips with
    B = mu_w / 2, A = 1 - 4 B, slip speed A + B = 0.4."""
    m, bnd = annulus(0.5, 1.0, 0.06)
    wall = circle_wall(bnd["outer"], radius=1.0, omega=0.0, friction=mu_w,
                       slip_regularisation=1e-4, penalty=1e6, normal_stress=1.0)
    pr0 = PlanarFlow(m, Newtonian(), gravity=(0, 0), inertia=False)
    dofs = pr0.ubasis.get_dofs(bnd["inner"]).all()
    val = vector_dofs(pr0.ubasis, lambda X: np.array([-X[1], X[0]]))
    pr = PlanarFlow(m, Newtonian(), gravity=(0, 0), inertia=False, walls=[wall],
                    pressure_gauge=True, dirichlet=(dofs, val[dofs]))
    r = pr.newton(tol=1e-9, max_iter=30)
    nod = np.unique(m.facets[:, bnd["outer"]])
    b = pr.ubasis
    x, y = m.p[:, nod]
    slip = (-y * r.u[b.nodal_dofs[0, nod]] + x * r.u[b.nodal_dofs[1, nod]]) / np.hypot(x, y)
    if sticks:
        assert np.max(np.abs(slip)) < 1e-3
    else:
        B = mu_w / 2
        assert np.mean(slip) == pytest.approx(1 - 4 * B + B, rel=0.02)


def test_nonconvergence_is_an_error():
    """A nonlinear drum solve cut to one Newton iteration raises ConvergenceError with history."""
    p = fd.DrumParameters(size_surface=0.012, regularisation=1.0)
    drum, pr = fd_solve._build(p, fd.initial_surface(p), 1.0)
    u, pp = fd_solve._initial_state(p, drum, pr)
    with pytest.raises(ConvergenceError, match="residual history") as info:
        pr.newton(u, pp, tol=1e-12, max_iter=1, u_scale=0.056)
    assert len(info.value.history) == 2


def test_drum_parameters_reject_bad_values():
    with pytest.raises(ParameterError, match="fill_fraction"):
        fd.DrumParameters(fill_fraction=1.5)
    with pytest.raises(ParameterError, match="omega"):
        fd.DrumParameters(omega=-1.0)
    with pytest.raises(ParameterError, match="rheology"):
        fd.DrumParameters(rheology="bingham")


def test_initial_surface_area_and_mesh():
    """The initial chord holds the fill fraction; the mesh names wall and free surface."""
    for f in (0.3, 0.5, 0.7):
        p = fd.DrumParameters(fill_fraction=f, size_surface=0.01)
        X = fd.initial_surface(p)
        assert fd.section_area(X, p.radius) == pytest.approx(f * np.pi * p.radius**2, rel=1e-9)
    dm = drum_section(0.075, fd.initial_surface(fd.DrumParameters(size_surface=0.01)), 0.01)
    assert set(dm.boundaries) == {"wall", "free_surface"}
    assert dm.area() == pytest.approx(0.5 * np.pi * 0.075**2, rel=0.02)


def test_lens_model_centre_speed():
    """Lens model: u_s(0) = omega L^2 / delta0 (0.285 m/s for delta0 = 14.8 mm, L = 75 mm)."""
    assert fd.lens_surface_velocity(0.0, 14.8e-3, 0.075, 0.75) == pytest.approx(0.285, rel=2e-3)


def test_drum_coarse_run_and_export(tmp_path):
    """A coarse drum run reaches a steady surface (kinematic residual below its tolerance),
    keeps the area, gives a flowing layer, and its export passes the contract reader."""
    p = fd.DrumParameters(size_surface=0.008, kinematic_tol=0.03, cfl=0.5)
    lines = []
    sol = fd.solve_drum(p, progress=Progress(lines.append, every=0.0))
    # progress: continuation, then surface steps by the kinematic residual, ending at 100 %
    done = [float(ln.split(" % done")[0].split()[-1]) for ln in lines]
    assert done == sorted(done) and done[-1] == 100.0
    assert any("continuation lambda" in ln for ln in lines)
    assert sum("surface step" in ln for ln in lines) == sol.history["surface_steps"] + 1
    s = fd.write_outputs(sol, tmp_path / "fields.nc", tmp_path / "flow.vtu",
                         tmp_path / "summary.json", grid_spacing=2.5e-3)
    assert s["kinematic_residual"] < 0.03
    assert abs(s["area_error"]) < 0.02
    assert 0.004 < s["delta0_m"] < 0.03
    assert 15.0 < s["repose_angle_deg"] < 40.0
    flow = gio.load_flow(tmp_path / "fields.nc")
    cells = flow.material_fraction[0].sum() * flow.dx * flow.dy
    assert cells == pytest.approx(sol.drum.area(), rel=0.01)
    # bed in solid-body rotation: near the wall at the bottom u_x ~ omega R
    j = np.argmin(np.abs(flow.y + 0.07))
    i = np.argmin(np.abs(flow.x))
    assert flow.velocity_x[0, j, i] == pytest.approx(0.75 * 0.07, rel=0.1)
    # separate export step from the native file gives the same contract file content
    fd.export_fields(tmp_path / "flow.vtu", tmp_path / "summary.json", tmp_path / "f2.nc",
                     grid_spacing=2.5e-3)
    flow2 = gio.load_flow(tmp_path / "f2.nc")
    np.testing.assert_allclose(flow2.velocity_x, flow.velocity_x, atol=1e-12)
    np.testing.assert_allclose(flow2.material_fraction, flow.material_fraction, atol=1e-12)
    import json
    summ = json.loads((tmp_path / "summary.json").read_text())
    assert summ["elements"] == sol.drum.elements and summ["wall_time_s"] > 0


def test_drucker_prager_default_matching_is_plane_strain():
    assert DruckerPrager(friction_angle=23.6).mu == pytest.approx(np.sin(np.radians(23.6)))


def test_warm_start_solve_is_reused_not_repeated():
    """A mesh study's coarse level serves as the next level's warm start: the same solution as
    the solve that computes its own warm start (the result does not depend on who solved it)."""
    coarse = fd.DrumParameters(size_surface=0.012, warm_start_size=None, kinematic_tol=0.03)
    fine = replace(coarse, size_surface=0.009, warm_start_size=0.012)
    a = fd.solve_drum(fine)
    lines = []
    b = fd.solve_drum(fine, warm_start=fd.solve_drum(replace(coarse, warm_start_size=0.012)),
                      progress=Progress(lines.append, every=0.0))
    np.testing.assert_array_equal(a.u, b.u)
    np.testing.assert_array_equal(a.surface, b.surface)
    assert not any("warm start" in ln for ln in lines)  # not solved again
    assert a.history["warm_start"]["surface_steps"] == b.history["warm_start"]["surface_steps"]
