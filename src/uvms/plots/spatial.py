"""The motion views under their old names: :mod:`uvms.plots.views` (2-D or 3-D by the machine's base)."""

from uvms.plots.views import MotionScene as SpatialScene
from uvms.plots.views import animate_motion, box_edges, still

__all__ = ["SpatialScene", "animate_motion", "box_edges", "still"]
