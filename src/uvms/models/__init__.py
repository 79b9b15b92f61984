"""Machines as data: :class:`ModelSpec` (bodies, joints, frames, water), model files and presets."""

from uvms.models.files import PRESETS, from_dict, loads, preset, to_toml
from uvms.models.loading import load_file
from uvms.models.planar import from_planar_params
from uvms.models.spec import (
    BASE_JOINTS,
    Base,
    Body,
    Cylinder,
    Frame,
    Inertia,
    Joint,
    ModelError,
    ModelSpec,
    Origin,
    Water,
)
from uvms.models.urdf import from_urdf

__all__ = [
    "BASE_JOINTS",
    "PRESETS",
    "Base",
    "Body",
    "Cylinder",
    "Frame",
    "Inertia",
    "Joint",
    "ModelError",
    "ModelSpec",
    "Origin",
    "Water",
    "from_dict",
    "from_planar_params",
    "from_urdf",
    "load_file",
    "loads",
    "preset",
    "to_toml",
]
