"""The paper's figures: results in, a :class:`matplotlib.figure.Figure` out.

``fig3(results)`` (positions and errors against time), ``fig4(results)`` (the x–y plane with the
UVMS drawn) and ``save(fig, "out/fig3")`` (PNG and SVG, written atomically). The figures use the
object-oriented matplotlib API only: no pyplot state, no backend to choose, nothing shown.
"""

from uvms.plots.fig3 import fig3
from uvms.plots.fig4 import fig4
from uvms.plots.style import save
from uvms.plots.sweep import SweepData, fig5, load_sweep, rms_band, write_sweep_figures

__all__ = ["SweepData", "fig3", "fig4", "fig5", "load_sweep", "rms_band", "save", "write_sweep_figures"]
