"""The report of a general-loop ("spatial") comparison or sweep: the one page's, under its old names.

There is one report page for every machine (:mod:`uvms.report.page`); these names are kept for
scripts written against the spatial page. ``compare_dir`` None is a sweep alone, as before.
"""

from __future__ import annotations

import os
from pathlib import Path

from uvms.io import SPATIAL_FILE
from uvms.report.page import build_report, write_report

__all__ = ["build_spatial_report", "is_spatial_comparison", "write_spatial_report"]

Folder = str | os.PathLike[str]


def is_spatial_comparison(directory: Folder) -> bool:
    """Whether ``directory`` holds a comparison of the general loop (its ``spatial.json``)."""
    return (Path(directory) / SPATIAL_FILE).is_file()


def build_spatial_report(compare_dir: Folder | None, sweep_dir: Folder | None = None) -> str:
    """:func:`uvms.report.page.build_report` of a comparison (None: the sweep alone) and a sweep."""
    if compare_dir is None:
        return build_report(_given(sweep_dir))
    return build_report(compare_dir, sweep_dir)


def write_spatial_report(
    compare_dir: Folder | None, sweep_dir: Folder | None = None, path: Folder | None = None
) -> Path:
    """:func:`uvms.report.page.write_report` of a comparison (None: the sweep alone) and a sweep."""
    if compare_dir is None:
        return write_report(_given(sweep_dir), None, path)
    return write_report(compare_dir, sweep_dir, path)


def _given(sweep_dir: Folder | None) -> Folder:
    if sweep_dir is None:
        raise ValueError("give a comparison's folder, a sweep's, or both")
    return sweep_dir
