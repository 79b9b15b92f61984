"""The one description of every setting: type, unit, default, rule, help text and source.

A setting is a field of a frozen dataclass, annotated once::

    mass: Annotated[float, POSITIVE, Doc("Rigid-body mass m", "kg", "ODIN dynamics file")] = 98.0

- the type and the default are the dataclass field's;
- the **rule** is a :class:`Shape` (one per shape of value: :class:`Number`, :class:`Vector`,
  :class:`PerAxis`, :class:`PerJoint`, :class:`OddInteger`, :class:`OneOf`, :class:`Flag`, :class:`NumberMap`,
  :class:`Optional`); a field typed by another dataclass, or a tuple of them, is a table (one marked
  ``Optional()``, without a shape, a table that may be left out: ``None``);
- the **text, unit and source** are a :class:`Doc`.

Everything else is read from there: :func:`check` validates a dataclass on construction (its
``__post_init__`` calls it), :func:`from_dict` and :func:`file_validator` validate plain data through
pydantic with the same rules (so a constructor and a file give the same message for the same bad
value), :func:`to_dict` writes the plain form back, :func:`units` and :func:`help_text` feed the
report and the command line, :func:`settings` walks the description for the file template and docs.

Modules: :mod:`~uvms.fields.messages` (how problems are worded), :mod:`~uvms.fields.shapes` (the
rules), :mod:`~uvms.fields.describe` (:class:`Doc`, :class:`Setting`, :func:`check`, the texts and
units), :mod:`~uvms.fields.plain` (plain data through pydantic). The package sits at the bottom of
uvms: it imports neither numba nor pandas, and pydantic only when plain data is validated.
"""

from uvms.fields.describe import (
    Doc,
    Setting,
    check,
    doc_text,
    help_text,
    real_settings,
    refuse,
    setting,
    settings,
    unit,
    units,
)
from uvms.fields.messages import Invalid, Problem, format_value, key_text, path_text, show, suggest, unknown
from uvms.fields.plain import file_validator, from_dict, keys_at, problems, to_dict, to_plain
from uvms.fields.shapes import (
    FINITE,
    NON_NEGATIVE,
    POSITIVE,
    Flag,
    FrozenMap,
    Number,
    NumberMap,
    OddInteger,
    OneOf,
    Optional,
    PerAxis,
    PerJoint,
    Shape,
    Vector,
    exponent_ratio,
)

__all__ = [
    "FINITE",
    "NON_NEGATIVE",
    "POSITIVE",
    "Doc",
    "Flag",
    "FrozenMap",
    "Invalid",
    "Number",
    "NumberMap",
    "OddInteger",
    "OneOf",
    "Optional",
    "PerAxis",
    "PerJoint",
    "Problem",
    "Setting",
    "Shape",
    "Vector",
    "check",
    "doc_text",
    "exponent_ratio",
    "file_validator",
    "format_value",
    "from_dict",
    "help_text",
    "key_text",
    "keys_at",
    "path_text",
    "problems",
    "real_settings",
    "refuse",
    "setting",
    "settings",
    "show",
    "suggest",
    "to_dict",
    "to_plain",
    "unit",
    "units",
    "unknown",
]
