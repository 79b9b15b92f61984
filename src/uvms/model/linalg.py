"""Small dense linear algebra for the kernels: Cholesky factor and solves, in place, no allocation.

Sized for the 5 × 5 mass matrix (a constant size lets the compiler unroll the loops). The mass
matrix is assembled in its upper triangle; :func:`cholesky_upper` overwrites that triangle
with ``R`` such that ``M = Rᵀ R`` (its diagonal stored as reciprocals), and
:func:`cho_solve_upper` solves ``M x = b`` in place of ``b``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_inline

Array = npt.NDArray[np.float64]


@jit_inline
def cholesky_upper(A: Array) -> bool:
    """Factor the 5 × 5 symmetric positive definite ``A`` (upper triangle read) as ``Rᵀ R`` in place.

    The strict upper triangle receives ``R``'s, the diagonal the *reciprocals* ``1 / r_jj``: the
    solves then multiply instead of divide (divisions are the slowest arithmetic here). Returns
    ``False`` (and leaves ``A`` partly overwritten) when ``A`` is not positive definite.
    """
    n = 5
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= A[k, j] * A[k, j]
        if not s > 0.0:
            return False
        inv = 1.0 / math.sqrt(s)
        A[j, j] = inv
        for i in range(j + 1, n):
            t = A[j, i]
            for k in range(j):
                t -= A[k, j] * A[k, i]
            A[j, i] = t * inv
    return True


@jit_inline
def cho_solve_upper(R: Array, b: Array) -> None:
    """Solve the 5 × 5 system ``Rᵀ R x = b`` in place of ``b``, with ``R`` from :func:`cholesky_upper`."""
    n = 5
    for i in range(n):
        t = b[i]
        for k in range(i):
            t -= R[k, i] * b[k]
        b[i] = t * R[i, i]
    for i in range(n - 1, -1, -1):
        t = b[i]
        for k in range(i + 1, n):
            t -= R[i, k] * b[k]
        b[i] = t * R[i, i]


@jit_inline
def mirror_upper(A: Array) -> None:
    """Copy the upper triangle of the square ``A`` into its lower triangle."""
    n = A.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            A[j, i] = A[i, j]
