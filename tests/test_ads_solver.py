"""ADS solver API: parameters, time steps, outputs, attributes, seeding and projection."""

import numpy as np
import pytest

import granseg.ads as ads
import granseg.ads.solver as _ads_solver
from granseg import io, metadata
from granseg.ads.stepping import march
from granseg.errors import ParameterError, StabilityError
from granseg.flows import analytic

D, S = 16.1e-6, 0.29e-3


@pytest.fixture(scope="module")
def drum():
    return analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=32, ny=32)


def _solve(flow, **kw):
    args = {"diffusivity": D, "percolation_length": S, "initial_fines": 0.5, "t_end": 0.2}
    args.update(kw)
    return ads.solve(flow, **args)


def test_registry_names_and_docstrings_cite_sources():
    assert ads.DEFAULT_SCHEME in ads.SCHEMES and "liu-lax-wendroff" in ads.SCHEMES
    for scheme in ads.SCHEMES.values():
        doc = type(scheme).__doc__
        assert any(k in doc for k in ("Liu, Gonzalez", "Shu & Osher", "van Leer"))


def test_output_dataset_contract_and_attributes(drum):
    ds = _solve(drum, output_every=0.1)
    c = ds["concentration_small"]
    assert c.dims == ("time", "y", "x") and c.dtype == np.float64
    np.testing.assert_allclose(ds.time.values, [0.0, 0.1, 0.2])
    material = drum.material_fraction.values >= 0.5
    assert np.all(np.isnan(c.values[:, ~material])) and np.all(np.isfinite(c.values[:, material]))
    a = ds.attrs
    for key in ("diffusivity_m2_per_s", "percolation_length_m", "initial_fines", "scheme",
                "grid", "dt_s", "t_end_s", "shear_definition", "material_threshold",
                "flow_divergence_before_projection_rel_l1", "steady_time_s", "flow_sha256",
                "git_revision", "package_version", "wall_time_s", "Conventions", "source"):
        assert key in a, key
    assert a["diffusivity_m2_per_s"] == D and a["grid"] == "32x32"
    # the lens field is not divergence-free; after projection it is, to round-off
    assert a["flow_divergence_before_projection_rel_l1"] > 1e-3
    assert a["flow_divergence_after_projection_rel_l1"] < 1e-13
    assert abs(a["fines_relative_change"]) < 1e-13


def test_fixed_dt_beyond_limit_is_refused_with_the_limit(drum):
    limit = _solve(drum).attrs["dt_limit_s"]
    with pytest.raises(StabilityError, match=f"limit {limit:.6g} s"):
        _solve(drum, dt=2 * limit)
    with pytest.raises(StabilityError, match="limit"):
        _solve(drum, dt=10.0, scheme="liu-lax-wendroff")
    ds = _solve(drum, dt=0.5 * limit)
    assert ds.attrs["dt_s"] == 0.5 * limit and ds.attrs["dt_fixed_by_user"] == 1


@pytest.mark.parametrize("kw, word", [
    ({"diffusivity": -1.0}, "diffusivity"),
    ({"percolation_length": float("nan")}, "percolation_length"),
    ({"initial_fines": 1.5}, "initial_fines"),
    ({"initial_fines": -0.1}, "initial_fines"),
    ({"t_end": 0.0}, "t_end"),
    ({"scheme": "nope"}, "unknown scheme 'nope'"),
    ({"shear": "xy"}, "shear"),
    ({"output_times": [0.1, 5.0]}, "output_times"),
    ({"initial_fines": np.zeros((3, 3))}, "shape"),
    ({"material_threshold": 0.0}, "material_threshold"),
])
def test_bad_parameters_raise_one_line_errors(drum, kw, word):
    with pytest.raises(ParameterError, match=word) as err:
        _solve(drum, **kw)
    assert "\n" not in str(err.value)


def test_initial_array_checked_inside_material_only(drum):
    c = np.full((32, 32), np.nan)
    material = drum.material_fraction.values >= 0.5
    c[material] = 0.25
    ds = _solve(drum, initial_fines=c, t_end=0.05)
    assert np.nanmax(np.abs(ds["concentration_small"].values[0] - 0.25)) == 0
    c[np.nonzero(material)[0][0], np.nonzero(material)[1][0]] = 2.0
    with pytest.raises(ParameterError, match="value 2.0"):
        _solve(drum, initial_fines=c)


def test_seed_from_concentration_file_and_run_records_flow_checksum(drum, tmp_path):
    flow_path = io.write_netcdf(drum, tmp_path / "flow.nc")
    out = ads.run(flow_path, tmp_path / "c1.nc", diffusivity=D, percolation_length=S,
                  initial_fines=0.5, t_end=0.1)
    with io.open_dataset(out) as ds:
        assert ds.attrs["flow_sha256"] == metadata.sha256(flow_path)
        assert ds.attrs["flow_file"] == str(flow_path)
        last = ds["concentration_small"].values[-1]
    ds2 = _solve(flow_path, initial_fines=out, t_end=0.05)
    np.testing.assert_array_equal(ds2["concentration_small"].values[0], last)
    assert list(tmp_path.iterdir()) and not any(p.name.endswith(".tmp") for p in tmp_path.iterdir())


def test_steady_tol_stops_early_and_records_time():
    flow = analytic.sheared_layer(height=0.01, length=0.005, shear_rate=10.0, nx=2, ny=10)
    ds = ads.solve(flow, diffusivity=1e-5, percolation_length=0.5e-3, initial_fines=0.3,
                   t_end=100.0, output_every=10.0, steady_tol=1e-6)
    ts = ds.attrs["steady_time_s"]
    assert isinstance(ts, float) and ts < 100.0
    assert ds.time.values[-1] == pytest.approx(ts) and ds.attrs["t_reached_s"] == pytest.approx(ts)


def test_shear_definitions_agree_in_simple_shear_and_differ_in_rotation():
    """sqrt(2 D:D) = |dv_x/dy| for v_x = gamma y; solid-body rotation has zero strain rate but
    |dv_x/dy| = omega, so only "dvx_dy" segregates a uniform mixture there."""
    flow = analytic.sheared_layer(height=0.01, length=0.005, shear_rate=10.0, nx=2, ny=10)
    a, b = (ads.solve(flow, diffusivity=1e-5, percolation_length=0.5e-3, initial_fines=0.3,
                      t_end=0.5, shear=s)["concentration_small"].values for s in
            ("dvx_dy", "magnitude"))
    np.testing.assert_allclose(a, b, atol=1e-14)
    rot = analytic.solid_body_rotation(radius=0.05, omega=1.0, nx=24, ny=24)
    a, b = (ads.solve(rot, diffusivity=0.0, percolation_length=1e-3, initial_fines=0.5,
                      t_end=0.5, shear=s)["concentration_small"].values[-1] for s in
            ("dvx_dy", "magnitude"))
    assert np.nanmax(np.abs(b - 0.5)) < 1e-12 < np.nanmax(np.abs(a - 0.5))


def test_progress_callable_and_stderr(drum, capsys):
    seen = []
    _solve(drum, progress=seen.append)
    assert seen and {"t", "t_end", "steps", "eta_s"} <= set(seen[-1])
    assert seen[-1]["t"] == pytest.approx(0.2)
    _solve(drum, progress=True)
    assert "steps" in capsys.readouterr().err
    _solve(drum, progress=False)
    assert capsys.readouterr().err == ""


def test_march_stops_on_non_finite_state():
    class Blowup:
        def step(self, c, t, dt):
            c[...] = np.nan
            return float("nan")

    with pytest.raises(StabilityError, match="non-finite"):
        for _ in march(Blowup(), np.zeros(3), t0=0.0, t_end=1.0, dt=0.1, stops=[1.0]):
            pass


def test_march_lands_on_stop_times():
    class Counter:
        def step(self, c, t, dt):
            c += dt
            return 0.0

    c = np.zeros(1)
    ts = [t for t, _, _ in march(Counter(), c, t0=0.0, t_end=1.0, dt=0.3, stops=[0.5, 1.0])]
    assert 0.5 in ts and ts[-1] == 1.0 and c[0] == pytest.approx(1.0)


@pytest.mark.parametrize("scheme, case, stops, rate_stop", [
    ("muscl-vanleer", "drum", [0.2843, 0.8, 0.8004], None),
    ("upwind", "drum", [0.52], None),
    ("muscl-vanleer-rk2", "periodic", [], None),
    ("muscl-vanleer", "drum", [0.8], "third"),
])
def test_march_in_runs_of_steps_is_march_step_by_step(scheme, case, stops, rate_stop):
    """A stepper with ``multistep`` marches runs of whole steps in one kernel call
    (FVStepper.steps): the same states bit for bit, the same yielded (t, steps, rate) at the
    ends of the runs and at every stop, and the same step at which a rate threshold stops it
    (here the rate of the third step); ``stops`` are fractions of the run's time, and a stop
    5e-10 dt after the 13th step makes march shorten that step to land on it."""
    from granseg.ads.finite_volume import FVStepper

    problem = _fused_case(case)
    runs, one = FVStepper(ads.SCHEMES[scheme], problem), FVStepper(ads.SCHEMES[scheme], problem)
    one.multistep = False  # step by step
    assert runs.multistep
    rng = np.random.default_rng(5)
    a = np.where(problem.active, rng.uniform(0.05, 0.95, problem.active.shape), 0.0)
    b = a.copy()
    dt = 0.37 * one.dt_limit
    t_end = 41.5 * dt
    stops = sorted([f * t_end for f in stops] + [13.0 * dt + 5e-10 * dt])
    if rate_stop == "third":
        probe = FVStepper(ads.SCHEMES[scheme], problem)
        cp = a.copy()
        rate_stop = [probe.step(cp, k * dt, dt) for k in range(3)][-1] * (1 + 1e-12)
    kw = dict(t0=0.0, t_end=t_end, dt=dt, stops=stops, rate_stop=rate_stop)
    seen, each = [], []
    for t, n, r in march(one, b, **kw):
        each.append((t, n, r))
        if rate_stop is not None and r <= rate_stop:
            break
    for t, n, r in march(runs, a, **kw):
        seen.append((t, n, r))
        if rate_stop is not None and r <= rate_stop:
            break
    assert np.array_equal(a, b)
    assert len(seen) < len(each) / 4 if rate_stop is None else len(seen) == 1
    assert set(seen) <= set(each) and seen[-1] == each[-1]
    for s in stops:  # every stop is yielded, as step by step
        assert (s in [t for t, *_ in seen]) == (s in [t for t, *_ in each])
    if rate_stop is not None:
        assert seen[-1][1] == 3


def test_paper_scheme_refuses_axisymmetric():
    flow = analytic.sheared_layer(height=0.01, length=0.01, shear_rate=1.0, nx=4, ny=4,
                                  geometry="axisymmetric", periodic_x=False)
    with pytest.raises(ParameterError, match="planar"):
        ads.solve(flow, diffusivity=1e-6, percolation_length=1e-3, initial_fines=0.5, t_end=0.1,
                  scheme="liu-lax-wendroff")


def test_implicit_steady_solver_finds_the_explicit_steady_state(drum):
    """Pseudo-transient continuation converges to the steady state of the same discrete scheme
    the explicit march reaches, conserving each species (exact logistic case and lens drum)."""
    from granseg.ads import verification as v

    p = v.LAYER
    flow = analytic.sheared_layer(height=p["h"], length=p["h"] / 24, shear_rate=p["gamma"],
                                  nx=2, ny=24)
    kw = {"diffusivity": p["D"], "percolation_length": p["S"], "initial_fines": p["c0"],
          "t_end": 60.0, "steady_tol": 1e-10}
    a = ads.solve(flow, **kw)
    b = ads.solve(flow, steady_solver="implicit", **kw)
    np.testing.assert_allclose(b["concentration_small"].values[-1],
                               a["concentration_small"].values[-1], atol=1e-9)
    assert abs(b.attrs["fines_relative_change"]) < 1e-12 and b.attrs["steady_iterations"] > 0
    kw = {"initial_fines": 0.5, "t_end": 400.0, "steady_tol": 1e-5}
    a, b = _solve(drum, **kw), _solve(drum, steady_solver="implicit", **kw)
    assert isinstance(a.attrs["steady_time_s"], float)
    diff = np.nanmax(np.abs(a["concentration_small"].values[-1]
                            - b["concentration_small"].values[-1]))
    assert diff < 1e-4
    c = b["concentration_small"].values[-1]
    assert np.nanmin(c) >= 0 and np.nanmax(c) <= 1 and np.nanmax(c) - np.nanmin(c) > 0.1
    assert abs(b.attrs["fines_relative_change"]) < 1e-12
    assert b.time.values[-1] == 400.0 and b.attrs["steady_solver"] == "implicit"


def test_implicit_steady_solver_reports_its_residual_way(drum):
    """The implicit solve's progress lines carry a fraction that rises with the residual's
    reduction on a log scale and ends at 1 (its iteration count is not known in advance)."""
    import re

    from granseg.progress import LINE, Progress

    lines = []
    _solve(drum, steady_solver="implicit", initial_fines=0.5, t_end=400.0, steady_tol=1e-5,
           progress=Progress(lines.append, every=0.0))
    steady = [m for m in map(LINE.search, lines) if m and "implicit steady" in m.string]
    fr = [float(m.group("pct")) for m in steady]
    rates = [float(re.search(r"max\|dc/dt\| = ([0-9.e+-]+)", m.string).group(1))
             for m in steady]
    assert len(fr) > 3 and fr[0] == 0.0 and fr[-1] == 100.0
    assert all(b >= a for a, b in zip(fr[:-1], fr[1:], strict=True))  # best residual only falls
    assert rates[-1] <= 1e-5 < rates[0]
    # the fraction is the log-reduction share of the best residual so far, advanced by at most
    # STEADY_STEP per iteration (the first iteration's steep drop would otherwise jump ahead)
    cap = 100 * _ads_solver._Progress.STEADY_STEP  # fractions are printed to 1 decimal
    assert max(b - a for a, b in zip(fr[:-1], fr[1:], strict=True)) <= cap + 0.1
    logshare = [100 * np.log(rates[0] / min(rates[: k + 1])) / np.log(rates[0] / 1e-5)
                for k in range(len(fr))]
    assert any(s > cap for s in logshare[:3])  # this case does take the cap
    mid = len(fr) // 2  # past the early cap, the estimate has caught up with the log share
    assert fr[mid] == pytest.approx(logshare[mid], abs=0.06)


def test_implicit_steady_solver_refuses_what_it_cannot_do(drum):
    with pytest.raises(ParameterError, match="needs steady_tol"):
        _solve(drum, steady_solver="implicit")
    with pytest.raises(ParameterError, match="finite-volume"):
        _solve(drum, steady_solver="implicit", steady_tol=1e-3, scheme="liu-lax-wendroff")
    with pytest.raises(ParameterError, match="steady_solver"):
        _solve(drum, steady_solver="newton", steady_tol=1e-3)


def test_implicit_steady_solver_axisymmetric_conserves_and_agrees():
    """Axisymmetric sheared cylinder: implicit and explicit steady states agree and the totals of
    both species are unchanged to round-off (r-weighted volumes make the linear solve the
    least well conditioned of the tested cases)."""
    flow = analytic.sheared_layer(height=0.01, length=0.01, shear_rate=10.0, nx=12, ny=12,
                                  geometry="axisymmetric", periodic_x=False)
    kw = {"diffusivity": 1e-6, "percolation_length": 0.5e-3, "initial_fines": 0.4,
          "t_end": 500.0, "steady_tol": 1e-6}
    a, b = ads.solve(flow, **kw), ads.solve(flow, steady_solver="implicit", **kw)
    assert np.nanmax(np.abs(a["concentration_small"].values[-1]
                            - b["concentration_small"].values[-1])) < 1e-5
    assert abs(b.attrs["fines_relative_change"]) < 1e-12
    assert abs(b.attrs["large_relative_change"]) < 1e-12


def _fused_case(case):
    """A problem for the fused-step tests: the lens drum (``drum``; ``d-field``: with a D field;
    ``two-samples``: two flow samples), a sheared layer (``periodic``, ``axisymmetric``); a
    ``-gt`` suffix percolates normal to the streamlines (x-face percolation too)."""
    from dataclasses import replace

    from granseg.ads.problem import build_problem
    from granseg.ads.solver import as_flow

    D_ = D
    direction = "shear_normal" if case.endswith("-gt") else "gravity"
    case = case.removesuffix("-gt")
    if case in ("drum", "d-field", "two-samples"):
        flow = analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=40, ny=40)
    else:
        flow = analytic.sheared_layer(height=0.01, length=0.01, shear_rate=10.0, nx=12, ny=16,
                                      geometry=case if case == "axisymmetric" else "planar",
                                      periodic_x=case == "periodic")
    flow = as_flow(flow)
    if case == "d-field":
        X = np.meshgrid(flow.x, flow.y)[0]
        D_ = np.where(X < 0, D, 5 * D)[None]
    problem, _ = build_problem(flow, D=D_, S=S, shear="dvx_dy", threshold=0.5,
                               direction=direction)
    if case == "two-samples":  # coefficients interpolated in time inside the kernel
        problem = replace(problem, times=np.array([0.0, 1.0]),
                          Fx=np.stack([problem.Fx[0], 0.5 * problem.Fx[0]]),
                          Fy=np.stack([problem.Fy[0], 0.5 * problem.Fy[0]]),
                          gy=np.stack([problem.gy[0], 2.0 * problem.gy[0]]))
    return problem


def _set_ring(st, rows):
    """Give the stepper ``st`` ring buffers of ``rows`` rows (None: keep its own)."""
    if rows is not None:
        st.rings = np.zeros((st.rings.shape[0], rows, st.rings.shape[2]))


def _rhs_per_face(c, act, Fx, Kx, Wx, Fy, Ky, Wy, sink, periodic, order, lim):
    """fv_kernels.fv_rhs as a plain loop over the faces (the form it replaced): each face adds
    its flux to one cell and takes it from the other, x-faces first, in order; faces with
    F = K = W = 0 are skipped; a MUSCL face value uses its cell's limited slope where the cell
    beyond it is material."""
    from granseg.ads import fv_kernels

    limit = fv_kernels._limit.py_func
    ny, nx = c.shape
    dq = -sink * c if sink.shape[0] == ny else np.zeros((ny, nx))
    for i in range(ny):
        for jf in range(0 if periodic else 1, nx):
            F, K = Fx[i, jf], Kx[i, jf]
            Wv = Wx[i, jf] if Wx.shape[0] == ny else 0.0
            if F == 0.0 and K == 0.0 and Wv == 0.0:
                continue
            l, r = (jf - 1) % nx, jf
            cl, cr = c[i, l], c[i, r]
            clf, crf = cl, cr
            if order == 2:
                ll, rr = l - 1, r + 1
                if periodic or ll >= 0:
                    if act[i, ll % nx]:
                        clf = cl + 0.5 * limit(cl - c[i, ll % nx], cr - cl, lim)
                if periodic or rr < nx:
                    if act[i, rr % nx]:
                        crf = cr - 0.5 * limit(c[i, rr % nx] - cr, cr - cl, lim)
            flux = F * (clf if F > 0.0 else crf) - K * (cr - cl)
            if Wv != 0.0:
                flux = flux + (Wv * clf * (1.0 - crf) if Wv > 0.0 else Wv * crf * (1.0 - clf))
            dq[i, l] -= flux
            dq[i, r] += flux
    for i in range(1, ny):
        b = i - 1
        for j in range(nx):
            F, K, W = Fy[i, j], Ky[i, j], Wy[i, j]
            if F == 0.0 and K == 0.0 and W == 0.0:
                continue
            cb, ca = c[b, j], c[i, j]
            cbf, caf = cb, ca
            if order == 2 and b >= 1 and act[b - 1, j]:
                cbf = cb + 0.5 * limit(cb - c[b - 1, j], ca - cb, lim)
            if order == 2 and i + 1 < ny and act[i + 1, j]:
                caf = ca - 0.5 * limit(ca - cb, c[i + 1, j] - ca, lim)
            perc = W * caf * (1.0 - cbf) if W > 0.0 else 0.0
            flux = F * (cbf if F > 0.0 else caf) - K * (ca - cb) - perc
            dq[b, j] -= flux
            dq[i, j] += flux
    return dq


@pytest.mark.parametrize("seed", range(6))
def test_fv_rhs_is_the_per_face_loop_bit_for_bit(seed):
    """fv_kernels.fv_rhs (rows of face values, select instead of branch) gives the bits of the
    per-face loop on random small grids: masks with open faces to non-material cells (as the
    moving-material step has), zero faces, signed zeros, both orders and every limiter,
    periodic rows, x-face percolation and sinks."""
    from granseg.ads import fv_kernels, moving_kernels

    rng = np.random.default_rng(seed)
    for _ in range(40):
        ny, nx = (int(n) for n in rng.integers(1, 8, 2))
        periodic, order, lim = bool(rng.integers(2)), int(rng.integers(1, 3)), int(rng.integers(3))

        def field(shape, zeros=0.3):
            a = rng.normal(size=shape)
            return np.where(rng.random(shape) < zeros, 0.0, a)

        act = (rng.random((ny, nx)) < 0.7).astype(np.uint8)
        c = rng.random((ny, nx))
        c = np.select([rng.random(c.shape) < p for p in (0.1, 0.1, 0.1)], [0.0, -0.0, 1.0], c)
        Fx, Fy = field((ny, nx + 1)), field((ny + 1, nx))
        Kx, Ky = np.abs(field((ny, nx + 1))), np.abs(field((ny + 1, nx)))
        Wy = field((ny + 1, nx))
        Wx = field((ny, nx + 1)) if rng.integers(2) else np.zeros((0, 0))
        sink = np.abs(field((ny, nx), 0.7)) if rng.integers(2) else np.zeros((0, 0))
        args = (c, act, Fx, Kx, Wx, Fy, Ky, Wy, sink, periodic, order, lim)
        dq = np.full((ny, nx), np.nan)
        fv_kernels.fv_rhs(*args, *moving_kernels.full_spans(ny, nx), dq)
        assert dq.tobytes() == _rhs_per_face(*args).tobytes(), (ny, nx, periodic, order, lim)
        if periodic:
            continue
        # row spans (some empty) with every face closed that has a cell outside them: the
        # cells inside get the bits of the whole grid's loop
        lo = rng.integers(0, nx + 1, ny)
        hi = np.maximum(lo, rng.integers(0, nx + 1, ny))
        lo = np.where(hi > lo, lo, 0)
        hi = np.where(hi > lo, hi, 0)
        cols = np.arange(nx)
        inside = (cols >= lo[:, None]) & (cols < hi[:, None])
        edge = np.zeros((ny, 1), bool)
        openx = np.hstack([edge, inside, edge])
        openx = openx[:, :-1] & openx[:, 1:]
        row = np.zeros((1, nx), bool)
        openy = np.vstack([row, inside, row])
        openy = openy[:-1] & openy[1:]
        Fx, Kx, Fy, Ky, Wy = (np.where(o, a, 0.0) for o, a in (
            (openx, Fx), (openx, Kx), (openy, Fy), (openy, Ky), (openy, Wy)))
        Wx = np.where(openx, Wx, 0.0) if Wx.shape[0] else Wx
        args = (c, act, Fx, Kx, Wx, Fy, Ky, Wy, sink, periodic, order, lim)
        dq = np.full((ny, nx), np.nan)
        fv_kernels.fv_rhs(*args, lo, hi, dq)
        assert np.isnan(dq[~inside]).all()  # not written
        assert dq[inside].tobytes() == _rhs_per_face(*args)[inside].tobytes(), (lo, hi)


@pytest.mark.parametrize("scheme, case", [
    ("muscl-vanleer", "drum"), ("muscl-vanleer-rk2", "drum"), ("muscl-minmod", "axisymmetric"),
    ("upwind", "periodic"), ("muscl-vanleer", "periodic"), ("muscl-vanleer", "d-field"),
    ("muscl-vanleer", "two-samples"),
])
@pytest.mark.parametrize("ring", [None, 8])
def test_fused_step_is_the_reference_step_bit_for_bit(scheme, case, ring, reference_step):
    """The fused, wavefront kernel (fv_kernels.fv_step_fused) gives the same bits as the
    reference step (conftest: fv_rhs per stage) with the interpolated coefficients,
    with its default rings (the test grids fit in one block of rows) and with rings of 8 rows
    (blocks of 4 rows: the wavefront across blocks)."""
    from granseg.ads.finite_volume import FVStepper

    problem = _fused_case(case)
    st = FVStepper(ads.SCHEMES[scheme], problem)
    _set_ring(st, ring)
    rng = np.random.default_rng(3)
    a = np.where(problem.active, rng.uniform(0.05, 0.95, problem.active.shape), 0.0)
    b = a.copy()
    dt = 0.9 * st.dt_limit
    for k in range(12):
        t = 0.1 + k * dt
        tm = t + 0.5 * dt
        rb = reference_step(b, st.invm, st.act, problem.at(problem.Fx, tm), st.Kx, st.no_wx,
                            problem.at(problem.Fy, tm), st.Ky, problem.at(st.Wy, tm), st.no_sink,
                            problem.grid.periodic_x, st.scheme.order, st.scheme.lim, dt,
                            st.scheme.stages)
        ra = st.step(a, t, dt)
        assert ra == rb
    assert np.array_equal(a, b)
    assert st.last_bounds == (a[problem.active].min(), a[problem.active].max())


@pytest.mark.parametrize("scheme, case, tiles", [
    ("muscl-vanleer", "drum", 2), ("muscl-vanleer", "drum", 3), ("muscl-vanleer-rk2", "drum", 2),
    ("muscl-vanleer", "d-field", 2), ("muscl-vanleer", "two-samples", 2),
    ("muscl-minmod", "axisymmetric", 2), ("muscl-vanleer", "periodic", 2),
    ("muscl-vanleer", "drum-gt", 2), ("muscl-vanleer", "periodic-gt", 3),
])
@pytest.mark.parametrize("ring", [None, 8])
def test_tiled_step_is_the_one_sweep_step_bit_for_bit(scheme, case, tiles, ring):
    """Row tiles stepped apart (fv_kernels.fv_step_tiled; sequentially here if numba has one
    thread) give the bits, the rate and the bounds of the one-sweep fused step (default rings
    and rings of 8 rows, as in the fused-step test)."""
    from granseg.ads.finite_volume import FVStepper

    problem = _fused_case(case)
    one, tiled = FVStepper(ads.SCHEMES[scheme], problem), FVStepper(ads.SCHEMES[scheme], problem)
    _set_ring(one, ring)
    _set_ring(tiled, ring)
    assert one.set_tiles(1) == 1
    # 40 and 16 rows: allow tiles of one row per stage
    assert tiled.set_tiles(tiles, rows_per_stage=1) == tiles
    rng = np.random.default_rng(4)
    a = np.where(problem.active, rng.uniform(0.05, 0.95, problem.active.shape), 0.0)
    b = a.copy()
    dt = 0.9 * one.dt_limit
    for k in range(12):
        assert tiled.step(a, 0.1 + k * dt, dt) == one.step(b, 0.1 + k * dt, dt)
        assert tiled.last_bounds == one.last_bounds
    assert np.array_equal(a, b)
