"""Ctrl-C for compiled kernels: run the kernel in a worker thread and raise its stop flag on SIGINT.

A compiled kernel (Numba, ``nogil``) does not see Python's ``KeyboardInterrupt`` while it runs.
:func:`call_interruptibly` runs it in a thread and waits in short slices, so that the main thread
takes the interrupt, sets ``stop[0] = 1`` and waits for the kernel to notice (it looks every
about ``STOP_POLL`` integration steps, a few milliseconds) and return what it computed.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

__all__ = ["STOP_POLL", "call_interruptibly", "stop_flag"]

STOP_POLL = 1024
"""Integration steps between two looks at the stop flag (about two milliseconds of work); the
closed-loop kernel looks at the start of a control period, so at least once a period."""

T = TypeVar("T")


def stop_flag() -> npt.NDArray[np.int64]:
    """A fresh, lowered stop flag for a kernel."""
    return np.zeros(1, dtype=np.int64)


def call_interruptibly(kernel: Callable[..., T], stop: npt.NDArray[np.int64], *args: Any) -> tuple[T, bool]:
    """``kernel(*args, stop)`` run to its end, and whether Ctrl-C asked it to stop early.

    Without an interrupt this is just the call. An exception in the kernel is raised here.
    """
    box: list[T] = []
    errors: list[BaseException] = []
    done = threading.Event()

    def target() -> None:
        try:
            box.append(kernel(*args, stop))
        except BaseException as exc:  # handed over to the caller's thread
            errors.append(exc)
        finally:
            done.set()

    # An interrupted Thread.join can leave the thread looking finished while it runs: wait on an
    # event that the worker sets itself instead.
    threading.Thread(target=target, name="uvms-kernel", daemon=True).start()
    interrupted = False
    while not done.is_set():
        try:
            done.wait(0.05)
        except KeyboardInterrupt:
            stop[0] = 1
            interrupted = True
    if errors:
        raise errors[0]
    return box[0], interrupted
