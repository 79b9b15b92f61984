"""Parameter identification from logs: fit a machine's numbers to its measured base attitude.

A machine's numbers are named by paths (:mod:`uvms.identify.parameters`), each log is replayed with
its joints prescribed (:mod:`uvms.identify.residuals`, on :func:`uvms.simulation.prescribed.replay`)
and :func:`identify` fits them by bounded least squares on the training logs, with their
uncertainty, and reports the held-out logs' errors (:mod:`uvms.identify.fit`). ``uvms identify``
is the same call from the command line. See ``docs/identify.md``.
"""

from uvms.identify.fit import Identification, check_split, identify, read_identification
from uvms.identify.logs import AttitudeLog, read_attitude_log
from uvms.identify.parameters import (
    FunctionSpace,
    Parameter,
    ParameterError,
    ParameterSpace,
    SpecSpace,
    parse_parameter,
)
from uvms.identify.residuals import LogErrors, LogRun, ReplaySettings, errors, run_log

__all__ = [
    "AttitudeLog",
    "FunctionSpace",
    "Identification",
    "LogErrors",
    "LogRun",
    "Parameter",
    "ParameterError",
    "ParameterSpace",
    "ReplaySettings",
    "SpecSpace",
    "check_split",
    "errors",
    "identify",
    "parse_parameter",
    "read_attitude_log",
    "read_identification",
    "run_log",
]
