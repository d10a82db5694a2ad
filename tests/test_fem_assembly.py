"""The batched form assembly (granseg.fem.assembly) gives scikit-fem's matrices and vectors to
the last bit, for every form the planar and axisymmetric Newton solves assemble."""

import numpy as np
import pytest
import skfem
from skfem import MeshTri

from granseg.errors import ConvergenceError
from granseg.fem import assembly, axisym, forms
from granseg.fem.axisym import AxisymFlow
from granseg.fem.forms import PlanarFlow, circle_wall, vector_dofs
from granseg.fem.mesh import annulus
from granseg.fem.rheology import DruckerPrager


def _recorded(monkeypatch, module):
    """Every ``asm`` call of ``module`` as (form, args, kwargs)."""
    calls = []

    def rec(form, *args, **kwargs):
        calls.append((form, args, kwargs))
        return skfem.asm(form, *args, **kwargs)

    monkeypatch.setattr(module, "asm", rec)
    return calls


def _same_as_scikit_fem(calls):
    names = set()
    for form, args, kwargs in calls:
        assert isinstance(form, (assembly.BilinearForm, assembly.LinearForm))
        sk = (skfem.BilinearForm if isinstance(form, skfem.BilinearForm)
              else skfem.LinearForm)(form.form)
        ours, theirs = skfem.asm(form, *args, **kwargs), skfem.asm(sk, *args, **kwargs)
        if hasattr(ours, "tocsr"):
            ours, theirs = ours.tocsr(), theirs.tocsr()
            for a in ("indptr", "indices", "data"):
                assert np.array_equal(getattr(ours, a), getattr(theirs, a)), form.form.__name__
        else:
            assert np.array_equal(ours, theirs), form.form.__name__
        names.add(form.form.__name__)
    return names


def test_axisymmetric_forms_equal_scikit_fem(monkeypatch):
    calls = _recorded(monkeypatch, axisym)
    m = MeshTri.init_tensor(np.linspace(0, 0.02, 5), np.linspace(0, 0.05, 5)).with_boundaries({
        "axis": lambda x: np.isclose(x[0], 0.0), "wall": lambda x: np.isclose(x[0], 0.02)})
    flow = AxisymFlow(m, DruckerPrager(18.4, regularisation=0.01), 1500.0, 9.8, walls=("wall",),
                      friction={"wall": 0.31})
    with pytest.raises(ConvergenceError):
        flow.solve(maxiter=3)
    names = _same_as_scikit_fem(calls)
    assert {"viscous", "viscous_dp", "convection_jac", "residual_u", "friction_uu",
            "friction_up", "friction_res"} <= names


def test_planar_forms_equal_scikit_fem(monkeypatch):
    calls = _recorded(monkeypatch, forms)
    m, bnd = annulus(0.5, 1.0, 0.12)
    wall = circle_wall(bnd["outer"], radius=1.0, omega=0.5, friction=0.3,
                       slip_regularisation=1e-3, penalty=1e4, normal_stress=None)
    pr0 = PlanarFlow(m, DruckerPrager(30.0, regularisation=0.05), inertia=True)
    dofs = pr0.ubasis.get_dofs(bnd["inner"]).all()
    val = vector_dofs(pr0.ubasis, lambda X: np.array([-X[1], X[0]]))
    pr = PlanarFlow(m, DruckerPrager(30.0, regularisation=0.05), inertia=True, walls=[wall],
                    dirichlet=(dofs, 0.01 * val[dofs]))
    pr.newton(tol=1e-12, max_iter=3, raise_on_failure=False)
    names = _same_as_scikit_fem(calls)
    assert {"momentum_residual", "momentum_jacobian", "viscosity_pressure_jacobian",
            "wall_residual", "wall_jacobian", "wall_pressure_jacobian"} <= names
