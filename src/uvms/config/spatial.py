"""The general scenario file (:mod:`uvms.config.general`) under its old names, for old scripts."""

from uvms.config.general import GeneralConfig as SpatialConfig
from uvms.config.general import default_general_config as default_spatial_config
from uvms.config.general import general_file_type as spatial_file_type
from uvms.config.general import general_from_dict as spatial_from_dict
from uvms.config.general import general_to_dict as spatial_to_dict
from uvms.config.general import load_general as load_spatial
from uvms.config.general import loads_general as loads_spatial

__all__ = [
    "SpatialConfig",
    "default_spatial_config",
    "load_spatial",
    "loads_spatial",
    "spatial_file_type",
    "spatial_from_dict",
    "spatial_to_dict",
]
