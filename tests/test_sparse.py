"""Factorised SPD systems (granseg.sparse): solves to round-off, factors in any order."""

import numpy as np
import scipy.sparse as sp

from granseg.sparse import SMALL, factorize_spd


def _laplacian(n, shift, seed):
    """A random weighted path-graph Laplacian plus ``shift`` on the diagonal (SPD)."""
    w = np.random.default_rng(seed).uniform(0.5, 2.0, n - 1)
    L = sp.diags([np.r_[w, 0] + np.r_[0, w] + shift, -w, -w], [0, 1, -1], format="csr")
    return L


def test_solves_to_round_off_and_factors_in_any_order():
    """Two factors alive at once, solved alternately (each time after the other took the
    shared slot), and one freed and solved again: every solve is the system's own, to
    round-off. Without the check of which factor holds the slot, the second solve of ``fa``
    would use ``fb``'s factor."""
    n = 2 * SMALL  # PARDISO's size
    A, B = _laplacian(n, 1e-3, 0), _laplacian(n, 0.5, 1)
    rng = np.random.default_rng(2)
    fa, fb = factorize_spd(A), factorize_spd(B)
    for _ in range(2):
        for M, f in ((A, fa), (B, fb)):
            b = rng.standard_normal(n)
            x = f.solve(b)
            assert np.abs(M @ x - b).max() <= 1e-9 * np.abs(b).max()
    fa.free()
    b = rng.standard_normal(n)
    assert np.abs(A @ fa.solve(b) - b).max() <= 1e-9 * np.abs(b).max()


def test_small_systems_take_superlu_and_solve_alike():
    A = _laplacian(SMALL // 2, 1e-2, 3)
    f = factorize_spd(A)
    assert f.lu is not None
    b = np.random.default_rng(4).standard_normal(A.shape[0])
    assert np.abs(A @ f.solve(b) - b).max() <= 1e-9 * np.abs(b).max()
    f.free()  # nothing of PARDISO's to release


def test_mkl_is_found_without_a_search(monkeypatch):
    """The solver's MKL is the environment's libmkl_rt, found without pypardiso's recursive
    glob (which this test makes fail), and the variable that tells pypardiso is not left set."""
    import glob as globmod
    import os
    import sys

    from granseg.sparse import new_pardiso

    real = globmod.glob

    def no_recursive(pattern, *a, recursive=False, **k):
        if recursive:
            raise AssertionError(f"recursive search {pattern}")
        return real(pattern, *a, recursive=recursive, **k)

    monkeypatch.setattr(globmod, "glob", no_recursive)
    monkeypatch.delenv("PYPARDISO_MKL_RT", raising=False)
    s = new_pardiso()
    assert os.path.dirname(s.libmkl._name) == os.path.join(sys.prefix, "lib")
    assert "PYPARDISO_MKL_RT" not in os.environ


def test_superlu_on_request_and_a_bad_method_named():
    import pytest

    A = _laplacian(2 * SMALL, 1e-2, 5)
    f = factorize_spd(A, "superlu")
    assert f.lu is not None
    b = np.ones(A.shape[0])
    assert np.abs(A @ f.solve(b) - b).max() <= 1e-9
    with pytest.raises(ValueError, match="'cholmod'"):
        factorize_spd(A, "cholmod")


def test_a_factor_made_before_the_warm_up_is_computed_again():
    """warm_up takes PARDISO's slot for a factorisation of its own: a factor made before it
    solves its own system afterwards (without giving up the slot, it solved with none)."""
    from granseg import sparse

    A = _laplacian(2 * SMALL, 1e-3, 6)
    f = factorize_spd(A)
    sparse.warm_up()
    b = np.random.default_rng(7).standard_normal(A.shape[0])
    assert np.abs(A @ f.solve(b) - b).max() <= 1e-9 * np.abs(b).max()
