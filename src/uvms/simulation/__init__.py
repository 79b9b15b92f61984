"""Time integration: the compiled RK4 step and the simulation loops built on it."""

from uvms.simulation.passive import PassiveResult, release

__all__ = ["PassiveResult", "release"]
