"""Analysis of the controllers beyond simulation: closed forms the simulations are checked against."""

from uvms.analysis.finite_time import (
    ntsmc_settling_time,
    reaching_time_bound,
    settling_time,
    settling_time_integral,
    surface_velocity,
)

__all__ = [
    "ntsmc_settling_time",
    "reaching_time_bound",
    "settling_time",
    "settling_time_integral",
    "surface_velocity",
]
