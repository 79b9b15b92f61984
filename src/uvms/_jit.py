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
import numba.core.caching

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


CACHE_DIR = cache_dir()
"""This process's compile cache (:func:`cache_dir`, read once): Numba's, and the generated dispatches'."""
numba.config.CACHE_DIR = str(CACHE_DIR)  # type: ignore[attr-defined]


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


# --- the functions that call a registry's generated dispatch ---------------------------------------

_REGISTERED: dict[str, str] = {}
"""Registry group → digest of its plug-ins (:func:`uvms.plugins.digest`); a group without is absent."""

_DEPENDENT: list[Any] = []
"""The compiled functions made with :func:`registered`, in the order they were made."""


def set_registered(group: str, digest: str) -> None:
    """Record the set of plug-ins of registry ``group`` (``""``: the shipped set alone)."""
    if digest:
        _REGISTERED[group] = digest
    else:
        _REGISTERED.pop(group, None)


def registered_key() -> tuple[tuple[str, str], ...]:
    """The registered sets of every registry: what a :func:`registered` function is compiled for."""
    return tuple(sorted(_REGISTERED.items()))


class _RegisteredCache(numba.core.caching.FunctionCache):
    """Numba's cache of one function, with the registered sets in the index key.

    Numba keys a cached function by its signature, the target and its own bytecode; a function
    that calls a registry's dispatch (a generated module, another file) must also be keyed by which
    dispatch it was compiled against, read when it is compiled or loaded.
    """

    def _index_key(self, sig: Any, codegen: Any) -> Any:
        return (*super()._index_key(sig, codegen), registered_key())  # type: ignore[no-untyped-call]


def registered(dispatcher: F) -> F:
    """Mark a compiled function as one that calls a registry's dispatch (directly or through a callee).

    Its on-disk cache is kept per registered set (:func:`registered_key`), so that a set changed
    means a fresh compile of the functions marked so, and only those; :func:`compiled_registered`
    tells whether one has been compiled in this process already (a registry's ``register`` then
    refuses: the compiled code in memory would not see the new set).
    """
    d = cast(Any, dispatcher)
    if not hasattr(d, "py_func"):  # NUMBA_DISABLE_JIT=1: a plain function, nothing compiled or cached
        return dispatcher
    d._cache = _RegisteredCache(d.py_func)  # type: ignore[no-untyped-call]
    _DEPENDENT.append(d)
    return dispatcher


def compiled_registered() -> tuple[str, ...]:
    """The names of the :func:`registered` functions already compiled (or loaded) in this process."""
    return tuple(d.py_func.__qualname__ for d in _DEPENDENT if d.overloads)
