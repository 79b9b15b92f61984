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
