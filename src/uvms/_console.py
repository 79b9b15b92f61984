"""The ``uvms`` console script: a Ctrl-C while the command line is still loading is one line.

The commands handle Ctrl-C themselves once they run (:mod:`uvms.simulation.interrupt`, the sweep's
own handling). Before that, while Python imports the CLI and its libraries (up to a second or so
on a busy machine) or while typer parses the options, a Ctrl-C would end in a traceback; here it
ends in one line and exit code 130 (128 + SIGINT), as the commands' own interrupts do. Nothing has
been written at that point: every command takes its output folder's lock only after that.

A Ctrl-C that lands inside Python's import machinery is held back until that machinery has
returned to the module's code (:func:`_sigint`): raised there, ``KeyboardInterrupt`` escapes from
a weak-reference callback of ``importlib`` as ``Exception ignored in: <function
_get_module_lock.<locals>.cb>`` with a traceback, is swallowed, and can leave a module lock held,
so that the command hangs. The
handler looks at the interrupted frame; inside importlib it arms a timer that asks again after
:data:`RETRY` seconds. (A Ctrl-C in the first tenth of a second or so, while the interpreter itself
starts, imports ``site`` and this module, comes before :func:`main` and ends in Python's own
traceback: no code of uvms can run earlier.) It is held back in the same way inside a
descriptor's ``__set_name__``, which Python 3.11 would turn into a ``RuntimeError``; one raised
where C called back into Python (a ``ctypes`` callback of llvmlite's as numba loads a kernel) is
swallowed by Python with an ``Exception ignored`` trace, and is asked again (:func:`_unraisable`).

A library that cannot load (``ImportError``, ``MemoryError``, numba's ``SystemError`` under a
memory limit such as ``ulimit -v``) is one line too, as is the system refusing memory later
(``ENOMEM``, or no memory for a thread's stack: :func:`_out_of_memory`); ``UVMS_DEBUG=1`` shows
the traceback. The files written by then are each whole (atomic, with their checksum records).
LLVM's own "Unable to allocate section memory" while compiling under such a limit aborts the
process from C (exit 134) and cannot be caught; with a warm compile cache it does not arise.
"""

from __future__ import annotations

import _thread
import contextlib
import os
import signal
import sys
import threading
from types import FrameType

INTERRUPTED = 130
"""Exit code of an interrupted command (128 + SIGINT), as the commands use."""

BEFORE = "error: interrupted before the command began; nothing was written\n"
"""The one line of a Ctrl-C before a command runs."""

WRAPPED = "error: interrupted while a library loaded; every file written is whole\n"
"""The one line of a Ctrl-C that a library turned into its own error (the stores write atomically)."""

RETRY = 0.05
"""Seconds between the checks of a Ctrl-C held back while an import runs."""

_IMPORTLIB = ("<frozen importlib._bootstrap>", "<frozen importlib._bootstrap_external>")


def _held_back(frame: FrameType | None) -> bool:
    """Whether ``frame`` (where the signal landed) is one where ``KeyboardInterrupt`` must not rise.

    - Python's import machinery itself. Only that frame: a module's own code that runs while it is
      imported (numba loading its cached kernels, seconds of it) takes ``KeyboardInterrupt`` as any
      code does, and the import fails cleanly; inside importlib's frames (its module locks, their
      weak-reference callbacks) it would not.
    - A descriptor's ``__set_name__``, run while a class is made (``functools.cached_property``'s,
      as numba's types load): Python 3.11 turns what it raises into ``RuntimeError: Error calling
      __set_name__``, a traceback where a Ctrl-C was meant.
    """
    if frame is None:
        return False
    return frame.f_code.co_filename in _IMPORTLIB or frame.f_code.co_name == "__set_name__"


def _ask_again() -> None:
    """Deliver the Ctrl-C again after :data:`RETRY` seconds, from a timer thread."""
    timer = threading.Timer(RETRY, _thread.interrupt_main)
    timer.daemon = True
    timer.start()


def _sigint(signum: int, frame: FrameType | None) -> None:
    """Python's own SIGINT handler (``KeyboardInterrupt``), held back where it would not be one."""
    if _held_back(frame):
        _ask_again()
        return
    raise KeyboardInterrupt


def _unraisable(unraisable: sys.UnraisableHookArgs) -> None:
    """Python's report of an exception it had to swallow; a swallowed Ctrl-C is asked again.

    ``KeyboardInterrupt`` raised in a function that C calls back (llvmlite's
    ``_raw_object_cache_notify``, called through ``ctypes`` as numba compiles or loads a kernel;
    a weak-reference callback; ``__del__``) cannot leave it: Python prints ``Exception ignored on
    calling ctypes callback function`` with a traceback and goes on, and the Ctrl-C is lost. Here
    it is not printed and comes again :data:`RETRY` seconds later, in ordinary code. Any other
    exception goes to the hook that was there before (Python's own).
    """
    if unraisable.exc_type is not None and issubclass(unraisable.exc_type, KeyboardInterrupt):
        _ask_again()
        return
    _previous_unraisable(unraisable)


_previous_unraisable = sys.unraisablehook


def _interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` was raised from a Ctrl-C (``KeyboardInterrupt`` among its causes)."""
    seen: set[int] = set()
    cause: BaseException | None = exc
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            return True
        seen.add(id(cause))
        cause = cause.__cause__
    return False


def _out_of_memory(exc: BaseException) -> bool:
    """Whether ``exc`` is the system refusing memory: ``ENOMEM``, or no memory for a new thread's stack.

    Under an address-space limit (``ulimit -v``) these reach the command from anywhere (a thread
    started for the kernel, a folder listed while cleaning up), not as ``MemoryError``.
    """
    import errno

    if isinstance(exc, OSError):
        return exc.errno == errno.ENOMEM
    return isinstance(exc, RuntimeError) and str(exc) == "can't start new thread"


def _leave_now(code: int) -> None:
    """End an interrupted command at once, once its line is out and its files are written.

    Python's own finalization after a command (freeing every module and object, Numba's and
    LLVM's compiled code among them) took 1.7-2 s of a Ctrl-C's exit on a busy machine, over the
    2 s that a Ctrl-C may take. Here the ``atexit`` handlers run (logging's flush among them), the
    standard streams are flushed and the process ends (``os._exit``): every stored file is
    already whole and flushed to the disk (:mod:`uvms.atomic`). Where that could cut something
    short, a thread that is not a daemon or a child process still alive (a pool, a local Dask
    cluster), with ``UVMS_DEBUG`` set, or where :func:`main` is not the process's entry (the
    ``uvms`` console script's ``__main__`` imports it; a test calling it does not), this returns and
    the exit is Python's.
    """
    if os.environ.get("UVMS_DEBUG", "") not in ("", "0"):
        return
    if getattr(sys.modules.get("__main__"), "main", None) is not main:
        return
    main_thread = threading.main_thread()
    if any(t.is_alive() and not t.daemon for t in threading.enumerate() if t is not main_thread):
        return
    processes = sys.modules.get("multiprocessing")
    if processes is not None and processes.active_children():
        return
    import atexit

    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # a closed pipe: nothing more to say
            stream.flush()
    os._exit(code)


MIN_ADDRESS_SPACE_MB = 1300
"""The smallest address-space limit (``ulimit -v``) a command is started under [MB]; a setting.

Measured on Linux x86-64, 2 cores (numba 0.68, pyarrow 26, scipy 1.17 with its OpenBLAS 0.3.30),
warm compile cache, 2 s runs: planar ``simulate``, ``compare`` and ``sweep`` finish from 800 MB;
a spatial ``sweep`` (Numba's parallel batch: a thread per core, each with its stack and malloc
arena) fails at 800 MB (one line, or an abort from C++, exit 134), at 900 MB (a segmentation
fault, exit 139), at 1000 MB ("Failed to launch worker thread", one line), and finishes at 1200 MB;
a spatial ``simulate`` hung once in two at 900 MB. Hence 1200 MB and a margin of 100 MB.

Under it, nothing can promise one line. Lower down: under 300 MB llvmlite cannot map its library;
under 500 MB LLVM or Arrow abort from C++ (``std::bad_alloc``); at 650-700 MB glibc aborts
("cannot allocate memory for thread-local data", exit 127) or the command **hangs**: the 700 MB
hang of a planar sweep is OpenBLAS (py-spy of the hung process: the kernel thread, loading its
first kernel from the cache, imports ``scipy.linalg`` for Numba's BLAS, whose OpenBLAS starts its
thread pool and allocates a buffer per thread; ``blas_memory_alloc`` retries a failed allocation in
``do { ... } while (map_address == -1)``, forever, OpenBLAS issue 5289). Below this limit (or
``UVMS_MIN_ADDRESS_SPACE``, in MB; 0 turns the check off) the command is refused in one line
before any work.
"""


def _address_space_problem() -> str | None:
    """The one line refusing a too small ``ulimit -v`` (:data:`MIN_ADDRESS_SPACE_MB`), or None."""
    import resource

    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    text = os.environ.get("UVMS_MIN_ADDRESS_SPACE", "")
    try:
        least = float(text) if text else float(MIN_ADDRESS_SPACE_MB)
    except ValueError:
        return f"UVMS_MIN_ADDRESS_SPACE = {text!r}: must be a number of MB (0 turns the check off)"
    if soft == resource.RLIM_INFINITY or least <= 0 or soft >= least * 2**20:
        return None
    return (
        f"the address-space limit (ulimit -v) is {soft / 2**20:.0f} MB, under the {least:g} MB that "
        "uvms needs to load and run Numba, LLVM, OpenBLAS and pyarrow (below it they abort, crash or "
        "hang without a word); raise it, "
        "or set UVMS_MIN_ADDRESS_SPACE (MB) to try anyway"
    )


def main() -> None:
    """Load and run the command line; a Ctrl-C that escapes it is one ``error:`` line."""
    problem = _address_space_problem()
    if problem is not None:
        sys.stderr.write(f"error: {problem}\n")
        raise SystemExit(1)
    try:
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, _sigint)
            sys.unraisablehook = _unraisable
        from uvms.cli import app

        app()
    except KeyboardInterrupt:
        sys.stderr.write(BEFORE)
        _leave_now(INTERRUPTED)
        raise SystemExit(INTERRUPTED) from None
    except (MemoryError, ImportError, SystemError) as exc:  # a library that cannot load (ulimit -v)
        if os.environ.get("UVMS_DEBUG", "") not in ("", "0"):
            raise
        sys.stderr.write(
            f"error: a library could not load ({type(exc).__name__}: {' '.join(str(exc).split())}); "
            "out of memory (ulimit -v)? UVMS_DEBUG=1 shows the traceback\n"
        )
        raise SystemExit(1) from None
    except (OSError, RuntimeError) as exc:
        if os.environ.get("UVMS_DEBUG", "") not in ("", "0"):
            raise
        if _interrupted(exc):  # a Ctrl-C that a library wrapped in its own error
            sys.stderr.write(WRAPPED)
            _leave_now(INTERRUPTED)
            raise SystemExit(INTERRUPTED) from None
        if isinstance(exc, OSError) and "shared object" in str(exc):  # llvmlite's, mapped short
            sys.stderr.write(
                f"error: a library could not load ({' '.join(str(exc).split())[:200]}); out of memory "
                "(ulimit -v)? UVMS_DEBUG=1 shows the traceback\n"
            )
            raise SystemExit(1) from None
        if not _out_of_memory(exc):
            raise
        sys.stderr.write(
            f"error: out of memory ({type(exc).__name__}: {' '.join(str(exc).split())}; ulimit -v?); "
            "what was written is whole (each file with its checksum); UVMS_DEBUG=1 shows the traceback\n"
        )
        raise SystemExit(1) from None
    except SystemExit as exc:
        # typer turns a Ctrl-C while it parses the options into a silent exit 130 (typer.Exit
        # raised from the KeyboardInterrupt); the commands' own exits 130 come after their line.
        if exc.code == INTERRUPTED and isinstance(
            getattr(exc.__context__, "__cause__", None), KeyboardInterrupt
        ):
            sys.stderr.write(BEFORE)
        if exc.code == INTERRUPTED:
            _leave_now(INTERRUPTED)
        raise
