"""Factorised sparse symmetric positive definite systems: one factorisation, many solves.

:func:`factorize_spd` factorises once with PARDISO (MKL, through pypardiso's low-level call:
Cholesky, minimum-degree ordering, one thread), or with SuperLU below :data:`SMALL` unknowns
(where PARDISO's fixed cost of about 0.1 ms per call exceeds SuperLU's factorisation: 0.18
against 0.31 ms at 223 unknowns, 1.1 against 0.9 ms at 901) and without pypardiso.
On the graph Laplacian of the ADS flux projection (3.6k and 14.5k unknowns, the 96^2 and 192^2
lens drum) PARDISO factorises in 4.1 and 24 ms where SuperLU's default (COLAMD ordering,
partial pivoting) takes 9.2 and 44 ms, and solves in 0.15 and 0.63 ms against 0.35 and 2.8 ms
[measured, one core]. One PARDISO instance serves every factorisation: a factor whose slot
another factorisation took is computed again on its next solve, so factors may be used in any
order. :func:`import_pypardiso` and :func:`new_pardiso` (also the FEM's) find MKL without
pypardiso's recursive search.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import os
import sys

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

#: PARDISO matrix type: real symmetric positive definite (upper triangle, Cholesky)
_SPD = 2
#: Fewer unknowns than this: SuperLU
SMALL = 600


class _Pardiso:
    """The shared PARDISO instance and the factor that holds its slot."""

    solver = None
    owner = None


def _mkl_rt_env():
    """``PYPARDISO_MKL_RT`` for pypardiso: the user's, else ``sys.prefix/lib/libmkl_rt.so.*``
    (where the MKL wheel puts it), else None (pypardiso searches)."""
    if os.environ.get("PYPARDISO_MKL_RT"):
        return None
    found = sorted(glob.glob(os.path.join(sys.prefix, "lib", "libmkl_rt.so*")), key=len)
    return found[0] if found else None


@contextlib.contextmanager
def _mkl_found():
    """``PYPARDISO_MKL_RT`` set to :func:`_mkl_rt_env`'s library inside the block only."""
    path = _mkl_rt_env()
    if path is None:
        yield
        return
    os.environ["PYPARDISO_MKL_RT"] = path
    try:
        yield
    finally:
        del os.environ["PYPARDISO_MKL_RT"]


def import_pypardiso():
    """``import pypardiso`` with its MKL found without pypardiso's search. Without
    ``PYPARDISO_MKL_RT`` pypardiso asks ``ctypes.util.find_library`` (which does not see the
    environment's lib directory) and then globs ``sys.prefix/lib*/**`` recursively, on import
    (for its module-level solver) and for every new solver: 0.4-1 s each in this environment,
    in every job that solves. Raises ImportError without pypardiso."""
    with _mkl_found():
        import pypardiso
    return pypardiso


def new_pardiso(mtype: int = 11):
    """A new pypardiso solver of matrix type ``mtype`` (its MKL found as in
    :func:`import_pypardiso`)."""
    pypardiso = import_pypardiso()
    with _mkl_found():
        return pypardiso.PyPardisoSolver(mtype=mtype)


def _pardiso():
    if _Pardiso.solver is None:
        s = new_pardiso(_SPD)
        s.set_iparm(1, 1)  # iparm below set, not defaults
        s.set_iparm(2, 0)  # minimum-degree ordering: faster than METIS on these 2-D graphs
        s.set_iparm(10, 8)  # pivot perturbation 1e-8 (the SPD default)
        _Pardiso.solver = s
    return _Pardiso.solver


class _OneThread:
    """MKL on one thread inside the block: PARDISO's parallel factorisation sums in a
    thread-dependent order, and the results must not depend on the thread count."""

    def __init__(self, solver):
        self.fn = getattr(solver.libmkl, "MKL_Set_Num_Threads_Local", None)

    def __enter__(self):
        if self.fn is not None:
            self.fn.restype = ctypes.c_int
            self.prev = self.fn(ctypes.c_int(1))
        return self

    def __exit__(self, *exc):
        if self.fn is not None:
            self.fn(ctypes.c_int(self.prev))
        return False


class SPDFactor:
    """A factorised symmetric positive definite matrix; ``solve(b)`` solves ``A x = b``."""

    def __init__(self, A, method: str = "pardiso"):
        if method not in ("pardiso", "superlu"):
            raise ValueError(f"method must be 'pardiso' or 'superlu', got {method!r}")
        if A.shape[0] != A.shape[1]:
            raise ValueError(f"matrix must be square, got shape {A.shape}")
        self.n = A.shape[0]
        self.lu = None
        if self.n < SMALL or method == "superlu":
            self.lu = spla.splu(sp.csc_matrix(A, dtype=float))
            return
        A = sp.csr_matrix(A, dtype=float)
        self.upper = sp.triu(A, format="csr")
        self.upper.sort_indices()
        try:
            _pardiso()
        except ImportError:  # pragma: no cover - pypardiso is part of the locked environment
            self.lu = spla.splu(A.tocsc())
        else:
            self._factor()

    def _factor(self):
        s = _pardiso()
        with _OneThread(s):
            s.set_phase(12)
            s._call_pardiso(self.upper, np.zeros(self.n))
        _Pardiso.owner = self

    def solve(self, b):
        b = np.ascontiguousarray(b, dtype=float)
        if self.lu is not None:
            return self.lu.solve(b)
        if _Pardiso.owner is not self:
            self._factor()
        s = _pardiso()
        with _OneThread(s):
            s.set_phase(33)
            return s._call_pardiso(self.upper, b)

    def free(self):
        """Release PARDISO's memory of this factor (it is computed again if solved later)."""
        if _Pardiso.owner is self:
            s = _pardiso()
            s.set_phase(0)
            s._call_pardiso(self.upper, np.zeros(self.n))
            _Pardiso.owner = None


def factorize_spd(A, method: str = "pardiso") -> SPDFactor:
    """Factorise the sparse symmetric positive definite matrix ``A`` (see the module);
    ``method="superlu"``: SuperLU at any size."""
    return SPDFactor(A, method)


def warm_up() -> None:
    """Set PARDISO up in this process (MKL's first factorisation costs some 20-30 ms more than
    later ones), so that timings which exclude the loading of compiled code exclude it too."""
    try:
        s = _pardiso()
    except ImportError:  # pragma: no cover - pypardiso is part of the locked environment
        return
    n = 2 * SMALL  # a path-graph Laplacian plus the identity, upper triangle
    A = sp.diags([np.full(n, 3.0), -np.ones(n - 1)], [0, 1], format="csr")
    with _OneThread(s):
        for phase in (12, 0):
            s.set_phase(phase)
            s._call_pardiso(A, np.zeros(n))
    _Pardiso.owner = None
