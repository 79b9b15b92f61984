"""The one compilation setting of the package.

Every compiled function is made with :func:`jit`: Numba ``njit`` with the on-disk cache (a warm
start costs about half a second instead of several seconds of compilation), NumPy's error model
(no Python exception checks on division inside the hot loop) and strict IEEE arithmetic (no
``fastmath``), so that a run is repeatable bit for bit. ``NUMBA_DISABLE_JIT=1`` runs the very same
functions as plain Python, which the tests use as a reference.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

F = TypeVar("F", bound=Callable[..., Any])


def jit(func: F) -> F:
    """Compile ``func`` in nopython mode with the package's settings."""
    return cast(F, numba.njit(cache=True, nogil=True, error_model="numpy")(func))
