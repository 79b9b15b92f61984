"""Write a configuration as TOML, plain (``uvms scenario show``) or annotated (``uvms scenario new``).

The writer covers what a scenario file holds: tables, arrays of tables, numbers, booleans, strings
and flat arrays. Floats are written with ``repr``, which reads back to the same float.
"""

from __future__ import annotations

import ast
import inspect
import json
import math
import textwrap
from collections.abc import Mapping
from typing import Any

from uvms.config.loader import Config, default_config, to_dict
from uvms.controllers import CSMCGains, NFTSMCGains, NTSMCGains
from uvms.observers import DOGains
from uvms.params import ArmParams, LinkParams, UVMSParams, VehicleParams, WaterParams
from uvms.scenario import KINDS, Actuators, Noise, NullSpace, Scenario, Trajectory

__all__ = ["field_docs", "format_value", "template", "to_toml"]

Path = tuple[str, ...]


def format_value(value: Any) -> str:
    """A TOML value: ``true``, ``3``, ``0.2``, ``"paper"``, ``[1.0, 2.0]``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{_key(str(k))} = {format_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {value!r} as TOML")


def _key(key: str) -> str:
    bare = key and all(c.isascii() and (c.isalnum() or c in "-_") for c in key)
    return key if bare else json.dumps(key)


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, Mapping) for v in value)


def dumps(data: Mapping[str, Any], docs: Mapping[Path, str] | None = None) -> str:
    """``data`` as TOML; with ``docs`` (path → text), each key and table gets a comment above it."""
    lines: list[str] = []
    _table(lines, (), data, docs, header=None)
    return "\n".join(lines).strip("\n") + "\n"


def _comment(lines: list[str], docs: Mapping[Path, str] | None, path: Path) -> None:
    if docs is None:
        return
    text = docs.get(path)
    if text:
        lines.extend(textwrap.wrap(text, 100, initial_indent="# ", subsequent_indent="# "))


def _table(
    lines: list[str],
    path: Path,
    data: Mapping[str, Any],
    docs: Mapping[Path, str] | None,
    header: str | None,
) -> None:
    scalars = {k: v for k, v in data.items() if not isinstance(v, Mapping) and not _is_table_array(v)}
    if header is not None:
        lines.append("")
        _comment(lines, docs, path)
        if scalars or header.startswith("[[") or not data:
            lines.append(header)  # a table with only sub-tables needs no header of its own
    for key, value in scalars.items():
        _comment(lines, docs, (*path, key))
        lines.append(f"{_key(key)} = {format_value(value)}")
    if docs is not None:
        for key, example in OPTIONAL.get(path, {}).items():
            if key not in data:
                _comment(lines, docs, (*path, key))
                lines.append(f"# {key} = {example}")
    for key, value in data.items():
        name = ".".join(_key(p) for p in (*path, key))
        if isinstance(value, Mapping):
            _table(lines, (*path, key), value, docs, f"[{name}]")
        elif _is_table_array(value):
            for i, item in enumerate(value):
                sub_docs = docs if i == 0 else None
                _table(lines, (*path, key), item, sub_docs, f"[[{name}]]")


def to_toml(config: Config, annotate: bool = False) -> str:
    """``config`` as the text of a scenario file; ``annotate`` adds each field's unit and source."""
    return dumps(to_dict(config), field_docs() if annotate else None)


def template() -> str:
    """The annotated template that ``uvms scenario new`` writes: the built-in configuration."""
    header = (
        "# A uvms scenario file: every field of the run except the controller choice and the seed.\n"
        "# Units are SI (m, s, kg, N, rad). Every key is required except the commented-out ones.\n"
        "# Check it with `uvms scenario show FILE`; use it with `uvms simulate --scenario FILE`\n"
        "# (options given on the command line override the file). Reference: docs/scenario-files.md.\n"
    )
    return header + dumps(to_dict(default_config()), field_docs())


OPTIONAL: dict[Path, dict[str, str]] = {
    ("scenario", "null_space"): {"posture": "[0.0, 0.0, 0.0, 0.7853981633974483, -0.7853981633974483]"},
    ("scenario", "actuators"): {"limits": "[150.0, 150.0, 150.0, 150.0, 150.0]"},
}
"""Keys that may be absent (``None``), with an example value for the template."""


def _attribute_docs(cls: type) -> dict[str, str]:
    """The docstrings written under the fields of a dataclass (read from its source)."""
    try:
        source = textwrap.dedent(inspect.getsource(cls))
    except (OSError, TypeError):  # pragma: no cover - no source (a frozen install)
        return {}
    body = ast.parse(source).body[0]
    out: dict[str, str] = {}
    if not isinstance(body, ast.ClassDef):  # pragma: no cover
        return out
    for a, b in zip(body.body, body.body[1:], strict=False):
        if (
            isinstance(a, ast.AnnAssign)
            and isinstance(a.target, ast.Name)
            and isinstance(b, ast.Expr)
            and isinstance(b.value, ast.Constant)
            and isinstance(b.value.value, str)
        ):
            out[a.target.id] = " ".join(b.value.value.split())
    return out


def _class_doc(cls: type) -> str:
    doc = inspect.getdoc(cls) or ""
    return " ".join(doc.split("\n\n")[0].split())


_TRAJECTORY = {
    "paper": "x_d = x0 - A cos(omega t), y_d = y0 + B sin^2(omega t) [m, m, m, m, rad/s]",
    "circle": "x_d = cx - r + r cos(omega t), y_d = cy + r sin(omega t) [m, m, m, rad/s]",
    "figure8": "x_d = cx + a sin(omega t), y_d = cy + b sin(omega t) cos(omega t) [m, m, m, m, rad/s]",
}


def field_docs() -> dict[Path, str]:
    """Path in the file → what the field is, with its unit and source (from the dataclasses)."""
    tables: dict[Path, type] = {
        ("scenario",): Scenario,
        ("scenario", "noise"): Noise,
        ("scenario", "trajectory"): Trajectory,
        ("scenario", "null_space"): NullSpace,
        ("scenario", "actuators"): Actuators,
        ("params",): UVMSParams,
        ("params", "vehicle"): VehicleParams,
        ("params", "arm"): ArmParams,
        ("params", "arm", "links"): LinkParams,
        ("params", "water"): WaterParams,
        ("gains", "csmc"): CSMCGains,
        ("gains", "ntsmc"): NTSMCGains,
        ("gains", "nftsmc"): NFTSMCGains,
        ("observer", "do"): DOGains,
    }
    docs: dict[Path, str] = {}
    for path, cls in tables.items():
        docs[path] = _class_doc(cls)
        for name, text in _attribute_docs(cls).items():
            docs[(*path, name)] = text
    kinds = "; ".join(f"{k}: {v}" for k, v in _TRAJECTORY.items())
    docs.update(
        {
            ("scenario",): "The working condition (uvms.scenario.Scenario); the defaults are the paper's "
            "uncertain working condition, Section 4 (uvms.scenario.paper()).",
            ("params",): "The true plant (uvms.params.UVMSParams); defaults: the substitute parameter set "
            "of substitute-parameters.md. The controller's model is these, perturbed by "
            "scenario.uncertainty.",
            ("params", "arm", "base_offset"): "Position (x, y) of the first joint in the vehicle body "
            "frame [m]; default (0.30, 0): just outside the hull.",
            ("params", "arm", "links"): "The two links of the planar arm, base first (one [[params.arm."
            "links]] table each): " + _class_doc(LinkParams),
            ("scenario", "trajectory", "kind"): f"One of {', '.join(KINDS)}. {kinds}.",
            ("scenario", "trajectory", "params"): "Parameters of the kind (SI units, rad/s); a missing one "
            "takes the kind's default.",
            ("scenario", "null_space", "mode"): "none (tau_0 = 0), damping, or damping+posture.",
            ("scenario", "null_space", "posture"): "Reference q (x, y, psi, theta1, theta2) of the posture "
            "term [m, m, rad, rad, rad]; leave it out for the initial state.",
            ("scenario", "actuators", "limits"): "Largest |tau_i| [N, N, N m, N m, N m]; leave it out for "
            "unlimited (the paper). UWSim's thrusters: about 150 N.",
            ("gains",): "Gains of each controller, per task axis (x, y): a list of 2 numbers, or one "
            "number for both axes.",
            ("observer",): "The disturbance observer of the paper (eq. 17-20), used by labels ending in +do.",
            ("scenario", "noise", "mean"): "Mean of the position noise per coordinate (x, y, psi, theta1, "
            "theta2) [m, m, rad, rad, rad]; the paper prints 0.01 m on x and y (noise preset `paper`).",
        }
    )
    return docs
