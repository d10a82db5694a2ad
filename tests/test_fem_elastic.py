"""Tests of the elastic-constants and dilatancy check (granseg.fem.elastic, granseg.fem.evp_layer)
and of the volume source of the planar Taylor–Hood solver."""

import json

import numpy as np
import pytest
from skfem import MeshTri

from granseg import io as gio
from granseg.errors import ConvergenceError, ParameterError
from granseg.fem import drum as fd
from granseg.fem import elastic as el
from granseg.fem import evp_layer as ev
from granseg.fem.forms import PlanarFlow, vector_dofs
from granseg.fem.rheology import DruckerPrager, Newtonian

E, NU, PSI = 3.65e6, 0.065, 0.1  # the paper's Table 2 values (config scenes.drum.material)


@pytest.mark.parametrize("deviatoric", [True, False])
def test_volume_source_exact_solution(deviatoric):
    """Stokes (eta = 2) on the unit square with div u = s = 2 a x: the exact solution
    u = (a x^2, 0) with p = 2 eta a x (deviatoric stress: D' = diag(a x, -a x)) or
    p = 4 eta a x (full D = diag(2 a x, 0)) lies in P2/P1 and is reproduced up to the
    pressure gauge's 1e-10 perturbation."""
    a, eta = 0.7, 2.0
    m = MeshTri.init_sqsymmetric().refined(2)
    pr0 = PlanarFlow(m, Newtonian(viscosity_value=eta), gravity=(0, 0), inertia=False)
    d = pr0.ubasis.get_dofs().all()

    def exact(x):
        return np.array([a * x[0] ** 2, 0 * x[1]])

    pr = PlanarFlow(m, Newtonian(viscosity_value=eta), gravity=(0, 0), inertia=False,
                    dirichlet=(d, vector_dofs(pr0.ubasis, exact)[d]), pressure_gauge=True,
                    deviatoric=deviatoric)
    net = pr.set_volume_source(lambda x: 2 * a * x[0])
    assert net == pytest.approx(a, rel=1e-12)  # int_0^1 2 a x dx
    r = pr.newton(tol=1e-12, max_iter=3)
    u_ex = vector_dofs(pr.ubasis, exact)
    np.testing.assert_allclose(r.u, u_ex, atol=1e-9)  # the 1e-10 pressure gauge term
    x = pr.pbasis.doflocs[0]
    slope = np.polyfit(x, r.p, 1)[0]
    assert slope == pytest.approx((2.0 if deviatoric else 4.0) * eta * a, rel=1e-9)
    # without the source the same Dirichlet data cannot be met: the check can fail
    pr.set_volume_source(None)
    with pytest.raises(Exception):  # noqa: B017 (singular or non-converging either way)
        rr = pr.newton(tol=1e-12, max_iter=3)
        np.testing.assert_allclose(rr.u, u_ex, atol=1e-6)


def test_no_source_is_bit_identical():
    """The default problem (no source, full D) gives bit-identical residuals to one whose source
    was set and removed, and a zero source changes nothing."""
    m = MeshTri.init_sqsymmetric().refined(2)
    rho = Newtonian(viscosity_value=1.0, density=1.0)
    u = np.random.default_rng(1).normal(size=PlanarFlow(m, rho).ubasis.N)
    p = np.random.default_rng(2).normal(size=PlanarFlow(m, rho).pbasis.N)
    a = PlanarFlow(m, rho)
    b = PlanarFlow(m, rho)
    b.set_volume_source(lambda x: 1.0 + x[0])
    b.set_volume_source(None)
    Ra, Ja = a.residual_and_jacobian(u, p)
    Rb, Jb = b.residual_and_jacobian(u, p)
    assert np.array_equal(Ra, Rb) and (Ja != Jb).nnz == 0
    b.set_volume_source(np.zeros(np.asarray(b.pbasis.global_coordinates()).shape[1:]))
    assert np.array_equal(b.residual_and_jacobian(u, p, jacobian=False)[0], Ra)
    with pytest.raises(ParameterError, match="quadrature shape"):
        b.set_volume_source(np.zeros(3))


@pytest.fixture(scope="module")
def coarse_drum(tmp_path_factory):
    """A coarse (8 mm) converged drum run written as solve_flow writes it."""
    tmp = tmp_path_factory.mktemp("drum")
    sol = fd.solve_drum(fd.DrumParameters(size_surface=0.008, kinematic_tol=0.03,
                                          warm_start_size=None))
    fd.write_outputs(sol, native_path=tmp / "native.vtu", summary_path=tmp / "summary.json")
    return sol, tmp


def test_restore_drum_reproduces_the_stored_state(coarse_drum):
    sol, tmp = coarse_drum
    back = fd.restore_drum(tmp / "native.vtu", tmp / "summary.json")
    assert back.drum.elements == sol.drum.elements
    np.testing.assert_allclose(back.drum.mesh.p, sol.drum.mesh.p, atol=0)
    np.testing.assert_array_equal(back.drum.surface_vertices, sol.drum.surface_vertices)
    for k in ("wall", "free_surface"):  # the same vertices, so compare edges as vertex pairs
        def edges(dm, k=k):
            return {tuple(sorted(e)) for e in dm.mesh.facets[:, dm.boundaries[k]].T.tolist()}

        assert edges(back.drum) == edges(sol.drum)
    # same DOF values at the same points (the DOF numbering may differ)
    assert fd.summary(back)["delta0_m"] == pytest.approx(fd.summary(sol)["delta0_m"], rel=1e-9)
    R, _ = back.problem.residual_and_jacobian(back.u, back.p, jacobian=False)
    assert back.problem._norm(R, 0.75 * 0.075) < 1e-7  # converged (the run's tol is 1e-8)


def test_uniform_source_flux_balance(coarse_drum):
    """A prescribed uniform source s0 in the drum: int u . n ds over the boundary equals
    s0 A to the solver tolerance (the material leaves through the free surface)."""
    sol, _ = coarse_drum
    pr = fd.flow_problem(sol.params, sol.drum, sol.params.regularisation)
    pr.deviatoric = True
    s0 = 0.05  # s-1
    net = pr.set_volume_source(lambda x: s0 + 0 * x[0])
    assert net == pytest.approx(s0 * sol.drum.area(), rel=1e-10)
    r = pr.newton(sol.u, sol.p, tol=1e-11, max_iter=40, u_scale=0.75 * 0.075)
    flux = el.boundary_flux(pr, sol.drum, r.u)
    assert flux["total"] == pytest.approx(net, rel=1e-7)
    assert flux["free_surface"] > 0.9 * net  # out through the surface, not the wall penalty


def test_drum_check_detects_exaggerated_cases_and_bounds_the_paper_values(coarse_drum):
    """On the 8 mm mesh. Bounds from the measured changes with margin: E and nu alone changed
    the velocity by 1.3e-4 (L2) on the 8 mm and on the 3 mm mesh -> bound 1e-3; psi = 0.1 deg
    by 1.97e-2 (8 mm) and 1.94e-2 (3 mm), delta0 by -0.6 % and -0.5 % -> bounds 3e-2 and 1 %. The
    control cases must exceed what the bounds allow: E / 100 > 5e-3, psi = 1 deg > 1e-1."""
    sol, _ = coarse_drum
    out = el.drum_check(sol, E, NU, PSI, 0.01, 1.0)
    c = out["cases"]
    assert c["elastic_only"]["velocity_change"]["l2_rel"] < 1e-3
    assert c["exaggerated_modulus"]["velocity_change"]["l2_rel"] > 5e-3
    assert c["dilatant_only"]["velocity_change"]["l2_rel"] < 3e-2
    assert abs(c["paper"]["delta0_change_rel"]) < 1e-2
    assert c["exaggerated_dilation"]["velocity_change"]["l2_rel"] > 1e-1
    # the net dilatant source scales with sin(psi), up to the change of the shear rate itself
    # (the velocity changes by ~16 % at 1 deg)
    ratio = (c["exaggerated_dilation"]["net_source_dilatant_s-1"]
             / c["dilatant_only"]["net_source_dilatant_s-1"])
    assert ratio == pytest.approx(np.sin(np.radians(1.0)) / np.sin(np.radians(0.1)), rel=0.2)
    for case in c.values():  # the boundary flux is the source the state solves
        assert abs(case["flux_balance_error"]) < 1e-6
    # a positive dilation angle swells the bed; E and nu alone give (almost) no net source
    assert c["paper"]["net_source_s-1"] > 0
    assert abs(c["elastic_only"]["net_source_s-1"]) < 1e-2 * c["paper"]["net_source_s-1"]
    # the solved-pressure variant agrees with the lithostatic one for the paper's values
    assert (c["paper_solved_pressure"]["velocity_change"]["l2_rel"]
            == pytest.approx(c["paper"]["velocity_change"]["l2_rel"], rel=0.05))
    json.dumps(gio.strict_json(out), allow_nan=False)


def test_unsettled_source_is_an_error(coarse_drum):
    sol, _ = coarse_drum
    pr = fd.flow_problem(sol.params, sol.drum, sol.params.regularisation)
    with pytest.raises(ParameterError, match="deviatoric"):
        el.solve_with_source(pr, sol.u, sol.p, el.bulk_modulus(E, NU), PSI)
    pr.deviatoric = True
    with pytest.raises(ConvergenceError, match="Picard"):
        el.solve_with_source(pr, sol.u, sol.p, el.bulk_modulus(E, NU), 1.0, picard_tol=1e-12,
                             picard_max_iter=1, newton_tol=1e-8, u_scale=0.75 * 0.075)
    with pytest.raises(ParameterError, match="pressure"):
        el.volume_source(pr, sol.u, sol.p, 1e6, PSI, pressure="mean")


def test_moduli_and_bad_input():
    assert el.bulk_modulus(E, NU) == pytest.approx(E / (3 * (1 - 2 * NU)))
    assert el.shear_modulus(E, NU) == pytest.approx(E / (2 * (1 + NU)))
    with pytest.raises(ParameterError, match="poisson_ratio"):
        el.bulk_modulus(E, 0.5)
    with pytest.raises(ParameterError, match="youngs_modulus"):
        el.shear_modulus(-1.0, NU)


def _layer(G=None, cells=40):
    G = el.shear_modulus(E, NU) if G is None else G
    rheo = DruckerPrager(friction_angle=23.6, density=1500.0, regularisation=0.03,
                         viscosity_min=0.1, pressure_smoothing=5.0)
    return ev.Layer(depth=0.0144, angle_deg=24.3, density=1500.0, gravity=9.8, rheology=rheo,
                    shear_modulus=G, cells=cells)


def test_layer_steady_states_equal_and_match_exact():
    """The EVP steady state is the rigid one to round-off; both match the exact steady
    solution (midpoint quadrature of the inverted flow curve) to the discretisation error."""
    lay = _layer()
    s_r, _ = ev.steady(lay, "rigid")
    s_e, gp = ev.steady(lay, "evp")
    ex = ev.exact_steady(lay)
    assert np.max(np.abs(s_e - s_r)) < 1e-12 * s_r[-1]
    np.testing.assert_allclose(gp, np.diff(s_r) / lay.h, rtol=1e-10)
    assert np.max(np.abs(s_r - ex)) < 2e-4 * ex[-1]
    # finer grid, smaller error
    lay2 = _layer(cells=160)
    s2, _ = ev.steady(lay2, "rigid")
    assert np.max(np.abs(s2 - ev.exact_steady(lay2))) < np.max(np.abs(s_r - ex))


def test_layer_start_up_paper_vs_soft_modulus():
    """Start-up from rest: with the paper's G (De ~ 5e-5) the EVP and rigid layers differ at
    any time by less than 1 % of the steady surface speed (measured 1.1e-3: the elastic waves of
    amplitude tau / sqrt(rho G) excited by the sudden load) and by less than 1 % (relative) at
    t = 1 s (measured 5.6e-4); with G = 5 Pa (De ~ 10) the start-up differs by more than 10 %,
    while the steady states still agree."""
    times = ev.time_grid(1e-6, 1.3, 0.05, 3.0)
    paper = ev.compare(_layer(), times)
    assert paper["deborah_max"] < 1e-3
    assert paper["steady_difference_max_rel"] < 1e-12
    assert paper["transient_difference_max_rel_to_steady_speed"] < 1e-2
    assert paper["difference_l2_rel_at_s"]["1"] < 1e-2
    soft = ev.compare(_layer(G=5.0), times)
    assert soft["deborah_max"] > 1.0
    assert soft["transient_difference_max_rel_to_steady_speed"] > 0.1
    assert soft["steady_difference_max_rel"] < 1e-9
    with pytest.raises(ParameterError, match="cells"):
        _layer(cells=2)
