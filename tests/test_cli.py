"""The ``granseg ads`` command line, run as a subprocess: results, one-line errors, atomicity."""

import os
import subprocess
import sys

import numpy as np
import pytest

from granseg import io
from granseg.flows import analytic

ENV = {**os.environ, "OMP_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1",
       "NUMBA_THREADING_LAYER": "workqueue"}
BASE = ["--diffusivity", "16.1e-6", "--percolation-length", "0.29e-3", "--initial-fines", "0.5",
        "--t-end", "0.1"]


def granseg(*args):
    return subprocess.run([sys.executable, "-m", "granseg.cli", *map(str, args)],
                          capture_output=True, text=True, env=ENV, timeout=300)


@pytest.fixture(scope="module")
def flow(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    ds = analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=24, ny=24)
    return io.write_netcdf(ds, d / "flow.nc")


def test_ads_writes_contract_output(flow, tmp_path):
    out = tmp_path / "c.nc"
    r = granseg("ads", flow, *BASE, "--output", out, "--output-every", "0.05",
                "--shear", "magnitude", "--steady-tol", "1e-12")
    assert r.returncode == 0, r.stderr
    assert "divergence before projection" in r.stderr
    with io.open_dataset(out) as ds:
        assert ds["concentration_small"].dtype == np.float64
        np.testing.assert_allclose(ds.time.values, [0.0, 0.05, 0.1])
        assert ds.attrs["shear"] == "magnitude" and ds.attrs["flow_file"] == str(flow)
    q = granseg("ads", flow, *BASE, "--output", tmp_path / "q.nc", "--quiet")
    assert q.returncode == 0 and q.stderr == ""
    s = granseg("ads", flow, *BASE, "--output", tmp_path / "s.nc", "--steady-tol", "1e-4",
                "--steady-solver", "implicit")
    assert s.returncode == 0, s.stderr
    assert "implicit steady iteration" in s.stderr
    with io.open_dataset(tmp_path / "s.nc") as ds:
        assert ds.attrs["steady_solver"] == "implicit"
        assert ds.attrs["steady_final_rate_per_s"] <= 1e-4


def _bad_flow(tmp_path, mutate):
    ds = analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=12, ny=12)
    p = tmp_path / "bad.nc"
    mutate(ds).to_netcdf(p)
    return p


CASES = {
    "missing variable": (lambda d: d.drop_vars("material_fraction"), [],
                         "missing variable 'material_fraction'"),
    "non-uniform x": (lambda d: d.assign_coords(x=("x", d.x.values ** 3 + d.x.values,
                                                   d.x.attrs)), [], "not uniformly spaced"),
    "negative D": (None, ["--diffusivity", "-1"], "diffusivity"),
    "c0 above 1": (None, ["--initial-fines", "1.2"], "initial_fines"),
    "c0 below 0": (None, ["--initial-fines", "-0.2"], "initial_fines"),
    "dt above limit": (None, ["--dt", "1.0"], "exceeds the stability limit"),
    "bad scheme": (None, ["--scheme", "crank"], "unknown scheme 'crank'"),
    "missing initial file": (None, ["--initial-fines", "nofile.nc"], "file not found"),
    "not a number": (None, ["--t-end", "soon"], "invalid float value"),
    # ENV has NUMBA_NUM_THREADS=1: the one thread allowed
    "zero threads": (None, ["--threads", "0"], "--threads must lie in [1, 1]"),
    "too many threads": (None, ["--threads", "2"], "--threads must lie in [1, 1]"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_one_line_error_and_no_output(flow, tmp_path, case):
    mutate, extra, message = CASES[case]
    src = _bad_flow(tmp_path, mutate) if mutate else flow
    out = tmp_path / "out.nc"
    out.write_bytes(b"previous result")
    args = BASE.copy()
    for k in range(0, len(extra), 2):  # later options override earlier ones in argparse
        args += extra[k:k + 2]
    r = granseg("ads", src, *args, "--output", out)
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], r.stderr
    assert out.read_bytes() == b"previous result"  # an existing OUT.nc survives untouched
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


def test_threads_give_the_same_bits(tmp_path):
    """--threads 2 steps row tiles on two threads (160 x 160 lens drum: 80 material rows, two
    tiles) and writes the same concentrations, to the last bit, as one thread."""
    flow = io.write_netcdf(analytic.lens_drum(radius=0.075, delta0=0.0148, omega=0.75, nx=160,
                                              ny=160), tmp_path / "flow.nc")
    env = dict(ENV, NUMBA_NUM_THREADS="2")
    got = {}
    for n in (1, 2):
        out = tmp_path / f"c{n}.nc"
        r = subprocess.run([sys.executable, "-m", "granseg.cli", "ads", str(flow), *BASE,
                            "--t-end", "0.02", "--output", str(out), "--threads", str(n),
                            "--quiet"], capture_output=True, text=True, env=env, timeout=300)
        assert r.returncode == 0, r.stderr
        with io.open_dataset(out) as ds:
            got[n] = (ds["concentration_small"].values, ds.attrs["row_tiles"])
    assert got[1][1] == 1 and got[2][1] == 2
    np.testing.assert_array_equal(got[1][0], got[2][0])


def test_nonexistent_flow_file(tmp_path):
    r = granseg("ads", tmp_path / "none.nc", *BASE, "--output", tmp_path / "o.nc")
    assert r.returncode == 1 and r.stderr.startswith("error: file not found")
    assert not (tmp_path / "o.nc").exists()


def test_usage_errors_are_one_line():
    r = granseg()
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and r.stderr.startswith("error:")
    r = granseg("ads", "x.nc")
    assert r.returncode == 2 and "required" in r.stderr and r.stderr.count("\n") == 1


def test_installed_entry_point_runs():
    exe = os.path.join(os.path.dirname(sys.executable), "granseg")
    if not os.path.exists(exe):
        pytest.skip("granseg entry point not installed in this environment")
    r = subprocess.run([exe, "--version"], capture_output=True, text=True, env=ENV)
    assert r.returncode == 0 and "granseg" in r.stdout
