"""Hopper scenes: mesh from parameters, error reporting, contract export (granseg.fem.hopper)."""

import json

import numpy as np
import pytest

from granseg.errors import ConvergenceError, ParameterError
from granseg.fem import hopper
from granseg.fem.hopper import surface as hopper_surface
from granseg.fem.hopper_mesh import HopperGeometry, axisym_volume, hopper_mesh
from granseg.io import load_flow
from granseg.progress import Progress


@pytest.mark.parametrize("angle, height, d0", [(55.0, 0.105, 0.025), (15.0, 0.21, 0.02)])
def test_mesh_boundaries_and_dimensions(angle, height, d0):
    g = HopperGeometry(angle, d0, height)
    m = hopper_mesh(g, 0.01)
    assert set(m.boundaries) == {"axis", "outlet", "wall", "surface"}
    nodes = {k: np.unique(m.facets[:, f]) for k, f in m.boundaries.items()}
    # every boundary facet is named exactly once
    named = np.concatenate(list(m.boundaries.values()))
    assert np.array_equal(np.sort(named), np.sort(m.boundary_facets()))
    r, z = m.p
    assert np.allclose(z[nodes["outlet"]], 0.0)
    assert r[nodes["outlet"]].max() == pytest.approx(d0 / 2, rel=1e-12)
    assert np.allclose(r[nodes["axis"]], 0.0)
    assert np.allclose(z[nodes["surface"]], height)
    # the wall rises at the half-angle from the vertical
    wn = nodes["wall"]
    ang = np.degrees(np.arctan2(r[wn] - d0 / 2, z[wn]))[z[wn] > 0]
    assert np.allclose(ang, angle, atol=1e-9)
    # volume of the frustum of revolution
    R1 = d0 / 2 + height * np.tan(np.radians(angle))
    exact = np.pi / 3 * height * ((d0 / 2) ** 2 + d0 / 2 * R1 + R1**2)
    assert axisym_volume(m) == pytest.approx(exact, rel=1e-12)


def test_mesh_size_parameter_refines():
    g = HopperGeometry(15.0, 0.025, 0.21)
    assert hopper_mesh(g, 0.005).nelements > 2.5 * hopper_mesh(g, 0.01).nelements


@pytest.mark.parametrize("kwargs", [dict(half_angle_deg=95.0), dict(outlet_diameter=-0.01),
                                    dict(fill_height=0.0)])
def test_bad_geometry_one_line_error(kwargs):
    base = dict(half_angle_deg=55.0, outlet_diameter=0.025, fill_height=0.105)
    base.update(kwargs)
    with pytest.raises(ParameterError) as err:
        HopperGeometry(**base)
    assert "\n" not in str(err.value)
    assert repr(next(iter(kwargs.values()))) in str(err.value)


def test_nonconvergence_is_an_error():
    """Too few Newton iterations must end in ConvergenceError with the residual history, never
    in a silently returned state."""
    cfg = hopper.scene_config("hopper55", mesh_size=0.03, newton_maxiter=2)
    mesh = hopper_mesh(cfg.geometry, cfg.mesh_size)
    with pytest.raises(ConvergenceError, match="residual history"):
        hopper.solve_stage(cfg, mesh)


def test_jenike_bound_classifies_the_two_hoppers():
    for delta in (25.0, 35.0, 50.0):
        theta_c = hopper.jenike_critical_angle(0.31, delta)
        assert 15.0 < theta_c < 55.0


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    cfg = hopper.scene_config("hopper55", mesh_size=0.012, max_stages=2, grid_dx=0.004,
                              step_height=0.01)
    lines = []
    res = hopper.run_discharge(cfg, progress=Progress(lines.append, every=0.0))
    res.progress_lines = lines
    out = tmp_path_factory.mktemp("hopper55") / "flow" / "fields.nc"
    summ = hopper.write_outputs(res, out, "hopper55")
    return cfg, res, out, summ


def test_discharge_reports_its_stages_as_progress(small_run):
    """The settling and opening solves first (their share of the work, 5 % by default), then a
    line per stage (``every=0``) with the share of the load discharged towards the stop,
    rising, and 100 % at the stage that ends the run."""
    cfg, res, _, _ = small_run
    lines = res.progress_lines
    opening = [ln for ln in lines if "stage " not in ln]
    stages = [ln for ln in lines if "stage " in ln]
    assert opening and all("settling" in ln or "outlet open" in ln for ln in opening)
    assert len(stages) == len(res.times)
    done = [float(ln.split(" % done")[0].split()[-1]) for ln in lines]
    assert done == sorted(done) and max(done[: len(opening)]) <= 5.0
    done = done[len(opening):]
    m0 = res.vessel_mass[0]
    expected = [5 + 95 * (1 - m / m0) / (1 - cfg.stop_mass_fraction) for m in res.vessel_mass]
    assert done[:-1] == pytest.approx(expected[:-1], abs=0.051)
    assert done[-1] == 100.0
    assert "stage 2:" in lines[-1] and "ETA" in lines[-1]


def test_export_passes_contract(small_run):
    cfg, res, path, summ = small_run
    ff = load_flow(path)
    assert ff.geometry == "axisymmetric"
    assert ff.x[0] == pytest.approx(ff.dx / 2)
    assert ff.time.size == len(res.times) == 3
    assert ff.outlet is not None and ff.outlet.any()
    rows, cols = np.nonzero(ff.outlet)
    assert set(rows) == {0}
    assert ff.x[cols].max() + ff.dx / 2 <= cfg.outlet_diameter / 2 + 1e-12
    assert "assumed" in ff.attrs and "outlet" in ff.attrs["assumed"]
    # the exported material volume matches the FEM vessel volume (r-weighted cells)
    vol = np.sum(ff.material_fraction[0] * 2 * np.pi * ff.x[None, :] * ff.dx * ff.dy)
    assert vol == pytest.approx(res.vessel_mass[0] / cfg.density, rel=0.02)
    # material leaves through the outlet cells
    assert np.all(ff.velocity_y[0][ff.outlet] < 0)


def test_outputs_and_mass_balance(small_run):
    cfg, res, path, summ = small_run
    out = path.parent
    on_disk = json.loads((out / "summary.json").read_text())
    for key in ("discharge_rate_kg_s", "flow_mode_index", "mass_balance_error", "elements",
                "wall_time_s"):
        assert key in on_disk
    assert (out / "speed.png").stat().st_size > 0
    assert (out / "native" / "flow.pvd").is_file()
    assert on_disk["discharge_rate_kg_s"] > 0
    assert on_disk["mass_balance_error"] < 0.01
    # the surface descended: the vessel lost mass every stage
    assert np.all(np.diff(res.vessel_mass) < 0)


@pytest.mark.parametrize("scene", ["hopper55", "hopper15"])
def test_flow_mode_emerges(scene):
    """Funnel flow (stagnant wall zone) in the 55° cone, mass flow (the wall material moves) in
    the 15° cone, from the same material and wall friction; coarse meshes suffice."""
    cfg = hopper.scene_config(scene, mesh_size=0.012)
    flow, x, settle = hopper.open_outlet_state(cfg)
    assert settle < 1e-9  # the settled state is at rest
    index = hopper.flow_mode_index(cfg, flow, x)
    if scene == "hopper55":
        assert index < 0.05
    else:
        assert index > 0.2
    # the outlet carries a downward flow that is fastest on the axis
    r, v = hopper.outlet_profile(cfg, flow, x)
    assert np.all(v > 0) and v[0] == v.max()


def test_result_roundtrip(small_run, tmp_path):
    """solve_flow -> .npz -> export_fields gives the same contract fields."""
    cfg, res, path, _ = small_run
    store = hopper.save_result(res, tmp_path / "run.npz")
    back = hopper.load_result(store)
    assert back.config == cfg
    assert np.allclose(back.rates, res.rates)
    out = tmp_path / "again" / "fields.nc"
    hopper.write_outputs(back, out, "hopper55")
    a, b = load_flow(path), load_flow(out)
    assert np.array_equal(a.velocity_y, b.velocity_y)
    assert np.array_equal(a.material_fraction, b.material_fraction)
    mesh_path = hopper.write_mesh(cfg, tmp_path / "mesh.vtu")
    info = json.loads(mesh_path.with_suffix(".json").read_text())
    assert set(info["boundaries"]) == {"axis", "outlet", "wall", "surface"}


def _crater(g, depth, slope_deg=30.0, n=20):
    """A conical crater surface z = -depth + r tan(slope) from the axis to the wall (depth > 0
    puts the axis point below the outlet plane), and its exact crossings."""
    a = np.tan(np.radians(slope_deg))
    t = 1.0 / np.tan(np.radians(g.half_angle_deg))
    rw = (depth - g.outlet_radius * t) / (a - t)
    r = np.linspace(0.0, rw, n)
    z = -depth + a * r
    z[-1] = float(g.wall_height(rw))
    return np.column_stack([r, z]), depth / a, rw


def test_mesh_cut_at_the_outlet_plane_tags_and_volume():
    """A surface crossing z = 0 inside the orifice: the region starts at r_c on the outlet plane,
    has no axis, the outlet is r_c..R0, and the volume is Pappus' exact value of the triangle."""
    from granseg.fem.hopper_mesh import cut_at_outlet, surface_is_cut

    g = HopperGeometry(55.0, 0.025, 0.105)
    surf, rc, rw = _crater(g, 0.002)
    cut, removed = cut_at_outlet(g, surf)
    assert surface_is_cut(cut) and not surface_is_cut(surf)
    assert cut[0, 0] == pytest.approx(rc, rel=1e-12) and cut[0, 1] == 0.0
    assert removed == 0.0  # the discarded part lies entirely below z = 0
    m = hopper_mesh(g, 0.005, surface=cut)
    assert m.boundaries["axis"].size == 0
    named = np.concatenate(list(m.boundaries.values()))
    assert np.array_equal(np.sort(named), np.sort(m.boundary_facets()))

    def length(name):
        e = m.p[:, m.facets[:, m.boundaries[name]]]
        return float(np.sum(np.hypot(*(e[:, 1] - e[:, 0]))))

    zw = float(g.wall_height(rw))
    assert length("outlet") == pytest.approx(g.outlet_radius - rc, rel=1e-12)
    assert length("surface") == pytest.approx(np.hypot(rw - rc, zw), rel=1e-9)
    assert length("wall") == pytest.approx(np.hypot(rw - g.outlet_radius, zw), rel=1e-9)
    on = np.unique(m.facets[:, m.boundaries["outlet"]])
    assert np.all(m.p[1, on] == 0.0) and m.p[0, on].min() == pytest.approx(rc, rel=1e-12)
    # triangle (rc, 0), (R0, 0), (rw, zw) revolved about the axis: 2 pi r_centroid A
    r3 = np.array([rc, g.outlet_radius, rw])
    area = 0.5 * (g.outlet_radius - rc) * zw
    assert axisym_volume(m) == pytest.approx(2 * np.pi * r3.mean() * area, rel=1e-12)


def test_cut_removes_a_bump_inside_the_crossing_and_rejects_an_edge_crossing():
    from granseg.fem.hopper_mesh import cut_at_outlet

    g = HopperGeometry(15.0, 0.025, 0.21)
    r = np.array([0.0, 0.002, 0.004, 0.006, 0.05])
    z = np.array([0.001, 0.001, -0.001, 0.002, float(g.wall_height(0.05))])
    cut, removed = cut_at_outlet(g, np.column_stack([r, z]))
    assert cut[0, 0] == pytest.approx(0.004 + 0.002 / 3)
    # the bump above z = 0 inside the crossing: trapezoid rule in r max(z, 0) over the nodes
    # r = 0, 2, 4 mm (z+ = 1, 1, 0 mm) and the crossing (z = 0)
    expected = 2 * np.pi * (0.5 * (0 + 0.002 * 0.001) * 0.002 + 0.5 * (0.002 * 0.001) * 0.002)
    assert removed == pytest.approx(expected, rel=1e-12)
    z_edge = np.array([-0.001, -0.001, -0.001, -0.001, float(g.wall_height(0.05))])
    r_edge = np.array([0.0, 0.005, 0.010, 0.0126, 0.05])
    with pytest.raises(ParameterError, match="orifice"):
        cut_at_outlet(g, np.column_stack([r_edge, z_edge]))


def test_surface_in_a_cylinder_slides_down_the_vertical_wall():
    """A flat surface above the cone-cylinder junction, lowered uniformly by 10 mm, still ends
    on the cylinder wall (r = R0 + z_c tan theta) 10 mm lower; once below the junction it ends
    on the cone (the contact point of a purely conical vessel)."""
    cfg = hopper.HopperConfig(half_angle_deg=30.0, outlet_diameter=0.02, cylinder_height=0.06,
                              fill_height=0.15, surface_points=9)
    g = cfg.geometry
    rc = 0.01 + 0.06 * np.tan(np.radians(30.0))
    surf = np.column_stack([np.linspace(0.0, rc, 9), np.full(9, 0.15)])
    vel = np.vstack([np.zeros(9), np.full(9, -0.01)])  # (u_r, u_z) at the surface points
    new = hopper_surface._advance_surface(cfg, surf, vel, 1.0)
    assert new[-1, 0] == pytest.approx(rc) and new[-1, 1] == pytest.approx(0.14)
    assert np.allclose(new[:, 1], 0.14)
    low = np.column_stack([np.linspace(0.0, rc, 9), np.full(9, 0.065)])
    new = hopper_surface._advance_surface(cfg, low, vel, 1.0)
    assert new[-1, 1] == pytest.approx(0.055)
    assert new[-1, 0] == pytest.approx(float(g.wall_radius(0.055)))
