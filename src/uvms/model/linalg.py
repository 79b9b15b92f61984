"""Small dense linear algebra for the kernels: a 5 × 5 Cholesky factor and solves, as values.

The mass matrix travels as :data:`Upper`, its upper triangle row by row (15 entries).
:func:`cholesky5` returns ``R`` with ``M = Rᵀ R`` in the same shape, its diagonal stored as
reciprocals (the solves then multiply instead of divide: divisions are the slowest arithmetic
here), and :func:`cho_solve5` solves ``M x = b``. Written out as scalars: tuples stay in
registers, arrays passed between compiled functions are reference-counted at every call. The
order of every sum is the textbook loop's (``k`` ascending), so results do not depend on the form.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_inline
from uvms.model.plant import Vec5

Array = npt.NDArray[np.float64]
Upper = tuple[
    float, float, float, float, float, float, float, float, float, float, float, float, float, float, float
]
"""``(A00, A01, A02, A03, A04, A11, A12, A13, A14, A22, A23, A24, A33, A34, A44)``."""


@jit_inline
def cholesky5(A: Upper) -> tuple[bool, Upper]:
    """Factor the symmetric positive definite ``A`` as ``Rᵀ R`` (``R``'s diagonal as reciprocals).

    Returns ``(False, A)`` when ``A`` is not positive definite.
    """
    a00, a01, a02, a03, a04, a11, a12, a13, a14, a22, a23, a24, a33, a34, a44 = A
    s = a00
    if not s > 0.0:
        return False, A
    i0 = 1.0 / math.sqrt(s)
    r01 = a01 * i0
    r02 = a02 * i0
    r03 = a03 * i0
    r04 = a04 * i0
    s = a11 - r01 * r01
    if not s > 0.0:
        return False, A
    i1 = 1.0 / math.sqrt(s)
    r12 = (a12 - r01 * r02) * i1
    r13 = (a13 - r01 * r03) * i1
    r14 = (a14 - r01 * r04) * i1
    s = a22 - r02 * r02 - r12 * r12
    if not s > 0.0:
        return False, A
    i2 = 1.0 / math.sqrt(s)
    r23 = (a23 - r02 * r03 - r12 * r13) * i2
    r24 = (a24 - r02 * r04 - r12 * r14) * i2
    s = a33 - r03 * r03 - r13 * r13 - r23 * r23
    if not s > 0.0:
        return False, A
    i3 = 1.0 / math.sqrt(s)
    r34 = (a34 - r03 * r04 - r13 * r14 - r23 * r24) * i3
    s = a44 - r04 * r04 - r14 * r14 - r24 * r24 - r34 * r34
    if not s > 0.0:
        return False, A
    i4 = 1.0 / math.sqrt(s)
    return True, (i0, r01, r02, r03, r04, i1, r12, r13, r14, i2, r23, r24, i3, r34, i4)


@jit_inline
def cho_solve5(R: Upper, b: Vec5) -> Vec5:
    """Solve ``Rᵀ R x = b`` with ``R`` from :func:`cholesky5`: forward, then back substitution."""
    i0, r01, r02, r03, r04, i1, r12, r13, r14, i2, r23, r24, i3, r34, i4 = R
    y0 = b[0] * i0
    y1 = (b[1] - r01 * y0) * i1
    y2 = (b[2] - r02 * y0 - r12 * y1) * i2
    y3 = (b[3] - r03 * y0 - r13 * y1 - r23 * y2) * i3
    y4 = (b[4] - r04 * y0 - r14 * y1 - r24 * y2 - r34 * y3) * i4
    x4 = y4 * i4
    x3 = (y3 - r34 * x4) * i3
    x2 = (y2 - r23 * x3 - r24 * x4) * i2
    x1 = (y1 - r12 * x2 - r13 * x3 - r14 * x4) * i1
    x0 = (y0 - r01 * x1 - r02 * x2 - r03 * x3 - r04 * x4) * i0
    return (x0, x1, x2, x3, x4)


@jit_inline
def write_upper(A: Upper, M: Array) -> None:
    """Write the upper triangle ``A`` into the 5 × 5 array ``M`` (below the diagonal untouched)."""
    k = 0
    for i in range(5):
        for j in range(i, 5):
            M[i, j] = A[k]
            k += 1


@jit_inline
def mirror_upper(A: Array) -> None:
    """Copy the upper triangle of the square ``A`` into its lower triangle."""
    n = A.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            A[j, i] = A[i, j]
