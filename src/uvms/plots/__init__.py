"""The paper's figures: results in, a :class:`matplotlib.figure.Figure` out.

``fig3(results)`` (positions and errors against time), ``fig4(results)`` (the x–y plane with the
UVMS drawn) and ``save(fig, "out/fig3")`` (PNG and SVG, written atomically). The figures use the
object-oriented matplotlib API only: no pyplot state, no backend to choose, nothing shown.
"""

from uvms.plots.fig3 import fig3
from uvms.plots.fig4 import fig4
from uvms.plots.style import save

__all__ = ["fig3", "fig4", "save"]
