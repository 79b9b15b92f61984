"""Components from outside the package: entry points, ``register``, and the generated dispatch.

A registry of components (the controllers, the observers) is a tuple of modules: the ones uvms
ships, then the plug-ins. A plug-in is a module in the registry's module form, named by

- an entry point of the registry's group (``uvms.controllers``, ``uvms.observers``) in the user's
  own installed package
  (``[project.entry-points."uvms.controllers"] mycsmc = "mypkg.mycsmc"``), loaded by
  :func:`load` when the registry is imported; the entry point's name is the module's ``KEY``;
- or a call of the registry's ``register(module)`` from a script, before its first run.

The shipped modules keep their places (their kernel indices never move); the plug-ins come after,
in the order of their names (entry points) and then of the calls. A broken plug-in (an import error,
a module that breaks the registry's rule) is one line on standard error, naming the entry point and
the rule, and is left out: the shipped components and the other plug-ins still load.

**The compiled dispatch.** The kernel reaches a registry's components through a generated chain of
``if`` (:mod:`uvms.controllers.generate`, :mod:`uvms.observers.generate`). For the shipped set it
is a module of the package; for a set with plug-ins, :func:`generated_module` writes the chain
into the compile cache (:func:`uvms._jit.cache_dir`, never into the installed package), in a
file named by the set's digest, and imports it from there; Numba caches its functions there. The
digest (:func:`digest`) covers each plug-in's key, module name and source file, and is given to
:func:`uvms._jit.set_registered`: the compiled functions that call a dispatch (the kernel and its
batch, :func:`uvms._jit.registered`) are cached once per set of every registry's plug-ins (one
key for both groups). A set changed (a plug-in added, removed or edited) means a fresh compile of
those functions only, never a stale kernel.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import re
import sys
from collections.abc import Callable, Sequence
from importlib import metadata
from pathlib import Path
from types import ModuleType

KEY_RULE = re.compile(r"^[a-z][a-z0-9_]*$")
"""A plug-in's ``KEY``: lower-case letters, digits and ``_``, starting with a letter (it is a label,
a ``[gains.KEY]`` table and a ``--controller`` value; ``+`` joins a controller to its observer)."""

Rule = Callable[[ModuleType], "str | None"]
"""A registry's module rule: the first rule ``module`` breaks, as a phrase, or None."""


class PluginError(ValueError):
    """A plug-in refused by :func:`check` or by ``register``: the message is the one line."""


def entry_point_names(group: str) -> tuple[str, ...]:
    """The names of the installed entry points of ``group``, sorted, without importing them."""
    return tuple(sorted({ep.name for ep in metadata.entry_points(group=group)}))


def check(module: ModuleType, taken: Sequence[str], rule: Rule) -> str | None:
    """The first rule that ``module`` breaks as a plug-in of a registry, or None.

    ``taken`` are the keys already registered; ``rule`` is the registry's own (its gains type, its
    compiled functions).
    """
    key = getattr(module, "KEY", None)
    if key is None:
        return "it has no KEY (a plug-in module names its KEY = 'name')"
    if not isinstance(key, str) or not KEY_RULE.match(key):
        return f"its KEY {key!r} is not a name of lower-case letters, digits and _ starting with a letter"
    if key in taken:
        return f"its KEY {key!r} is already taken (registered: {', '.join(taken)})"
    if getattr(module, "__file__", None) is None:
        return "it is not a module read from a file (the compiled dispatch imports it by its name)"
    return rule(module)


def load(group: str, shipped: Sequence[ModuleType], rule: Rule) -> tuple[ModuleType, ...]:
    """``shipped``, then the modules named by the installed entry points of ``group`` that load.

    Each entry point names a module (``value = "mypkg.mycsmc"``) whose ``KEY`` is the entry point's
    name. One that cannot be imported, or whose module breaks :func:`check`, is one line on
    standard error (``warning: uvms.controllers entry point 'x' (mypkg.x): ...``) and is left out.
    """
    modules = list(shipped)
    eps = sorted(metadata.entry_points(group=group), key=lambda ep: ep.name)
    for ep in eps:
        where = f"{group} entry point {ep.name!r} ({ep.value})"
        try:
            module = ep.load()
        except Exception as exc:  # an import error of the user's package: one line, not a traceback
            _refuse(f"{where}: it does not import: {type(exc).__name__}: {exc}")
            continue
        if not isinstance(module, ModuleType):
            _refuse(f"{where}: it names a {type(module).__name__}, not a module")
            continue
        problem = check(module, [m.KEY for m in modules], rule)
        if problem is None and ep.name != module.KEY:
            problem = f"its module's KEY is {module.KEY!r}: the entry point's name must be its KEY"
        if problem is not None:
            _refuse(f"{where}: {problem}; left out")
            continue
        modules.append(module)
    return tuple(modules)


_HOOKS: list[Callable[[], object]] = []


def on_change(hook: Callable[[], object]) -> None:
    """Call ``hook`` whenever a registry's set changes (a layer above clears what it built from it)."""
    _HOOKS.append(hook)


def changed() -> None:
    """Tell the :func:`on_change` hooks that a registry's set changed (its ``register`` calls this)."""
    for hook in _HOOKS:
        hook()


def _refuse(line: str) -> None:
    sys.stderr.write(f"warning: {line}\n")


def digest(modules: Sequence[ModuleType]) -> str:
    """A digest of the plug-in ``modules``: each one's key, module name and source file (16 hex)."""
    h = hashlib.sha256()
    for m in modules:
        h.update(f"{m.KEY}\0{m.__name__}\0".encode())
        h.update(Path(m.__file__ or "").read_bytes())
    return h.hexdigest()[:16]


def generated_module(group: str, key: str, source: str) -> ModuleType:
    """Write ``source`` into the compile cache as the dispatch of ``group`` for set ``key``; import it.

    The file is ``<cache>/plugins/<group>_<key>.py`` (``.`` of the group as ``_``), written only if
    its text differs (so that Numba's cache of it, keyed by the file's time stamp, stays warm), and
    imported under that name.
    """
    from uvms._jit import CACHE_DIR

    name = f"{group.replace('.', '_')}_{key}"
    if name in sys.modules:
        return sys.modules[name]
    folder = CACHE_DIR / "plugins"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.py"
    if not path.exists() or path.read_text(encoding="utf-8") != source:
        temporary = path.with_name(f".{name}.{os.getpid()}.tmp")  # replaced whole: another process reads it
        temporary.write_text(source, encoding="utf-8")
        temporary.replace(path)
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def gains_rule(gains: object, slots: int, hint: str, none: str = "") -> str | None:
    """The first rule a plug-in's ``GAINS`` breaks, or None.

    A dataclass whose defaults construct and whose ``pack()`` gives the kernel's rows of the x and y
    axes, 2 × ``slots``; ``hint`` says where the rows come from, ``none`` (if given) that ``None``
    is allowed (an observer without settings).
    """
    import dataclasses

    import numpy as np

    if not (isinstance(gains, type) and dataclasses.is_dataclass(gains)):
        return f"its GAINS is not a gains dataclass (GAINS = MyGains){none}"
    if not callable(getattr(gains, "pack", None)):
        return f"its gains type {gains.__name__} has no pack() ({hint})"
    try:
        rows = np.asarray(gains().pack())  # type: ignore[attr-defined]
    except Exception as exc:  # the user's defaults or packing: the rule, in one line
        return f"its gains type {gains.__name__}() does not pack: {type(exc).__name__}: {exc}"
    if rows.shape != (2, slots):
        return f"its gains type's pack() gives shape {rows.shape}, not (2, {slots})"
    return None


def admit(module: ModuleType, taken: Sequence[str], rule: Rule, group: str, kind: str) -> None:
    """Refuse a registry's ``register(module)`` in one line (a :class:`PluginError`), or return.

    ``module`` breaks :func:`check` (``taken``: the keys registered; ``rule``: the registry's), or the
    kernel has been compiled in this process already (:func:`uvms._jit.compiled_registered`):
    Numba has then read the dispatch it was compiled with. ``kind`` names the registry's
    components (``"controllers"``), ``group`` its entry-point group.
    """
    from uvms._jit import compiled_registered

    name = getattr(module, "__name__", repr(module))
    problem = check(module, taken, rule)
    if problem is not None:
        raise PluginError(f"register({name}): {problem}")
    compiled = compiled_registered()
    if compiled:
        raise PluginError(
            f"register({name}): the kernel is already compiled in this process "
            f"({', '.join(compiled)}) for the {kind} {', '.join(taken)}; register before the "
            f"first run, or install it with an entry point of {group}"
        )


def dispatch_of(
    group: str,
    modules: Sequence[ModuleType],
    shipped: int,
    own: Callable[[], ModuleType],
    source: Callable[[Sequence[ModuleType]], str],
) -> ModuleType:
    """The compiled dispatch of registry ``group`` for ``modules``, the first ``shipped`` its own.

    The package's own module (``own()``) for the shipped set, else ``source(modules)`` written
    into the compile cache (:func:`generated_module`); the set's :func:`digest` is given to
    :func:`uvms._jit.set_registered` either way (``""`` for the shipped set).
    """
    from uvms._jit import set_registered

    extra = modules[shipped:]
    key = digest(extra) if extra else ""
    set_registered(group, key)
    if not extra:
        return own()
    return generated_module(group, key, source(modules))


def import_line(alias: str, module: ModuleType) -> str:
    """The generated dispatch's line that binds a plug-in ``module`` to ``alias``."""
    return f"{alias} = importlib.import_module({module.__name__!r})"


def dispatch_names(modules: Sequence[ModuleType], package: str) -> tuple[list[str], list[str], list[str]]:
    """How a generated dispatch of registry ``package`` names ``modules``, in their order.

    A module of ``package`` by its short name, a plug-in by an alias ``_plugin<i>``; returns those
    names, the package's own short names sorted (one ``from package import ...`` line) and the
    plug-ins' :func:`import_line` lines.
    """
    own = [m for m in modules if m.__name__.startswith(f"{package}.")]
    outside = [m for m in modules if m not in own]
    aliases = {m.__name__: f"_plugin{i}" for i, m in enumerate(outside)}
    names = [aliases.get(m.__name__) or m.__name__.rsplit(".", 1)[1] for m in modules]
    shipped = sorted(m.__name__.rsplit(".", 1)[1] for m in own)
    return names, shipped, [import_line(aliases[m.__name__], m) for m in outside]


__all__ = [
    "KEY_RULE",
    "PluginError",
    "admit",
    "changed",
    "check",
    "digest",
    "dispatch_names",
    "dispatch_of",
    "entry_point_names",
    "gains_rule",
    "generated_module",
    "import_line",
    "load",
    "on_change",
]
