"""The report package's templates and how its pages are written: shared by every page it makes.

:func:`template` loads a template of the package's ``templates`` folder (autoescaped, undefined
names refused); :func:`write_page` writes a page atomically. Used by the report
(:mod:`uvms.report.page`), the leaderboard and the 3-D view (:mod:`uvms.report.view3d`).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import jinja2

from uvms.atomic import atomic_write

__all__ = ["template", "write_page"]


def write_page(target: Path, text: str) -> Path:
    """Write a page's ``text`` at ``target`` atomically (a temporary file beside it, then a rename)."""

    def write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    atomic_write(target, write)
    return target


@cache
def template(name: str) -> jinja2.Template:
    """The package's template ``name`` (in ``templates``): autoescaped, undefined names refused."""
    environment = jinja2.Environment(
        loader=jinja2.PackageLoader("uvms.report", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    return environment.get_template(name)
