"""Whether a Ctrl-C has reached the command: one flag, raised by the console script's SIGINT handler.

Python turns SIGINT into ``KeyboardInterrupt`` in the main thread, and code that catches too much
can swallow it: a Ctrl-C that lands while Numba loads a cached kernel on the main thread is lost
there without a word (seen in the fault suite under load: a replay's Ctrl-C 4 s after it took its
folder's lock, and the replay ran to its end). The handler (:func:`uvms._console._sigint`) raises
:data:`ASKED` before it raises ``KeyboardInterrupt``, and the kernels' runner
(:func:`uvms.simulation.interrupt.call_interruptibly`) starts a kernel already stopped once the flag
is up: a swallowed Ctrl-C stops the command at its next kernel instead of being lost. A command
stops on its first Ctrl-C (none runs another kernel after one), so the flag is never lowered.
Outside the console script (a user's Python, the tests' in-process CLI) nothing raises it.
"""

from __future__ import annotations

import threading

__all__ = ["ASKED"]

ASKED = threading.Event()
"""Raised once a Ctrl-C (SIGINT) has reached the main thread of the ``uvms`` command."""
