"""The scenario file written out, plain or annotated, and its table of fields for the docs.

``uvms scenario show`` prints :func:`to_toml`, ``uvms scenario new --planar`` writes
:func:`planar_template` (``uvms scenario new`` writes :func:`uvms.config.convert.template`), and
``docs/scenario-files.md`` holds :func:`field_table`: all read from the settings' description.
"""

from __future__ import annotations

import dataclasses
import inspect
import re
from collections.abc import Callable, Iterator, Mapping
from typing import Any

from uvms import fields
from uvms.config.files import file_path
from uvms.config.general import GeneralConfig, default_general_config, general_file_type, general_to_dict
from uvms.config.loader import Config, default_config, file_type, to_dict
from uvms.config.toml import dumps

__all__ = [
    "KINDS",
    "FileKind",
    "Table",
    "field_docs",
    "field_table",
    "file_tables",
    "general_template",
    "optional_examples",
    "planar_template",
    "spatial_template",
    "to_toml",
]

Path = tuple[str, ...]


@dataclasses.dataclass(frozen=True)
class FileKind:
    """One form of scenario file, as data: what it holds, in what order, and its keys beyond the fields.

    The text of a file, its docs and its table of fields are written by one code path from this.
    """

    config: type
    """The configuration the file reads into (:class:`Config`, :class:`GeneralConfig`)."""
    file_type: Callable[[], type]
    """The dataclass of the whole file (its tables are its fields)."""
    roots: tuple[str, ...]
    """The order of the file's top-level tables."""
    default: Callable[[], Any]
    """The built-in configuration of this form."""
    plain: Callable[[Any], dict[str, Any]]
    """A configuration of this form as the file's plain data."""
    extra_docs: Callable[[], dict[Path, str]] = dict
    """The text of keys that no field describes (a general file's ``[scenario.path_params]``)."""
    extra_examples: Callable[[], dict[Path, dict[str, Any]]] = dict
    """Optional keys that no field describes, with the example value the template shows."""


def _path_examples() -> dict[Path, dict[str, Any]]:
    """``[scenario.path_params]`` as the template shows it: the default path's parameters."""
    path = _default_path()
    return {PATH_PARAMS: dict(zip(path.names, path.defaults, strict=True))}


KINDS: dict[str, FileKind] = {
    "planar": FileKind(
        Config, file_type, ("scenario", "params", "gains", "observer"), default_config, to_dict
    ),
    "spatial": FileKind(
        GeneralConfig,
        general_file_type,
        ("scenario", "gains", "observer"),
        default_general_config,
        general_to_dict,
        extra_docs=lambda: _path_docs(),
        extra_examples=lambda: _path_examples(),
    ),
}
"""The forms of scenario file: ``planar`` (:class:`Config`) and ``spatial`` (:class:`GeneralConfig`)."""


def _file(kind: str) -> FileKind:
    """The form of file named ``kind``; a ``ValueError`` naming it if there is none."""
    if kind not in KINDS:
        raise ValueError(f"kind = {kind!r}: must be one of {', '.join(KINDS)}")
    return KINDS[kind]


def _class_doc(cls: type) -> str:
    """The first paragraph of ``cls``'s docstring as plain text (Sphinx roles and literals unwrapped)."""
    doc = inspect.getdoc(cls) or ""
    text = " ".join(doc.split("\n\n")[0].split())
    return re.sub(r":\w+:`([^`]+)`", r"\1", text).replace("``", "")


@dataclasses.dataclass(frozen=True)
class Table:
    """One table of a scenario file: where it is, the dataclass it holds, its text."""

    path: Path
    """The table's path in the file."""
    cls: type
    doc: str
    count: int | None
    """For an array of tables (``[[params.arm.links]]``): how many."""


def _tables(cls: type, path: tuple[str, ...] = (), doc: str = "") -> Iterator[Table]:
    """Every table under ``cls`` (itself first), with its path in the file and its text."""
    here = tuple(str(p) for p in file_path(path))
    yield Table(here, cls, doc or _class_doc(cls), None)
    for s in fields.settings(cls):
        if s.table is None:
            continue
        text = s.doc.render() if s.doc else ""
        if s.count is None:
            yield from _tables(s.table, (*path, s.name), text)
        else:
            sub = tuple(str(p) for p in file_path((*path, s.name)))
            yield Table(sub, s.table, f"{text} {_class_doc(s.table)}".strip(), s.count)


def file_tables(kind: str = "planar") -> list[Table]:
    """The tables of a file of ``kind`` in the order it is written (``[params]`` after ``[scenario]``)."""
    form = _file(kind)
    tables = list(_tables(form.file_type()))[1:]
    order = {key: i for i, key in enumerate(form.roots)}
    return sorted(tables, key=lambda t: order[t.path[0]])


def field_docs(kind: str = "planar") -> dict[Path, str]:
    """Path in the file → what the table or key is, with its unit and source (from the description)."""
    docs: dict[Path, str] = {}
    for table in file_tables(kind):
        docs[table.path] = table.doc
        for s in fields.settings(table.cls):
            if s.table is None and s.doc is not None:
                docs[(*table.path, s.name)] = s.doc.render()
                if isinstance(s.doc.unit, Mapping):
                    for key, unit in s.doc.unit.items():
                        docs[(*table.path, s.name, key)] = f"[{unit}]"
    docs.update(_file(kind).extra_docs())
    return docs


def optional_examples(kind: str = "planar") -> dict[Path, dict[str, Any]]:
    """Keys that may be absent (``None``), with the example value the template shows.

    A spatial file's ``[scenario.path_params]`` shows the default path's parameters so.
    """
    out: dict[Path, dict[str, Any]] = {}
    for table in file_tables(kind):
        for s in fields.settings(table.cls):
            if s.doc is not None and s.doc.example is not None:
                out.setdefault(table.path, {})[s.name] = fields.to_plain(s.doc.example)
    out.update(_file(kind).extra_examples())
    return out


PATH_PARAMS = ("scenario", "path_params")


def _default_path() -> Any:
    from uvms.scenario.paths import PATH_KINDS

    return PATH_KINDS[default_general_config().scenario.path]


def _path_docs() -> dict[Path, str]:
    """The text of ``[scenario.path_params]`` and of each parameter of every path kind."""
    from uvms.scenario.paths import PATH_KINDS

    kinds = "; ".join(f"{name}: {', '.join(k.names)} ({k.formula})" for name, k in PATH_KINDS.items())
    docs: dict[Path, str] = {
        PATH_PARAMS: "Parameters of the path, each optional (a missing one takes the kind's default; "
        f"the default path's are shown commented out). {kinds}"
    }
    for k in PATH_KINDS.values():
        for name, unit in zip(k.names, k.units, strict=True):
            docs.setdefault((*PATH_PARAMS, name), f"{name} of the path's formula [{unit}]")
    kind = default_general_config().scenario.path
    for name, default in zip(_default_path().names, _default_path().defaults, strict=True):
        docs[(*PATH_PARAMS, name)] += f"; the {kind}'s default {fields.format_value(default)}"
    return docs


def to_toml(config: Config | GeneralConfig, annotate: bool = False) -> str:
    """``config`` as the text of a scenario file; ``annotate`` adds each field's unit and source."""
    kind = next(name for name, form in KINDS.items() if isinstance(config, form.config))  # its form
    data = KINDS[kind].plain(config)
    if not annotate:
        return dumps(data)
    return dumps(data, field_docs(kind), optional_examples(kind))


def planar_template() -> str:
    """The built-in configuration in the paper-planar form (a top-level ``[params]``): ``new --planar``.

    The older of the two forms (docs/scenario-files.md, "One format, two forms"), kept so that a
    user can still write the file an older uvms reads; :func:`uvms.config.convert.template` is the
    same scenario in the general form.
    """
    header = (
        "# A uvms scenario file in the paper-planar form (a top-level [params]): every field of the run\n"
        "# except the controller choice and the seed. Units are SI (m, s, kg, N, rad). Every key is\n"
        "# required except the commented-out ones. `uvms scenario convert FILE NEW.toml` writes it in\n"
        "# the general form, the one every machine shares. Reference: docs/scenario-files.md.\n"
    )
    return header + to_toml(default_config(), annotate=True)


def general_template(model: str | None = None) -> str:
    """The annotated general-form template of ``uvms scenario new --spatial`` (:func:`uvms.scenario.spatial`).

    ``model``: the ``[scenario] model`` to write instead of the default preset (a preset name or a
    model file's path, relative to the scenario file's folder).
    """
    header = (
        "# A uvms scenario file: every field of a run except the controller choice and the seed.\n"
        "# It is in the general form because [scenario] has a model key, the machine: a preset (uvms\n"
        "# model list) or a model file, a relative path being read from this file's folder. Units are\n"
        "# SI (m, s, kg, N) and degrees where a key says deg. Every key is required except the\n"
        "# commented-out ones.\n"
        "# Check it with `uvms scenario show FILE`; use it with `uvms simulate --scenario FILE` and\n"
        "# `uvms compare --scenario FILE` (options given on the command line override the file).\n"
        "# Reference: docs/scenario-files.md and docs/spatial.md.\n"
    )
    config = default_general_config()
    if model is not None:
        # the machine's own defaults (task_dim, disturbance, actuation), and the gains of its task
        config = GeneralConfig(scenario=config.scenario.replace(model=model))
    return header + to_toml(config, annotate=True)


spatial_template = general_template
"""The old name of :func:`general_template`."""


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def field_table(config: Config | GeneralConfig | None = None, kind: str = "planar") -> str:
    """The "Every field" section of ``docs/scenario-files.md`` (Markdown), from the description.

    ``config`` (None: the form's built-in one) must be of the form ``kind``; ``kind = "spatial"``
    gives the general file's (of :func:`default_general_config`).
    """
    form = _file(kind)
    data = form.plain(form.default() if config is None else config)
    docs = field_docs(kind)
    examples = optional_examples(kind)
    lines: list[str] = []
    tables = file_tables(kind)
    listed = {tuple(table.path) for table in tables}
    for table in tables:
        value: Any = data
        for part in table.path:
            value = value[part]
        if table.count is not None:
            value = value[0]
        name = ".".join(table.path)
        title = f"`[[{name}]]` ({table.count} of them, in order)" if table.count else f"`[{name}]`"
        lines += ["", f"### {title}", "", table.doc, ""]
        keys = {k: v for k, v in value.items() if not isinstance(v, Mapping) and not _is_tables(v)}
        keys.update({k: None for k in examples.get(table.path, {}) if k not in keys})
        if not keys:
            continue
        lines += ["| key | default | meaning, unit, source |", "|---|---|---|"]
        for key, default in keys.items():
            shown = "(absent)" if default is None else fields.format_value(default)
            lines.append(f"| `{key}` | `{shown}` | {_cell(docs.get((*table.path, key), ''))} |")
        for key, sub in value.items():
            if isinstance(sub, Mapping) and (*table.path, key) not in listed:  # a table of numbers (a path's)
                lines += ["", f"### `[{name}.{key}]`", "", docs.get((*table.path, key), ""), ""]
                lines += ["| key | default | meaning, unit, source |", "|---|---|---|"]
                for k, v in (sub or examples.get((*table.path, key), {})).items():  # or the optional ones
                    text = docs.get((*table.path, key, k), "")
                    lines.append(f"| `{k}` | `{fields.format_value(v)}` | {_cell(text)} |")
    return "\n".join(lines).strip("\n") + "\n"


def _is_tables(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, Mapping) for v in value)
