"""The layers of the package point down only, and no modules import each other in a circle.

Every module of ``src/uvms`` is parsed with :mod:`ast` (imports inside functions and under
``TYPE_CHECKING`` included) and mapped to its layer; the order of the layers is written once, in
:data:`LAYERS`, in the order of ``shared/STYLE.md``: a module may import its own layer and the ones
below it, never one above. ``uvms/__init__.py``, the face of the package, may import anything.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "uvms"

LAYERS: tuple[tuple[str, ...], ...] = (
    # foundation: imports nothing of uvms above it (the compile setting, errors, the random stream,
    # atomic writes, the one-writer lock, recorded versions, the paper's published numbers, the
    # description of settings, the plug-ins of a registry)
    ("_jit", "errors", "rng", "atomic", "lock", "versions", "paper", "fields", "plugins"),
    ("params", "models"),
    ("model",),
    # the components the simulation composes; metrics owns its accumulator layout like a
    # controller owns its gain rows, so it sits with them, below the simulation that fills it
    ("controllers", "observers", "scenario", "analysis", "metrics"),
    ("simulation",),
    ("sweeps", "comparison", "tune", "benchmark"),
    ("io", "logs"),
    ("identify",),  # fits models to logs: reads them with uvms.logs, replays them
    ("plots", "report"),
    ("config",),
    ("cli",),
    ("_console",),  # the console script: loads the CLI
)
"""The allowed order, bottom first: the top-level module or sub-package names of each layer."""

ANYTHING = {"uvms"}
"""Modules that may import any layer: the package's ``__init__``."""

KNOWN: frozenset[tuple[str, str]] = frozenset()
"""The one allow-list: imports (module, imported module) that other branches remove, left out of
both checks. The lead empties it when they merge; an entry that no longer happens fails
:func:`test_the_allow_list_holds_only_live_imports`, so the list can only shrink."""


def layer_of(module: str) -> int:
    """Index in :data:`LAYERS` of a module ``uvms.<part>...``; ``cli.py`` and ``cli_*.py`` are ``cli``."""
    part = module.split(".")[1]
    if part.startswith("cli_"):
        part = "cli"
    for index, names in enumerate(LAYERS):
        if part in names:
            return index
    raise AssertionError(f"{module}: its part {part!r} is in no layer of LAYERS; add it where it belongs")


def modules() -> dict[str, Path]:
    """Every module of the package by its dotted name."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def imports(module: str, path: Path, known: set[str]) -> Iterator[tuple[str, int]]:
    """``(imported uvms module, line)`` for every import in the file, at any depth."""
    is_package = path.name == "__init__.py"
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "uvms":
                    yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base if is_package else base[:-1]
                base = base[: len(base) - (node.level - 1)]
                target = ".".join([*base, *([node.module] if node.module else [])])
            else:
                target = node.module or ""
            if target.split(".")[0] != "uvms":
                continue
            # `from uvms.x import y` imports the module uvms.x.y when y is one
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                yield (sub if sub in known else target), node.lineno


def graph() -> dict[str, dict[str, int]]:
    """Module → {imported module: first line}; only modules of the package."""
    found = modules()
    known = set(found)
    edges: dict[str, dict[str, int]] = {}
    for module, path in found.items():
        edges[module] = {}
        for target, line in imports(module, path, known):
            # an import of a name from a package counts as an import of the package
            while target not in known and "." in target:
                target = target.rsplit(".", 1)[0]
            if target != module and target in known:
                edges[module].setdefault(target, line)
    return edges


def upward(edges: dict[str, dict[str, int]]) -> list[str]:
    """Every import of a higher layer, as ``module (layer) imports target (layer), line n``."""
    found = []
    for module, targets in sorted(edges.items()):
        if module in ANYTHING:
            continue
        for target, line in sorted(targets.items()):
            if target in ANYTHING or target == "uvms":
                found.append(f"{module} imports the package uvms itself (line {line}): import the module")
                continue
            low, high = layer_of(module), layer_of(target)
            if high > low and (module, target) not in KNOWN:
                found.append(
                    f"{module} (layer {LAYERS[low][0]}) imports {target} (layer {LAYERS[high][0]}), "
                    f"line {line}"
                )
    return found


def cycles(edges: dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    counter = 0

    def visit(node: str) -> None:
        nonlocal counter
        index[node] = low[node] = counter
        counter += 1
        stack.append(node)
        on_stack.add(node)
        for nxt in edges.get(node, {}):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(edges):
        if node not in index:
            visit(node)
    return sorted(found)


def _package_edges(edges: dict[str, dict[str, int]]) -> dict[str, dict[str, int]]:
    """The graph without the allow-listed imports and those of a package's ``__init__`` to its own modules.

    A package's ``__init__`` re-exporting its modules, whose own imports name the package, is how
    Python packages are built, not a circle between modules.
    """
    return {
        module: {
            t: line
            for t, line in targets.items()
            if not t.startswith(module + ".") and (module, t) not in KNOWN
        }
        for module, targets in edges.items()
    }


@pytest.fixture(scope="module")
def edges() -> dict[str, dict[str, int]]:
    return graph()


def test_every_module_has_a_layer(edges: dict[str, dict[str, int]]) -> None:
    for module in edges:
        if module not in ANYTHING:
            layer_of(module)  # raises, naming the module, if it has none


def test_layers_point_down_only(edges: dict[str, dict[str, int]]) -> None:
    found = upward(edges)
    assert not found, "imports of a higher layer:\n  " + "\n  ".join(found)


def test_no_modules_import_each_other_in_a_circle(edges: dict[str, dict[str, int]]) -> None:
    found = cycles(_package_edges(edges))
    assert not found, "modules that import each other in a circle:\n  " + "\n  ".join(
        "a circle through " + ", ".join(c) for c in found
    )


def test_the_allow_list_holds_only_live_imports(edges: dict[str, dict[str, int]]) -> None:
    stale = sorted(pair for pair in KNOWN if pair[1] not in edges.get(pair[0], {}))
    assert not stale, f"remove from KNOWN, these imports no longer happen: {stale}"


# --- the checker itself, on small made-up packages ----------------------------------------------


def test_the_checker_finds_an_upward_import_inside_a_function(tmp_path: Path) -> None:
    source = "def f():\n    from uvms.cli import app\n    return app\n"
    path = tmp_path / "kinematics.py"
    path.write_text(source)
    found = dict(imports("uvms.model.kinematics", path, {"uvms.cli"}))
    assert found == {"uvms.cli": 2}
    assert upward({"uvms.model.kinematics": found}) == [
        "uvms.model.kinematics (layer model) imports uvms.cli (layer cli), line 2"
    ]


def test_the_checker_resolves_relative_imports_and_finds_cycles(tmp_path: Path) -> None:
    (tmp_path / "a.py").write_text("from . import b\nfrom .c import thing\n")
    found = dict(imports("uvms.io.a", tmp_path / "a.py", {"uvms.io.b", "uvms.io.c"}))
    assert found == {"uvms.io.b": 1, "uvms.io.c": 2}
    graph_ = {"uvms.x.a": {"uvms.x.b": 1}, "uvms.x.b": {"uvms.x.c": 1}, "uvms.x.c": {"uvms.x.a": 1}}
    assert cycles(graph_) == [["uvms.x.a", "uvms.x.b", "uvms.x.c"]]
    assert cycles({"uvms.x.a": {"uvms.x.b": 1}, "uvms.x.b": {}}) == []
