"""What a sweep can vary: :class:`SweepField`, a field's meaning, axis label, unit and display factor.

The planar scenario's fields are :data:`uvms.sweeps.spec.FIELDS`, the spatial scenario's
:data:`uvms.sweeps.spatial.SPATIAL_FIELDS`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from uvms import fields

__all__ = ["SweepField", "sweep_field"]


@dataclass(frozen=True)
class SweepField:
    """A field a sweep can vary: what it means, and its axis label, unit and display factor."""

    name: str
    help: str
    """What the field means (for ``--help`` and error messages)."""
    label: str
    """Axis label without the unit, e.g. ``switching gain K``."""
    unit: str
    """Unit of the displayed value (after ``scale``)."""
    scale: float = 1.0
    """Display factor: the uncertainty fraction is shown in % (the paper's Fig. 5)."""
    shortcut: bool = True
    """Whether the command line has an option of its own for it (``--K``); all fields work with ``--grid``."""

    @property
    def axis(self) -> str:
        """The axis label with its unit: ``switching gain K [m/s²]``."""
        return f"{self.label} [{self.unit}]"


def sweep_field(name: str, cls: type, setting: str, label: str, note: str = "", **kw: Any) -> SweepField:
    """A sweep field that sets (or scales) ``cls.setting``: its unit and text from the description.

    The help is the setting's own sentence, or ``label`` + ``note`` with the setting's unit.
    """
    own = fields.unit(cls, setting).split(",")[0]
    unit = kw.pop("unit", own)
    value_unit = kw.pop("value_unit", own)
    text = f"{label[0].upper()}{label[1:]}{note} [{value_unit}]" if note else fields.doc_text(cls, setting)
    return SweepField(name, text.rstrip("."), label, unit, **kw)
