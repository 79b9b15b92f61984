"""One self-contained HTML page of a comparison's results, and of a sweep's if there is one.

``write_report("out")`` reads what ``uvms compare --out out`` wrote (``table1.json``, ``fig3.png``,
``fig4.png`` and one ``run.json`` per label; or the single run of ``uvms simulate --out``), through
:mod:`uvms.io`, and writes ``out/report.html``: Table 1 with the paper's numbers, ours and the ratio
ours / paper in every cell, the figures, the runs' seeds and gains, the scenario and the package
versions. A sweep (``uvms sweep --out DIR`` and ``uvms plot DIR``) given as ``sweep_dir`` adds its
figures and its summary (:func:`uvms.sweeps.summary.summarise`, as ``uvms sweep`` prints it); no
sweep is included unless given. Every figure is embedded only if its run-set fingerprint
(:mod:`uvms.plots.fingerprint`) is that of the runs of its table; :func:`left_out` says which are not.

The page is rendered from a Jinja2 template (``templates/report.html.j2``, autoescaped; see
:mod:`uvms.report.page`). It needs nothing but itself: the figures are embedded as PNG data URIs,
the style sheet is inline, there is no web font and no link to anything outside the file, so it
opens offline and can be mailed or archived as one file. It has no script unless spatial motions
are given (``spatial``): each adds an interactive 3-D view (:mod:`uvms.report.view3d`), a canvas
drawn by a small inline script.
"""

from uvms.report.page import REPORT_NAME, SCENARIO_UNITS, build_report, find_sweep, left_out, write_report

__all__ = ["REPORT_NAME", "SCENARIO_UNITS", "build_report", "find_sweep", "left_out", "write_report"]
