"""The general sweep's figures under their old names: they are :mod:`uvms.plots.sweep`'s (one of each).

``write_spatial_figures`` is :func:`uvms.plots.sweep.write_sweep_figures`, which picks the figures
by the measures the sweep has; ``spatial_band`` is :func:`uvms.plots.sweep.rms_band`.
"""

from uvms.plots.sweep import MEASURE_PANELS as PANELS
from uvms.plots.sweep import direction_polar
from uvms.plots.sweep import rms_band as spatial_band
from uvms.plots.sweep import write_sweep_figures as write_spatial_figures
from uvms.sweeps.store import is_spatial_sweep

__all__ = ["PANELS", "direction_polar", "is_spatial_sweep", "spatial_band", "write_spatial_figures"]
