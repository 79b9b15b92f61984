"""Time integration: the compiled RK4 step and the simulation loops built on it.

:class:`Result` is every run's result, on every machine (:mod:`uvms.simulation.result`).
"""

from uvms.simulation.passive import PassiveResult, release
from uvms.simulation.result import Result

__all__ = ["PassiveResult", "Result", "release"]
