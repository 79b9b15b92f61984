"""Scenario files: the whole configuration of a run in one TOML file, validated once at the edge.

A file has four parts, mirroring the frozen dataclasses field by field::

    [scenario]        uvms.scenario.Scenario (current, disturbance, noise, uncertainty, path, ...)
    [params]          uvms.params.UVMSParams (the true plant)
    [gains.csmc]      uvms.controllers.CSMCGains (and [gains.ntsmc], [gains.nftsmc])
    [observer.do]     uvms.observers.DOGains

:func:`load_file` checks the file against the schema (:mod:`uvms.config.schema`) before any work,
reports every problem at once in a :class:`ConfigError` (one line each: the file, the field path
such as ``scenario.noise.std[2]``, the value, what is allowed) and builds a :class:`Config`.
:func:`to_toml` writes one back (``load_file`` of it gives an equal ``Config``).
"""

from uvms.config.loader import Config, ConfigError, default_config, from_dict, load_file, loads, to_dict
from uvms.config.toml import template, to_toml

__all__ = [
    "Config",
    "ConfigError",
    "default_config",
    "from_dict",
    "load_file",
    "loads",
    "template",
    "to_dict",
    "to_toml",
]
