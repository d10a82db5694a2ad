"""ADS on transient axisymmetric fields of an emptying vessel with a descending free surface.

The synthetic field mimics an FEM hopper export: the sampled velocity is non-zero in the thin
free-surface cells (large throughflow next to a small fill), which is what drove ``q / m`` out of
bounds before the conservative redistribution (:func:`granseg.ads.cut_cell.redistribute`).
"""

import numpy as np
import pytest

import granseg.ads as ads
from granseg import io
from granseg.ads.cut_cell import redistribute

NR, NZ, H = 8, 16, 1e-3


def funnel_vessel(v0=2e-3, t_last=4.0, dt_sample=0.33, boost=5.0, geometry="axisymmetric",
                  cone=False):
    """Cylinder of NR x NZ cells (1 mm), radius 8 mm, emptying through the central outlet
    (``cone``: only the cells inside a cone of radius 3 mm at the outlet and 8 mm at the top
    hold material, as in a hopper's grid).

    Velocity: down, faster towards the top (factor ``1 + boost z/Z``), plus a radial draw towards
    the axis (so ``dv_r/dz`` shears the load), in every cell including the empty ones above the
    surface; the free surface falls at ``v0``. Samples every 0.33 s leave part-filled surface
    cells at the sample times (the ADS before the redistribution fix stopped with "non-finite
    concentration" on this field)."""
    r = (np.arange(NR) + 0.5) * H
    z = (np.arange(NZ) + 0.5) * H
    ts = np.arange(0.0, t_last + 1e-9, dt_sample)
    surface = NZ * H - v0 * ts
    phi = np.clip((surface[:, None, None] - (z[None, :, None] - H / 2)) / H, 0, 1)
    phi = phi * np.ones((1, 1, NR))
    R, Z = np.meshgrid(r, z)
    if cone:
        phi = phi * (R < (3 + 5 * Z / (NZ * H)) * H)
    vz = -v0 * (1.5 - R / (NR * H)) * (1 + boost * Z / (NZ * H)) * np.ones((ts.size, 1, 1))
    vr = -0.5 * v0 * boost * (R / (NR * H)) * (1 - Z / (NZ * H)) * np.ones((ts.size, 1, 1))
    outlet = np.zeros((NZ, NR))
    outlet[0, : NR // 2] = 1
    return io.flow_dataset(r, z, vr, vz, phi, time=ts, outlet=outlet, geometry=geometry)


@pytest.mark.parametrize("geometry", ["axisymmetric", "planar"])
def test_emptying_vessel_with_surface_throughflow_conserves_and_stays_bounded(geometry):
    ds = ads.solve(funnel_vessel(geometry=geometry), diffusivity=1e-8, percolation_length=1e-3,
                   initial_fines=0.2, t_end=4.0, output_every=0.25)
    # species in vessel + discharged = initial, to round-off
    assert abs(ds.attrs["fines_relative_change"]) < 1e-12
    assert abs(ds.attrs["large_relative_change"]) < 1e-12
    c = ds["concentration_small"].values
    assert np.nanmin(c) >= -1e-12 and np.nanmax(c) <= 1 + 1e-12
    m = ds["discharged_mass_fraction"].values
    assert np.all(np.diff(m) >= -1e-15) and m[-1] == pytest.approx(2e-3 * 4 / (NZ * H), rel=0.02)
    f = ds["discharged_fines_fraction"].values[1:]
    assert np.all((f >= 0) & (f <= 1))
    # percolation towards the outlet: the first samples are richer in fines than the load
    assert f[0] > 0.2


def test_redistribute_restores_bounds_and_keeps_totals():
    rng = np.random.default_rng(3)
    V = np.ones((6, 5))
    m = rng.uniform(0.6, 1.0, V.shape)
    m[0, :] = 1e-9  # thin surface row
    q = m * rng.uniform(0, 1, V.shape)
    q[0, 1], q[0, 3], q[2, 2] = 5e-3, -2e-3, m[2, 2] * 1.01  # out of bounds
    active = np.ones(V.shape, bool)
    total = q.sum()
    moved = redistribute(q, m, active, 1e-12 * V, V)
    assert moved > 0 and q.sum() == pytest.approx(total, rel=1e-14)
    assert np.all(q >= -1e-15) and np.all(q <= m * (1 + 1e-14))


@pytest.mark.parametrize("seed", range(4))
def test_compiled_merge_pools_in_the_numpy_forms_order(seed):
    """The compiled thin-cell merging (HostCache) gives the bits of the NumPy form
    (np.bincount over the members in C order) on random fills where several thin cells share
    a host, hosts come before, between and after their thin cells in C order, and thin cells
    of different groups interleave: the group sums and the moved volume depend on that order."""
    from granseg.ads.cut_cell import HostCache, merge_thin

    rng = np.random.default_rng(seed)
    for _ in range(30):
        shape = tuple(int(n) for n in rng.integers(3, 12, 2))
        V = rng.uniform(0.5, 2.0, shape)
        fill = np.select([rng.random(shape) < p for p in (0.3, 0.15)],
                         [rng.uniform(1e-6, 0.1, shape), rng.uniform(0.5, 1.0, shape)],
                         rng.uniform(0.1, 0.5, shape))
        m = fill * V
        q = m * rng.uniform(0.0, 1.0, shape)
        active = rng.random(shape) < 0.9
        mfloor = 1e-12 * V
        a, b = q.copy(), q.copy()
        ra = merge_thin(a, m, active, mfloor, V)
        rb = merge_thin(b, m, active, mfloor, V, hosts=HostCache())
        assert a.tobytes() == b.tobytes() and ra == rb


def test_single_snapshot_with_outlet_reports_no_discharge_instead_of_zero():
    flow = funnel_vessel().isel(time=[0])
    ds = ads.solve(flow, diffusivity=1e-8, percolation_length=1e-3, initial_fines=0.2,
                   t_end=0.5)
    assert np.isnan(ds["discharged_mass_fraction"].values).all()
    assert "transient" in ds.attrs["discharge"]


def _march_both(flow, D, S, c0, scheme, t_end):
    """The compiled step and its NumPy form (``step_reference``) over the same steps."""
    from granseg.ads.problem import build_problem, crop, material_box
    from granseg.ads.solver import SAFETY, as_flow
    from granseg.ads.stepping import march

    f = as_flow(flow)
    sl = material_box(f, 0.5)
    box = crop(f, sl)
    Dc = D if np.ndim(D) == 0 else np.ascontiguousarray(D[(slice(None),) + sl])
    problem, _ = build_problem(box, D=Dc, S=S, shear="dvx_dy", threshold=0.5)
    halts = problem.times[(problem.times > 0) & (problem.times < t_end)]
    out = []
    for form in ("step_reference", "step"):
        st = ads.SCHEMES[scheme].prepare(problem)
        st.step = getattr(st, form)
        c = np.where(problem.active & (box.material_fraction[0] >= 0.5), c0, 0.0)
        rates = [r for _, _, r in march(st, c, t0=0.0, t_end=t_end,
                                        dt=SAFETY * st.dt_limit, stops=halts)]
        out.append((st, c, np.array(rates)))
    return out


@pytest.mark.parametrize("geometry", ["axisymmetric", "planar"])
@pytest.mark.parametrize("scheme", ["muscl-vanleer", "upwind"])
@pytest.mark.parametrize("field", [False, True])
@pytest.mark.parametrize("cone", [False, True])
def test_compiled_moving_material_step_is_its_numpy_form_to_the_last_bit(geometry, scheme,
                                                                         field, cone):
    """The compiled step (face data, exchange conductances, thin-cell merging, bounds check
    and concentration update in numba, hosts reused; in a cone only the row spans of the cells
    that can change) against ``step_reference``, the NumPy form it replaced, over whole rows:
    the same states, discharged volumes, diagnostics and rates, bit for bit, through the
    merging and redistribution of an emptying vessel's surface cells."""
    flow = funnel_vessel(geometry=geometry, cone=cone)
    D = 1e-8
    if field:  # a time-varying D field: conductances interpolated at each step's midpoint
        nt = flow.sizes["time"]
        D = 1e-8 * (1 + np.linspace(0, 1, nt)[:, None, None]
                    * np.linspace(0, 2, NR)[None, None, :] * np.ones((1, NZ, 1)))
    (a, ca, ra), (b, cb, rb) = _march_both(flow, D, 1e-3, 0.2, scheme, 4.0)
    assert a.merged > 0 and a.redistributed > 0
    lo, hi = b.lo, b.hi
    assert (np.sum(hi - lo) < 0.8 * b.m.size) if cone else np.sum(hi - lo) == b.m.size
    for x, y in ((a.q, b.q), (a.m, b.m), (ca, cb), (ra, rb), (a.work[0], b.work[0])):
        assert np.array_equal(x, y, equal_nan=True)
    assert a.q.tobytes() == b.q.tobytes() and a.m.tobytes() == b.m.tobytes()  # signed zeros
    assert (a.discharged_m, a.discharged_q, a.merged, a.redistributed) == (
        b.discharged_m, b.discharged_q, b.merged, b.redistributed)


@pytest.mark.parametrize("direction", ["gravity", "shear_normal"])
def test_shared_projection_gives_the_same_run_and_refuses_another_flow(tmp_path, direction):
    """A run reading the flow's projected fluxes (ads.project_flow, or its file from
    ads.write_projection) is the run that projects them itself, to the last bit: fields,
    discharged fractions and the projection diagnostics; fluxes projected from another flow
    (another balance of the same vessel) or at another material threshold are refused."""
    from granseg.errors import ContractError

    flow = funnel_vessel(cone=True)
    kw = dict(diffusivity=1e-8, percolation_length=1e-3, initial_fines=0.2, t_end=2.0,
              output_every=0.5, direction=direction)
    path = ads.write_projection(flow, tmp_path / "projection.npz")
    runs = [ads.solve(flow, projection=p, **kw) for p in (None, path, ads.project_flow(flow))]
    for other in runs[1:]:
        for v in ("concentration_small", "discharged_mass_fraction", "discharged_fines_fraction"):
            assert runs[0][v].values.tobytes() == other[v].values.tobytes()
        for k, a in runs[0].attrs.items():
            if "projection" in k or k in ("material_components", "material_volume_imbalance_rel"):
                assert other.attrs[k] == a, k
    with pytest.raises(ContractError, match="another flow field"):
        ads.solve(funnel_vessel(cone=True, geometry="planar"), projection=path, **kw)
    with pytest.raises(ContractError, match="another flow field"):
        ads.solve(flow, projection=path, material_threshold=0.4, **kw)
