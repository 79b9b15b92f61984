"""The one report page (:mod:`uvms.report.page`) under the spatial page's old names, for old scripts.

``compare_dir`` None is a page of the sweep alone, as before.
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
    """:func:`~uvms.report.page.build_report` of a comparison and a sweep (None: the sweep alone)."""
    return build_report(*_folders(compare_dir, sweep_dir))


def write_spatial_report(
    compare_dir: Folder | None, sweep_dir: Folder | None = None, path: Folder | None = None
) -> Path:
    """:func:`~uvms.report.page.write_report` of a comparison and a sweep (None: the sweep alone)."""
    return write_report(*_folders(compare_dir, sweep_dir), path)


def _folders(compare_dir: Folder | None, sweep_dir: Folder | None) -> tuple[Folder, Folder | None]:
    if compare_dir is not None:
        return compare_dir, sweep_dir
    if sweep_dir is None:
        raise ValueError("give a comparison's folder, a sweep's, or both")
    return sweep_dir, None
