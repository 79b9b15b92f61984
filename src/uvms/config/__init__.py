"""Scenario files: the whole configuration of a run in one TOML file, validated once at the edge.

A file has four parts, each one of the frozen dataclasses (the single description of every
setting, :mod:`uvms.fields`)::

    [scenario]        uvms.scenario.Scenario (current, disturbance, noise, uncertainty, path, ...)
    [params]          uvms.params.UVMSParams (the true plant)
    [gains.csmc]      one table per controller of uvms.controllers.REGISTRY ([gains.ntsmc], ...)
    [observer.do]     one table per observer of uvms.observers.OBSERVERS with gains

:func:`load_file` validates the file through pydantic over those dataclasses before any work,
reports every problem at once in a :class:`ConfigError` (one line each: the file, the field path
such as ``scenario.noise.std[2]``, the value, what is allowed) and builds a :class:`Config`.
:func:`to_toml` writes one back (``load_file`` of it gives an equal ``Config``).

That is the **paper-planar** form of the one scenario file. Its **general** form (its
``[scenario]`` names the machine, ``model = NAME|FILE``) holds a
:class:`~uvms.scenario.GeneralScenario`, the gains per task axis and the observer's Γ instead
(:class:`GeneralConfig`, :mod:`uvms.config.general`). :func:`load` reads either form, told apart by
one rule (:func:`uvms.config.files.form_of`; a file mixing the two is refused in one line naming
the keys); :func:`load_file` and :func:`load_general` are the same call wanting one form. The
general form's old names (``SpatialConfig``, ``load_spatial``, ``spatial_template``, ...) stay as
aliases (:mod:`uvms.config.spatial`).
"""

from uvms.config import convert
from uvms.config.entry import load, load_text
from uvms.config.files import scenario_kind
from uvms.config.general import (
    GeneralConfig,
    default_general_config,
    general_from_dict,
    general_to_dict,
    load_general,
    loads_general,
)
from uvms.config.loader import Config, ConfigError, default_config, from_dict, load_file, loads, to_dict
from uvms.config.spatial import (
    SpatialConfig,
    default_spatial_config,
    load_spatial,
    loads_spatial,
    spatial_from_dict,
    spatial_to_dict,
)
from uvms.config.template import field_table, general_template, planar_template, spatial_template, to_toml

template = convert.template
"""The file ``uvms scenario new`` writes (:func:`uvms.config.convert.template`). Bound after the import of
the submodule :mod:`uvms.config.template`, which would otherwise take the name."""

__all__ = [
    "Config",
    "ConfigError",
    "GeneralConfig",
    "SpatialConfig",
    "default_config",
    "default_general_config",
    "default_spatial_config",
    "field_table",
    "from_dict",
    "general_from_dict",
    "general_template",
    "general_to_dict",
    "load",
    "load_file",
    "load_general",
    "load_spatial",
    "load_text",
    "loads",
    "loads_general",
    "loads_spatial",
    "planar_template",
    "scenario_kind",
    "spatial_from_dict",
    "spatial_template",
    "spatial_to_dict",
    "template",
    "to_dict",
    "to_toml",
]
