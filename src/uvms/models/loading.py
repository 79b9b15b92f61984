"""Reading a machine from a file: a TOML model file or a URDF, wherever a model file is accepted."""

from __future__ import annotations

from pathlib import Path

from uvms.models.files import load_toml
from uvms.models.spec import ModelError, ModelSpec
from uvms.models.urdf import from_urdf

__all__ = ["URDF_SUFFIXES", "load_file"]

URDF_SUFFIXES = (".urdf",)
"""File names read as URDF (:func:`uvms.models.from_urdf`) wherever a model file is accepted."""


def load_file(path: str | Path, hydro: str | Path | None = None) -> ModelSpec:
    """Read, validate and build the model file ``path``: TOML, or a URDF (``*.urdf``).

    A URDF is read by :func:`uvms.models.from_urdf` with the water terms of ``hydro`` (None: in
    vacuum) and its own frame convention (FLU unless it says ``<uvms frame="frd"/>``); ``hydro``
    goes with a URDF alone (a model file holds its water terms).

    Raises
    ------
    ModelError
        With every problem, one line each, naming the file and the field.
    """
    path = Path(path)
    if path.suffix.lower() in URDF_SUFFIXES:
        return from_urdf(path, hydro)
    if hydro is not None:
        raise ModelError(
            [
                f"{hydro}: a hydro file goes with a URDF; {path} is a model file (TOML), "
                "which holds its water terms"
            ]
        )
    return load_toml(path)
