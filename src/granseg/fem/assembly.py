"""Finite element forms assembled in batches of basis functions.

scikit-fem assembles a bilinear form by calling the form once per pair of local basis
functions (144 calls for the P2 velocity of the drum, each over every element) and a linear
form once per basis function. On the small meshes of the FEM runs (a hundred to two thousand
elements) the Python and NumPy call overhead of those calls is most of the assembly.

:class:`BilinearForm` and :class:`LinearForm` here are scikit-fem's forms with one change:
the form is called with the basis functions stacked on extra array axes (trial functions on
the first, test functions on the second, before the element and quadrature axes), in blocks
of trial functions that keep the arrays small. The forms of :mod:`granseg.fem.forms` and
:mod:`granseg.fem.axisym` are written with element-wise NumPy operations and
``einsum`` contractions over the component axes, so they broadcast over those axes unchanged.
The COO rows, columns and data come out in scikit-fem's order, so the assembled matrices
and vectors are scikit-fem's (checked to the last bit by the tests).
"""

from __future__ import annotations

import numpy as np
from skfem import BilinearForm as _SkBilinearForm
from skfem import LinearForm as _SkLinearForm
from skfem.assembly.form.form import FormExtraParams
from skfem.element.discrete_field import DiscreteField

#: Largest number of (trial, test, element, quadrature point) values per block.
BLOCK_VALUES = 50_000


def _stack(basis, role: str) -> list[tuple]:
    """The basis functions of ``basis`` (each a tuple of DiscreteFields with arrays
    ``(..., nelems, nqp)``) as one tuple of arrays (value, grad, ...; None where absent) per
    field component, with the function index on extra axes before the element axis:
    ``(..., nb, nelems, nqp)`` for the test functions of a linear form (``role="linear"``),
    ``(..., nb, 1, nelems, nqp)`` for the trial and ``(..., 1, nb, nelems, nqp)`` for the test
    functions of a bilinear form (``"trial"``, ``"test"``). Kept on the basis: its functions
    do not change, and a Newton solve assembles several forms on it per iteration."""
    cache = basis.__dict__.setdefault("_granseg_stacked", {})
    if role not in cache:
        cache[role] = _stacked(basis.basis, role)
    return cache[role]


def _stacked(fields, role: str) -> list[tuple]:
    """:func:`_stack` of the basis functions ``fields``."""
    expand = {"linear": None, "trial": -3, "test": -4}[role]

    def one(arrays):
        if arrays[0] is None:
            return None
        s = np.stack(arrays, axis=-3)
        return s if expand is None else np.expand_dims(s, expand)

    return [tuple(one(a) for a in zip(*(f[k].astuple for f in fields), strict=True))
            for k in range(len(fields[0]))]


def _fields(stacked, trial: slice | None = None) -> tuple:
    """DiscreteFields of :func:`_stack` arrays; ``trial`` picks a block of trial functions."""
    def pick(a):
        return a if a is None or trial is None else a[..., trial, :, :, :]

    return tuple(DiscreteField(*(pick(a) for a in arrays)) for arrays in stacked)


class BilinearForm(_SkBilinearForm):
    """scikit-fem's bilinear form, evaluated for a block of trial and all test functions per
    call (same COO data)."""

    def _assemble(self, ubasis, vbasis=None, **kwargs):
        if vbasis is None:
            vbasis = ubasis
        elif ubasis.X.shape[-1] != vbasis.X.shape[-1]:
            raise ValueError("Quadrature mismatch: trial and test functions "
                             "should have same number of integration points.")
        nt, nu, nv = ubasis.nelems, ubasis.Nbfun, vbasis.Nbfun
        dx = ubasis.dx
        w = FormExtraParams({**ubasis.default_parameters(),
                             **self._normalize_asm_kwargs(kwargs, ubasis)})
        rows = np.tile(np.asarray(vbasis.element_dofs, np.int32), (nu, 1)).ravel()
        cols = np.repeat(np.asarray(ubasis.element_dofs, np.int32), nv, axis=0).ravel()
        data = np.zeros((nu, nv, nt), dtype=self.dtype)
        v, u = _fields(_stack(vbasis, "test")), _stack(ubasis, "trial")
        step = max(1, BLOCK_VALUES // max(1, nv * dx.size))
        for j0 in range(0, nu, step):
            nj = min(step, nu - j0)
            f = self.form(*_fields(u, slice(j0, j0 + nj)), *v, w)
            data[j0:j0 + nj] = np.sum(np.broadcast_to(f, (nj, nv) + dx.shape) * dx, axis=-1)
        return (np.array([rows, cols]), data.flatten("C"), (vbasis.N, ubasis.N), (nv, nu))


class LinearForm(_SkLinearForm):
    """scikit-fem's linear form, evaluated for all test functions in one call (same COO
    data)."""

    def _assemble(self, ubasis, vbasis=None, **kwargs):
        assert vbasis is None
        vbasis = ubasis
        nv, dx = vbasis.Nbfun, vbasis.dx
        w = FormExtraParams({**vbasis.default_parameters(),
                             **self._normalize_asm_kwargs(kwargs, ubasis)})
        rows = np.asarray(vbasis.element_dofs, np.int32).ravel()
        f = self.form(*_fields(_stack(vbasis, "linear")), w)
        data = np.sum(np.broadcast_to(f, (nv,) + dx.shape) * dx, axis=-1)
        return np.array([rows]), data.ravel().astype(self.dtype, copy=False), (vbasis.N,), (nv,)
