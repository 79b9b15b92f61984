"""The controller registry.

Adding a controller is one file plus one entry here. The file holds its ``KEY``, its gains
dataclass with ``pack()`` (each gain described once with its rule and text, :mod:`uvms.fields`)
as ``GAINS``, its compiled ``surface(g, e, ė) -> (s, a, ∂s/∂ė)`` and, for a law with state or
one outside the sliding family's shape, its compiled ``step(g, x, a) -> (s, u, ∂s/∂ė, x')`` on
the axis' :class:`~uvms.controllers.base.AxisView` ``a``, with its ``OUTPUT`` (a task acceleration,
the default, or a task force) and ``RESTORING``; or, for a law that sees the whole task
(``VIEW = "task"``), its compiled ``step(G, X, o, u, s, ds)`` and optional ``init(G, X, o)`` on the
:class:`~uvms.controllers.base.TaskView` ``o``, giving a task force or generalized forces (see
:mod:`uvms.controllers.base`); the entry is its module in :data:`SHIPPED`.
Everything else follows from the registry: the scenario file's ``[gains.KEY]`` tables, the
labels, and the kernel's dispatch :func:`law`, :func:`surface`, :func:`task_law` and
:func:`task_init` (written out by ``python -m
uvms.controllers.generate``; a test fails until it is). The contract test
(``tests/controllers/test_contract.py``) runs every registered controller. ``ctc``,
``stsmc`` and ``pid`` were added this way: ``git log -p -- src/uvms/controllers`` shows it.

A controller from outside the package is the same module in its own package, named by an entry
point of :data:`GROUP` (loaded here, at import), or given to :func:`register` from a script before
its first run; it takes the next kernel index, and its set's dispatch is generated into the compile
cache (:mod:`uvms.plugins`, docs/controllers.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType
from typing import Any

from uvms.controllers import csmc, ctc, nftsmc, ntsmc, pid, stsmc
from uvms.controllers.base import (
    GAIN_SLOTS,
    STATE_SLOTS,
    TASK,
    AxisView,
    GainWarning,
    TaskView,
    declared_output,
    declared_view,
    gain_messages,
    quiet_gains,
    sat,
    sig,
)
from uvms.controllers.csmc import CSMCGains
from uvms.controllers.ctc import CTCGains
from uvms.controllers.nftsmc import NFTSMCGains
from uvms.controllers.ntsmc import NTSMCGains
from uvms.controllers.pid import PIDGains
from uvms.plugins import PluginError, admit, changed, dispatch_of, gains_rule, load

__all__ = [
    "CONTROLLERS",
    "GROUP",
    "REGISTRY",
    "SHIPPED",
    "STATE_SLOTS",
    "AxisView",
    "CSMCGains",
    "CTCGains",
    "ControllerSpec",
    "GainWarning",
    "NFTSMCGains",
    "NTSMCGains",
    "PIDGains",
    "PluginError",
    "TaskView",
    "controller_spec",
    "gain_messages",
    "law",
    "quiet_gains",
    "register",
    "sat",
    "sig",
    "surface",
    "task_init",
    "task_law",
]


@dataclass(frozen=True)
class ControllerSpec:
    """One registered controller: its short key, its gains type, its kernel index, its compiled law."""

    key: str
    gains: type
    index: int
    surface: Any
    """The controller's own compiled ``surface`` function (what :func:`surface` dispatches to), or
    None (a task-view law needs none)."""
    step: Any = None
    """Its own compiled ``step`` (what :func:`law`, or :func:`task_law` for a task-view law,
    dispatches to), or None: the sliding family's :func:`~uvms.controllers.base.sliding` of its surface."""
    output: int = 0
    """What its law's ``u`` is: :data:`~uvms.controllers.base.ACCELERATION` or ``FORCE`` (its ``OUTPUT``)."""
    restoring: bool = False
    """Whether its law reads ``r̂_μ``, which the kernel then computes (its ``RESTORING``)."""
    view: int = 0
    """How the kernel calls it: :data:`~uvms.controllers.base.AXIS` or ``TASK`` (its ``VIEW``)."""


SHIPPED = (csmc, ntsmc, nftsmc, ctc, stsmc, pid)
"""The controllers uvms ships, in kernel order: their indices never move."""

GROUP = "uvms.controllers"
"""The entry-point group of controllers from other packages (:mod:`uvms.plugins`)."""


def module_rule(module: ModuleType) -> str | None:
    """The first rule a controller module breaks (beyond its ``KEY``), or None.

    ``GAINS`` is a dataclass whose defaults construct and whose ``pack()`` gives the kernel's
    2 × :data:`~uvms.controllers.base.GAIN_SLOTS` rows; ``surface`` (and ``step`` if given) is
    compiled; a task-view law (``VIEW = "task"``) has a compiled ``step`` (and ``init`` if given)
    and needs no ``surface``; its ``VIEW`` and ``OUTPUT`` are among the allowed ones.
    """
    problem = gains_rule(getattr(module, "GAINS", None), GAIN_SLOTS, "the kernel's rows: base.pack_rows")
    if problem is not None:
        return problem
    try:
        task = declared_view(module) == TASK
        declared_output(module)
    except ValueError as exc:
        return str(exc)
    for name in ("surface", "step", "init"):
        f = getattr(module, name, None)
        if f is None and name == "surface" and not task:
            return "it has no compiled surface(g, e, ed) -> (s, a, ds/ded)"
        if f is None and name == "step" and task:
            return "its VIEW is 'task' and it has no compiled step(G, X, o, u, s, ds)"
        if f is not None and name == "init" and not task:
            return (
                "it has an init, which only a law of VIEW = 'task' has (an axis law starts from zero state)"
            )
        if f is not None and not hasattr(f, "py_func"):
            return f"its {name} is not compiled (decorate it with uvms._jit.jit)"
    return None


def _spec(index: int, m: ModuleType) -> ControllerSpec:
    return ControllerSpec(
        m.KEY,
        m.GAINS,
        index,
        getattr(m, "surface", None),
        getattr(m, "step", None),
        *declared_output(m),
        declared_view(m),
    )


def _own() -> ModuleType:
    from uvms.controllers import _dispatch

    return _dispatch


def _dispatch_of(modules: tuple[ModuleType, ...]) -> ModuleType:
    """The compiled dispatch for ``modules``: the package's own for :data:`SHIPPED`, else generated."""
    from uvms.controllers.generate import dispatch_source

    return dispatch_of(GROUP, modules, len(SHIPPED), _own, dispatch_source)


CONTROLLERS: tuple[ModuleType, ...] = load(GROUP, SHIPPED, module_rule)
"""The registered controllers' modules: :data:`SHIPPED`, then the plug-ins (entry points of
:data:`GROUP`, then :func:`register`); a controller's kernel index is its place here."""

REGISTRY: dict[str, ControllerSpec] = {m.KEY: _spec(index, m) for index, m in enumerate(CONTROLLERS)}
"""Controller key → :class:`ControllerSpec`, in the order of :data:`CONTROLLERS`."""

_dispatch_module = _dispatch_of(CONTROLLERS)
law = _dispatch_module.law
surface = _dispatch_module.surface
task_law = _dispatch_module.task_law
task_init = _dispatch_module.task_init


def register(module: ModuleType) -> ControllerSpec:
    """Register a controller module from outside the package, before the first run of this process.

    ``module`` is in the controller module form (``KEY``, ``GAINS``, compiled ``surface``, optional
    ``step``; or a task-view law's ``step`` and ``init``) and importable by its name. It takes the next
    kernel index; the dispatch for the new set is generated into the compile cache and the kernel is
    compiled (or loaded from the cache) for it at the first run. Refused with a
    :class:`~uvms.plugins.PluginError` of one line if the module breaks a rule, or if the kernel has
    already been compiled in this process: Numba has then read the dispatch it was compiled with
    (install the module with an entry point instead, or register it before the first run). It holds for
    this process only: a sweep's Dask workers see the entry points, not a ``register`` call.
    """
    global CONTROLLERS, law, surface, task_law, task_init, _dispatch_module
    admit(module, tuple(REGISTRY), module_rule, GROUP, "controllers")
    modules = (*CONTROLLERS, module)
    _dispatch_module = _dispatch_of(modules)
    CONTROLLERS = modules
    REGISTRY[module.KEY] = _spec(len(modules) - 1, module)
    law, surface = _dispatch_module.law, _dispatch_module.surface
    task_law, task_init = _dispatch_module.task_law, _dispatch_module.task_init
    changed()
    return REGISTRY[module.KEY]


def controller_spec(key: str) -> ControllerSpec:
    """The registered controller ``key``, or a ``ValueError`` listing the known ones."""
    try:
        return REGISTRY[key]
    except KeyError:
        raise ValueError(f"unknown controller {key!r}; known: {', '.join(REGISTRY)}") from None
