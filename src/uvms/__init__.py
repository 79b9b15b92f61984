"""uvms: simulation of underwater vehicle-manipulator systems and their robust controllers.

The public names load on first use (PEP 562), so that ``import uvms`` and ``uvms --help`` do not
pay for Numba, pandas or pyarrow: ``uvms.PlanarUVMS`` imports the model when it is first asked for.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_PUBLIC: dict[str, str] = {
    "ArmParams": "uvms.params",
    "LinkParams": "uvms.params",
    "UVMSParams": "uvms.params",
    "VehicleParams": "uvms.params",
    "WaterParams": "uvms.params",
    "Multibody": "uvms.model.multibody",
    "PlanarUVMS": "uvms.model",
    "Simulator": "uvms.simulation.simulator",
    "TaskSpace": "uvms.model",
    "simulate": "uvms.simulation.simulator",
    "sweep": "uvms.sweeps",
    "tune": "uvms.tune",
}
"""Each public name and the module that defines it."""

__all__ = [
    "ArmParams",
    "LinkParams",
    "Multibody",
    "PlanarUVMS",
    "Simulator",
    "TaskSpace",
    "UVMSParams",
    "VehicleParams",
    "WaterParams",
    "__version__",
    "simulate",
    "sweep",
    "tune",
]

if TYPE_CHECKING:
    from uvms.model import PlanarUVMS, TaskSpace
    from uvms.model.multibody import Multibody
    from uvms.params import ArmParams, LinkParams, UVMSParams, VehicleParams, WaterParams
    from uvms.simulation.simulator import Simulator, simulate
    from uvms.sweeps import sweep
    from uvms.tune import tune


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        value = getattr(importlib.import_module(_PUBLIC[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'uvms' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_PUBLIC))
