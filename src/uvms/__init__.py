"""uvms: simulation of underwater vehicle-manipulator systems and their robust controllers."""

from uvms.model import PlanarUVMS, TaskSpace
from uvms.params import ArmParams, LinkParams, UVMSParams, VehicleParams, WaterParams
from uvms.sweeps import sweep

__version__ = "0.1.0"

__all__ = [
    "ArmParams",
    "LinkParams",
    "PlanarUVMS",
    "TaskSpace",
    "UVMSParams",
    "VehicleParams",
    "WaterParams",
    "__version__",
    "sweep",
]
