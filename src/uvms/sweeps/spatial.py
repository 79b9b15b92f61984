"""Former home of the spatial scenario's sweep fields and base: thin aliases of the one sweep path.

The fields are one table for every scenario (:data:`uvms.sweeps.fields.SWEEP_FIELDS`);
:data:`SPATIAL_FIELDS` is its view of the fields that apply to :func:`uvms.scenario.spatial`. The
base is :mod:`uvms.sweeps.base`'s, the gains and rows :mod:`uvms.sweeps.loops`'.
"""

from __future__ import annotations

from uvms.sweeps.base import CONFIG_KEYS, SPATIAL_NOISE, spatial_base, spatial_plain_config
from uvms.sweeps.loops import spatial_gains, spatial_gamma, spatial_observer_gain, spatial_row
from uvms.sweeps.spec import SPATIAL_FIELDS

__all__ = [
    "CONFIG_KEYS",
    "SPATIAL_FIELDS",
    "SPATIAL_NOISE",
    "spatial_base",
    "spatial_gains",
    "spatial_gamma",
    "spatial_observer_gain",
    "spatial_plain_config",
    "spatial_row",
]
