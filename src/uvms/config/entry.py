"""The one entry point of scenario files: :func:`load` reads a file of either form and builds it.

The form is told by one rule (:func:`uvms.config.files.form_of`: a ``[scenario]`` that names its
``model`` is the general form, a top-level ``[params]`` the paper-planar one, a file with both is
refused in one line naming the keys) and built by its form's builder:
:func:`uvms.config.general.build_general` (a :class:`~uvms.config.GeneralConfig`) or
:func:`uvms.config.loader.build_planar` (a :class:`~uvms.config.Config`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, Literal, overload

from uvms.config.files import parse, read_text, table_form
from uvms.config.general import GeneralConfig, build_general
from uvms.config.loader import Config, build_planar

__all__ = ["BUILDERS", "build", "load", "load_text"]

FormName = Literal["paper-planar", "general"]

BUILDERS: dict[str, Callable[[Mapping[str, Any], str, Path | None], Config | GeneralConfig]] = {
    "general": build_general,
    "paper-planar": lambda data, source, folder: build_planar(data, source),
}
"""Each form's builder, ``(data, source, folder) → configuration`` (:data:`uvms.config.files.FORMS`)."""


def build(
    data: Any, source: str = "<config>", folder: Path | None = None, want: FormName | None = None
) -> Config | GeneralConfig:
    """Validate the plain data of a scenario file and build its configuration (its form's).

    ``folder``: where a relative model file path is read from (the file's folder); ``want``: the
    form wanted, a file of the other refused (:func:`form_of`).

    Raises
    ------
    ConfigError
        With every problem, one line each, prefixed by ``source``.
    """
    return BUILDERS[table_form(data, source, want)](data, source, folder)


@overload
def load_text(text: str, source: str, folder: Path | None, want: Literal["paper-planar"]) -> Config: ...
@overload
def load_text(text: str, source: str, folder: Path | None, want: Literal["general"]) -> GeneralConfig: ...
@overload
def load_text(
    text: str, source: str = ..., folder: Path | None = ..., want: None = ...
) -> Config | GeneralConfig: ...
def load_text(
    text: str, source: str = "<string>", folder: Path | None = None, want: FormName | None = None
) -> Config | GeneralConfig:
    """:func:`build` of the scenario file held in ``text``; ``source`` names it in messages."""
    return build(parse(text, source), source, folder, want)


def load(path: str | Path) -> Config | GeneralConfig:
    """Read, validate and build the scenario file ``path`` (TOML), of either form.

    A relative model file path is read from ``path``'s folder.

    Raises
    ------
    ConfigError
        If the file does not exist, is not valid TOML, mixes the forms or breaks the schema: every
        problem, one line each, naming the file and the field.
    """
    path = Path(path)
    return load_text(read_text(path), str(path), path.parent)
