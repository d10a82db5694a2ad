"""The mesh step's file is the mesh the FEM solves start from: it stores the built mesh bit for
bit, the drum solve and the hopper discharge start from the mesh they are given (a perturbed
node reaches their first problem), and a mesh of other parameters is refused."""

import numpy as np
import pytest

from granseg.errors import ParameterError
from granseg.fem import drum, hopper
from granseg.fem.drum import solve as drum_solve
from granseg.fem.hopper import solve as hopper_solve
from granseg.fem.mesh import read_mesh_file, write_mesh_file

COLD = dict(size_surface=0.012, warm_start_size=None)
WARM = dict(size_surface=0.008, warm_start_size=0.012)


class _FirstProblem(Exception):
    """Raised by a stand-in for the first problem's constructor, carrying its mesh."""

    def __init__(self, mesh):
        super().__init__("first problem")
        self.mesh = mesh


def _same_mesh(a, b):
    return (np.array_equal(a.p, b.p) and a.p.dtype == b.p.dtype == np.float64
            and np.array_equal(a.t, b.t))


def _same_boundaries(a: dict, b: dict):
    return set(a) == set(b) and all(np.array_equal(a[k], b[k]) for k in a)


@pytest.mark.parametrize("kw", [COLD, WARM], ids=["cold", "warm_start"])
def test_drum_mesh_file_is_the_starting_mesh_bit_for_bit(tmp_path, kw):
    params = drum.DrumParameters(**kw)
    info = drum.write_initial_mesh(params, tmp_path / "initial.vtu", tmp_path / "initial.npz")
    built = drum.starting_mesh(params)
    read = drum.read_initial_mesh(tmp_path / "initial.npz")
    assert _same_mesh(read.mesh, built.mesh)
    assert _same_boundaries(read.boundaries, built.boundaries)
    assert np.array_equal(read.surface_vertices, built.surface_vertices)
    assert read.radius == built.radius and read.record == built.record
    # a warm-started solve starts on the coarse mesh: the file is that one
    first = kw["warm_start_size"] or kw["size_surface"]
    assert info["mesh_size_surface_m"] == read.record["size_surface"] == first
    assert info["elements"] == built.elements


def test_drum_solve_starts_from_the_given_mesh(tmp_path, monkeypatch):
    params = drum.DrumParameters(**COLD)
    built = drum.starting_mesh(params)
    p = built.mesh.p.copy()
    inner = int(np.argmin(np.hypot(p[0], p[1] + 0.03)))  # a bed vertex, off every boundary
    p[:, inner] += 1e-4
    moved = type(built.mesh)(p, built.mesh.t)
    write_mesh_file(tmp_path / "moved.npz", moved, built.boundaries, built.record,
                    surface_vertices=built.surface_vertices, radius=built.radius)
    given = drum.read_initial_mesh(tmp_path / "moved.npz")

    def first_problem(params, dm, lam):
        raise _FirstProblem(dm.mesh)

    monkeypatch.setattr(drum_solve, "flow_problem", first_problem)
    monkeypatch.setattr(drum_solve, "drum_section", lambda *a, **k: pytest.fail("remeshed"))
    with pytest.raises(_FirstProblem) as got:
        drum.solve_drum(params, initial_mesh=given)
    assert _same_mesh(got.value.mesh, moved) and not _same_mesh(got.value.mesh, built.mesh)


def test_drum_solve_refuses_a_mesh_of_other_parameters(tmp_path):
    other = drum.starting_mesh(drum.DrumParameters(size_surface=0.010, warm_start_size=None))
    with pytest.raises(ParameterError, match="initial_mesh"):
        drum.solve_drum(drum.DrumParameters(**COLD), initial_mesh=other)


def test_hopper_mesh_file_is_the_starting_mesh_bit_for_bit(tmp_path):
    cfg = hopper.HopperConfig(mesh_size=0.012)
    hopper.write_mesh(cfg, tmp_path / "initial.vtu")
    built = hopper.starting_mesh(cfg)
    read = hopper.read_mesh(tmp_path / "initial.npz", cfg)
    assert _same_mesh(read, built)
    assert _same_boundaries(read.boundaries, built.boundaries)
    assert set(read.boundaries) == {"axis", "outlet", "wall", "surface"}
    with pytest.raises(ParameterError, match="holds the mesh of"):
        hopper.read_mesh(tmp_path / "initial.npz", hopper.HopperConfig(mesh_size=0.010))


def test_hopper_discharge_starts_from_the_given_mesh(tmp_path, monkeypatch):
    cfg = hopper.HopperConfig(mesh_size=0.012)
    built = hopper.starting_mesh(cfg)
    p = built.p.copy()
    inner = int(np.argmin(np.hypot(p[0] - 0.03, p[1] - 0.05)))  # an interior vertex
    p[:, inner] += 1e-4
    moved = type(built)(p, built.t)
    write_mesh_file(tmp_path / "initial.npz", moved, built.boundaries,
                    hopper.starting_mesh_record(cfg))
    given = hopper.read_mesh(tmp_path / "initial.npz", cfg)

    def first_stage(cfg, mesh, *a, **k):
        raise _FirstProblem(mesh)

    monkeypatch.setattr(hopper_solve, "solve_stage", first_stage)
    monkeypatch.setattr(hopper_solve, "hopper_mesh", lambda *a, **k: pytest.fail("remeshed"))
    with pytest.raises(_FirstProblem) as got:
        hopper.run_discharge(cfg, mesh=given)
    assert _same_mesh(got.value.mesh, moved) and not _same_mesh(got.value.mesh, built)
    with pytest.raises(ParameterError, match="not both"):
        hopper.run_discharge(cfg, mesh=given, surface=np.array([[0.0, 0.1], [0.1, 0.1]]))


def test_mesh_file_refuses_boundaries_of_another_mesh(tmp_path):
    cfg = hopper.HopperConfig(mesh_size=0.012)
    built = hopper.starting_mesh(cfg)
    path = write_mesh_file(tmp_path / "m.npz", built, built.boundaries, {})
    with np.load(path) as z:
        data = {k: z[k] for k in z.files}
    data["boundary/wall"] = data["boundary/outlet"][:1]  # another facet than the stored pair's
    data["boundary_vertices/wall"] = data["boundary_vertices/wall"][:, :1]
    np.savez(path, **data)
    with pytest.raises(ParameterError, match="boundary 'wall'"):
        read_mesh_file(path)


_OPENING = """
import sys
import numpy as np
from granseg.fem import hopper
cfg = hopper.HopperConfig(mesh_size=0.012, max_stages=0)
mesh = hopper.read_mesh(sys.argv[2], cfg) if sys.argv[1] == "file" else None
res = hopper.run_discharge(cfg, mesh=mesh, keep_snapshots=False)
np.save(sys.argv[3], res.first_state[1])
"""


def test_a_discharge_from_the_file_computes_as_one_that_meshes(tmp_path):
    """Each in a fresh process, as the workflow runs them: the opened-outlet state on the
    stored mesh equals, bit for bit, the one on a mesh built in the process (loading gmsh's
    library changes the last bits of later results, so the reader loads it too)."""
    import subprocess
    import sys

    cfg = hopper.HopperConfig(mesh_size=0.012, max_stages=0)
    hopper.write_mesh(cfg, tmp_path / "initial.vtu")
    out = {}
    for mode in ("file", "build"):
        out[mode] = tmp_path / f"{mode}.npy"
        subprocess.run([sys.executable, "-c", _OPENING, mode, str(tmp_path / "initial.npz"),
                        str(out[mode])], check=True)
    assert np.array_equal(np.load(out["file"]), np.load(out["build"]))
