"""Tests of the shared FEM core: rheology, wall friction law, export to the contract grid."""

import numpy as np
import pytest
from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, Functional, MeshTri, asm

from granseg import io as gio
from granseg.errors import ParameterError
from granseg.fem import export, rheology


def test_friction_matching():
    assert rheology.friction_coefficient(30.0) == pytest.approx(0.5)
    assert rheology.friction_coefficient(45.0, "tan") == pytest.approx(1.0)
    with pytest.raises(ParameterError, match="friction angle"):
        rheology.friction_coefficient(95.0)
    with pytest.raises(ParameterError, match="matching"):
        rheology.friction_coefficient(20.0, "bogus")


@pytest.mark.parametrize("model", [
    rheology.DruckerPrager(regularisation=0.05, viscosity_min=0.0, cohesion=10.0),
    rheology.MuI(regularisation=0.05, viscosity_min=0.0),
])
def test_viscosity_derivatives_match_finite_differences(model):
    """The Newton derivatives of eta agree with central differences."""
    rng = np.random.default_rng(1)
    g2 = rng.uniform(1e-3, 400.0, 50)
    p = rng.uniform(5.0, 2000.0, 50)
    eta, dg, dp = model.viscosity(g2, p)
    h = 1e-6
    fg = (model.viscosity(g2 * (1 + h), p)[0] - model.viscosity(g2 * (1 - h), p)[0]) / (2 * h * g2)
    fp = (model.viscosity(g2, p * (1 + h))[0] - model.viscosity(g2, p * (1 - h))[0]) / (2 * h * p)
    np.testing.assert_allclose(dg, fg, rtol=1e-5)
    np.testing.assert_allclose(dp, fp, rtol=1e-5)


def test_drucker_prager_yield_stress():
    """Far above lambda the shear stress eta*gamma_dot tends to mu p + c cos(phi)."""
    m = rheology.DruckerPrager(friction_angle=30.0, cohesion=100.0, regularisation=1e-3,
                               viscosity_min=0.0)
    gd = 10.0
    eta, _, _ = m.viscosity(gd**2, 1000.0)
    assert eta * gd == pytest.approx(0.5 * 1000.0 + 100.0 * np.cos(np.radians(30.0)), rel=1e-6)
    # tension carries no friction
    eta_t, _, dp = m.viscosity(gd**2, -5.0)
    assert eta_t * gd == pytest.approx(100.0 * np.cos(np.radians(30.0)), rel=1e-6)
    assert dp == 0.0


def test_mu_i_limits():
    """mu(I) -> mu_s at small I and -> mu_s + delta_mu at large I."""
    m = rheology.MuI(regularisation=1e-6, viscosity_min=0.0, particle_diameter=1e-3)
    p = 1000.0
    lo = m.viscosity(1e-8, p)[0] * 1e-4 / p
    hi = m.viscosity(1e12, p)[0] * 1e6 / p
    assert lo == pytest.approx(m.mu, rel=1e-3)
    assert hi == pytest.approx(m.mu + m.delta_mu, rel=1e-3)
    with pytest.raises(ParameterError, match="rheology"):
        rheology.make_rheology("bingham")


def test_coulomb_wall_law():
    t, ds, dpn = rheology.coulomb_wall(np.array([1.0, -1.0, 0.0]), np.array([100.0, 100.0, -1.0]),
                                       0.3, 1e-6)
    np.testing.assert_allclose(t, [30.0, -30.0, 0.0], rtol=1e-9)
    assert dpn[0] == pytest.approx(0.3) and dpn[2] == 0.0


def _mesh(n=8):
    return MeshTri.init_sqsymmetric().refined(n // 2).scaled((0.2, 0.1)).translated((-0.1, -0.05))


def test_export_reproduces_linear_field_exactly(tmp_path):
    """A linear velocity field on P2 is transferred exactly; full cells have fraction 1."""
    m = _mesh(4)
    b = Basis(m, ElementVector(ElementTriP2()))
    u = b.project(lambda x: np.array([1.0 + 2.0 * x[0] - 3.0 * x[1], 0.5 * x[0] + 4.0 * x[1]]))
    snap = export.snapshot_from_p2(b, u)
    x, y = export.contract_grid(-0.1, 0.1, -0.05, 0.05, 0.01)
    g = export.interpolate_to_grid(snap, x, y)
    X, Y = np.meshgrid(x, y)
    np.testing.assert_allclose(g["velocity_x"], 1 + 2 * X - 3 * Y, atol=1e-12)
    np.testing.assert_allclose(g["velocity_y"], 0.5 * X + 4 * Y, atol=1e-12)
    np.testing.assert_allclose(g["material_fraction"], 1.0)
    path = export.export_flow(tmp_path / "f.nc", snap, x, y, scene="test")
    flow = gio.load_flow(path)
    np.testing.assert_allclose(flow.velocity_x[0], g["velocity_x"], atol=1e-12)
    assert flow.geometry == "planar" and flow.attrs["scene"] == "test"


def test_export_material_fraction_of_disk_and_time_series(tmp_path):
    """Covered area of a disk mesh is recovered; a two-snapshot series loads with time."""
    m = MeshTri.init_circle(4).scaled(0.05)
    b = Basis(m, ElementVector(ElementTriP2()))
    u = b.project(lambda x: np.array([-x[1], x[0]]))
    snap = export.snapshot_from_p2(b, u)
    x, y = export.contract_grid(-0.06, 0.06, -0.06, 0.06, 0.002)
    g = export.interpolate_to_grid(snap, x, y, n_sub=6)
    area = g["material_fraction"].sum() * 0.002**2
    mesh_area = asm(Functional(lambda w: 1.0 + 0 * w.x[0]), Basis(m, ElementTriP1()))
    assert area == pytest.approx(mesh_area, rel=5e-3)
    # velocities zero where there is no material
    assert np.all(g["velocity_x"][g["material_fraction"] == 0] == 0)
    s2 = export.Snapshot(snap.points, snap.triangles, 2 * snap.velocity)
    path = export.export_flow(tmp_path / "t.nc", [snap, s2], x, y, times=[0.0, 1.0])
    flow = gio.load_flow(path)
    assert flow.time.size == 2
    np.testing.assert_allclose(flow.velocity_x[1], 2 * flow.velocity_x[0], atol=1e-12)
    export.write_native_series(tmp_path / "n.pvd", [snap, s2], [0.0, 1.0])
    assert (tmp_path / "n_00001.vtu").is_file()


def test_export_axisymmetric_grid_and_errors():
    x, y = export.contract_grid(0.0, 0.05, 0.0, 0.1, 0.01, geometry="axisymmetric")
    assert x[0] == pytest.approx(0.005)
    with pytest.raises(ParameterError, match="spacing"):
        export.contract_grid(0, 1, 0, 1, 0.0)
    with pytest.raises(ParameterError, match="velocity"):
        export.Snapshot(np.zeros((3, 2)), [[0, 1, 2]], np.zeros((2, 2)))


def test_smooth_positive_part():
    """The smoothed positive part is >= max(p, 0), tends to it away from 0, derivative checked."""
    p = np.linspace(-50.0, 50.0, 101)
    v, d = rheology.positive_part(p, 0.0, 5.0)
    assert np.all(v >= np.maximum(p, 0.0))
    assert v[-1] == pytest.approx(50.0, rel=1e-2) and v[0] < 0.2
    h = 1e-6
    fd = (rheology.positive_part(p + h, 0.0, 5.0)[0] - rheology.positive_part(p - h, 0.0, 5.0)[0])
    np.testing.assert_allclose(d, fd / (2 * h), rtol=1e-6)
