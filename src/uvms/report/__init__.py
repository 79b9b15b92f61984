"""One self-contained HTML page of results, for every machine: a comparison, a run, a sweep, a study.

``write_report("out")`` reads what ``uvms compare --out out`` wrote, for the paper's loop
(``table1.json``, ``fig3.png``, ``fig4.png``) or the general one (``uvms compare --scenario spatial
--out out``: ``spatial.json``, ``spatial.png``), with one ``run.json`` per label; or the single run
of ``uvms simulate --out``; or a sweep's folder alone. It reads them through :mod:`uvms.io` and
writes ``out/report.html``, whose sections come from what the results hold
(:mod:`uvms.report.page`): Table 1 where the rows have the paper's numbers, a column per metric any
run has, the figures, a 3-D view per run of a free- or fixed-base machine, the runs' seeds and
gains, the scenario and the package versions. A sweep of either loop (``uvms sweep --out DIR`` and
``uvms plot DIR``) given as ``sweep_dir`` adds its summary (:func:`uvms.sweeps.summary.summarise`,
as ``uvms sweep`` prints it) and its figures; no sweep is included unless given. Every figure is
embedded only if its run-set fingerprint (:mod:`uvms.plots.fingerprint`) is that of the runs of
its table; :func:`left_out` says which are not, and :func:`publish` returns them with the page's other warning
(a sweep of another machine than the runs').

The page is rendered from a Jinja2 template (``templates/report.html.j2``, autoescaped). It needs
nothing but itself: the figures are embedded as PNG data URIs, the style sheet is inline, there is
no web font and no link to anything outside the file, so it opens offline and can be mailed or
archived as one file. It has no script unless it shows a 3-D view (:mod:`uvms.report.view3d`), a
canvas drawn by a small inline script.
"""

from uvms.report.page import (
    REPORT_NAME,
    SCENARIO_UNITS,
    build_report,
    find_sweep,
    left_out,
    publish,
    write_report,
)

__all__ = [
    "REPORT_NAME",
    "SCENARIO_UNITS",
    "build_report",
    "find_sweep",
    "left_out",
    "publish",
    "write_report",
]
