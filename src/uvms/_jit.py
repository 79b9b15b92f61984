"""The one compilation setting of the package.

Every compiled function is made with :func:`jit`: Numba ``njit`` with the on-disk cache (a warm
start costs about half a second instead of several seconds of compilation), NumPy's error model
(no Python exception checks on division inside the hot loop) and strict IEEE arithmetic (no
``fastmath``), so that a run is repeatable bit for bit. ``NUMBA_DISABLE_JIT=1`` runs the very same
functions as plain Python, which the tests use as a reference.

**The cache.** Numba checks a cached function against its own source file only, not against the
functions it calls from other files, so an edited kernel could be served stale from a caller's
cache. The package therefore keeps its cache in a folder named by a hash of all of its own source
files and of the Numba version: any change to the package starts a fresh cache. The folder is
``$UVMS_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/uvms`` (``~/.cache/uvms``), then
``numba-<hash>``; an unwritable location falls back to the system's temporary folder.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba

F = TypeVar("F", bound=Callable[..., Any])

_PACKAGE = Path(__file__).resolve().parent


def _source_digest() -> str:
    digest = hashlib.sha256(numba.__version__.encode())
    for path in sorted(_PACKAGE.rglob("*.py")):
        digest.update(str(path.relative_to(_PACKAGE)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> Path:
    """The folder that holds this version of the package's compiled kernels."""
    base = os.environ.get("UVMS_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "uvms"
    )
    folder = Path(base) / f"numba-{_source_digest()}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".writable"
        probe.touch()
    except OSError:
        folder = Path(tempfile.gettempdir()) / "uvms" / folder.name
        folder.mkdir(parents=True, exist_ok=True)
    return folder


numba.config.CACHE_DIR = str(cache_dir())  # type: ignore[attr-defined]


def jit(func: F) -> F:
    """Compile ``func`` in nopython mode with the package's settings."""
    return cast(F, numba.njit(cache=True, nogil=True, error_model="numpy")(func))


def jit_inline(func: F) -> F:
    """Like :func:`jit`, and inlined by Numba into its callers: for small helpers of the hot loop."""
    return cast(F, numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")(func))


def jit_borrowed(func: F) -> F:
    """Like :func:`jit`, without reference counting: for the hot loop's helpers that take arrays.

    Numba counts a reference to every array argument on entry and drops it on return (an atomic
    increment and decrement, each a call into its runtime). A helper that allocates nothing and
    returns no array only borrows its caller's arrays, so it can go without: ``_nrt=False``. Numba
    refuses to compile such a function if it allocates (the error names the function).
    """
    no_refcounts: dict[str, Any] = {"_nrt": False}  # an option Numba's type stubs do not list
    return cast(F, numba.njit(cache=True, nogil=True, error_model="numpy", **no_refcounts)(func))


def jit_parallel(func: F) -> F:
    """Like :func:`jit`, with Numba's ``prange`` loops run on all threads (``parallel=True``)."""
    return cast(F, numba.njit(cache=True, nogil=True, error_model="numpy", parallel=True)(func))
