"""Exceptions of the package."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt


class SimulationDiverged(RuntimeError):
    """A simulation met a non-finite or out-of-bounds state and stopped.

    Attributes
    ----------
    time
        Simulated time [s] of the last finite state.
    q, dq
        That state (generalised positions and velocities).
    result
        What was computed up to then (the log so far), so that nothing is lost.
    """

    def __init__(
        self, time: float, q: npt.NDArray[np.float64], dq: npt.NDArray[np.float64], result: Any
    ) -> None:
        self.time = float(time)
        self.q = np.array(q)
        self.dq = np.array(dq)
        self.result = result
        super().__init__(
            f"simulation diverged at t = {self.time:.6g} s; last finite state "
            f"q = {np.array2string(self.q, precision=6)}, dq = {np.array2string(self.dq, precision=6)}"
        )


class SimulationInterrupted(KeyboardInterrupt):
    """A simulation was stopped by Ctrl-C (SIGINT) and ended early, keeping what it had computed.

    A ``KeyboardInterrupt``, so that code which does not know it still stops.

    Attributes
    ----------
    time
        Simulated time [s] reached.
    result
        What was computed up to then (the log so far).
    finished
        Runs that had finished before it (for commands that run several), in order.
    """

    def __init__(self, time: float, result: Any, finished: tuple[Any, ...] = ()) -> None:
        self.time = float(time)
        self.result = result
        self.finished = finished
        super().__init__(f"interrupted at t = {self.time:.6g} s")


class CommandError(ValueError):
    """A controller in Python gave a command the loop cannot apply (wrong shape, NaN, inf): the run stopped.

    Attributes
    ----------
    time
        Simulated time [s] of the period whose command it was.
    period
        That control period's index.
    result
        What was computed up to then (:class:`uvms.simulation.simulator.Simulator`), so that nothing is lost.
    """

    def __init__(self, message: str, *, time: float, period: int, result: Any) -> None:
        self.time = float(time)
        self.period = int(period)
        self.result = result
        super().__init__(message)
