"""The observer registry: any observer attaches to any controller (label ``controller+observer``).

Adding an observer is one file plus one entry here, in the controllers' form
(:mod:`uvms.controllers`). The file holds its ``KEY``; its gains dataclass as ``GAINS`` (each gain
described once with its unit and rule, :mod:`uvms.fields`; None for an observer without gains);
and three compiled functions with one signature for every observer (:mod:`uvms.observers.base`):

- ``init(p, x, T_c, μ, μ̇, m, Λ̂, J, Y, nv)`` at the first sample;
- ``estimate(p, x, μ, μ̇, m, Λ̂, τ̂_dis)``: the estimate the law subtracts (eq. 17), each sample;
- ``step(p, x, T_c, F_μ, τ̂_dis, N̂_μ, Λ̂, J, Y, μ, μ̇, s, ∂s/∂ė, m, nv, w, y)``: the state after the
  control period, from the task force applied.

``p`` are its settings and ``x`` its state, per task axis, in the kernel's fixed slots
(``MAX_AXES × OBS_GAIN_SLOTS`` and ``MAX_AXES × OBS_STATE_SLOTS``, :mod:`uvms.observers.base`: the
kernel's records do not depend on which observers are registered), ``μ`` and ``μ̇`` the measured
task coordinates and velocities (m), ``Y = M̂⁻¹ Jᵀ``, ``w`` (m) and ``y`` (nv) work arrays. The
entry is the module in :data:`OBSERVERS`; the kernel calls it by its index through the dispatch
:mod:`uvms.observers._dispatch`, written by ``python -m uvms.observers.generate`` (a test fails until
it is). ``none`` (``τ̂_dis = 0``) is an entry like the others: the kernel calls an observer every
period without asking whether there is one. ``eso`` was added this way:
``git log -p -- src/uvms/observers``.

Its settings go by name (``observer_gains={"Gamma": 150.0}``,
:func:`uvms.simulation.general.resolve_general`): a per-axis field of ``GAINS`` is one number or one
per task axis, packed per axis by the gains type's ``pack()`` (its 2 × :data:`OBS_GAIN_SLOTS`
rows, as a controller's, :func:`uvms.controllers.base.pack_axes`). Three optional hooks, called
where they are needed:

- ``defaults(given, m, machine) -> dict``: the settings a run takes where ``given`` (the names
  asked) leaves them out, on an m-axis task of a machine family (``do``: Γ's default depends on
  its form and the machine);
- ``check_settings(values, m, control_period, where)``: refuse, in one line naming
  ``where.field``, a setting the control period rules out (``eso``: a bandwidth at or above
  Nyquist). Not ``check``: a gains module imports :func:`uvms.fields.check` by that name;
- ``tune_ranges(m, control_period) -> {name: (low, high)}``: the default log-uniform search
  range of some of its settings in a tuning study (:mod:`uvms.tune.space`; ``eso``: ω_o from
  2 rad/s to ``π / (2 T_c)``), in place of a decade around the default.

Each real-valued setting of ``GAINS`` is also a sweep field of its name
(:data:`uvms.sweeps.fields.SWEEP_FIELDS`: ``omega`` on ``+eso`` labels) and a parameter of a tuning
study (``observer.omega``), and a benchmark's row names it (``gains["observer.omega"]``).

An observer from outside the package is the same module in its own package, named by an entry
point of :data:`GROUP` (loaded here, at import), or given to :func:`register` from a script before
its first run; it takes the next kernel index, and its set's dispatch is generated into the compile
cache (:mod:`uvms.plugins`, docs/controllers.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType
from typing import Any

from uvms.observers import do, eso, none
from uvms.observers.base import OBS_GAIN_SLOTS, OBS_STATE_SLOTS
from uvms.observers.disturbance import DOGains
from uvms.observers.eso import ESOGains
from uvms.plugins import PluginError, admit, changed, dispatch_of, gains_rule, load

__all__ = [
    "GROUP",
    "OBSERVERS",
    "OBS_GAIN_SLOTS",
    "OBS_STATE_SLOTS",
    "REGISTRY",
    "SHIPPED",
    "DOGains",
    "ESOGains",
    "ObserverSpec",
    "PluginError",
    "estimate",
    "init",
    "observer_gains_type",
    "observer_spec",
    "register",
    "step",
]


@dataclass(frozen=True)
class ObserverSpec:
    """One registered observer: its short key, its gains type (None: none), its kernel index, its module."""

    key: str
    gains: type | None
    index: int
    module: Any


SHIPPED = (none, do, eso)
"""The observers uvms ships, in kernel order: their indices never move."""

GROUP = "uvms.observers"
"""The entry-point group of observers from other packages (:mod:`uvms.plugins`)."""

_MISSING = object()


def module_rule(module: ModuleType) -> str | None:
    """The first rule an observer module breaks (beyond its ``KEY``), or None.

    ``GAINS`` is None (no settings) or a dataclass whose defaults construct and whose ``pack()``
    gives the kernel's 2 × :data:`OBS_GAIN_SLOTS` rows; ``init``, ``estimate`` and ``step`` are
    compiled; the hooks ``defaults``, ``check_settings`` and ``tune_ranges``, if given, are callable.
    """
    gains = getattr(module, "GAINS", _MISSING)
    if gains is _MISSING:
        return "it has no GAINS (its gains dataclass, or GAINS = None for an observer without settings)"
    problem = (
        None
        if gains is None
        else gains_rule(gains, OBS_GAIN_SLOTS, "its rows: 2 x OBS_GAIN_SLOTS", " or None")
    )
    if problem is not None:
        return problem
    for name in ("init", "estimate", "step"):
        f = getattr(module, name, None)
        if f is None:
            return f"it has no compiled {name} (uvms.observers.base gives its signature)"
        if not hasattr(f, "py_func"):
            return f"its {name} is not compiled (decorate it with uvms._jit.jit_inline)"
    for name in ("defaults", "check_settings", "tune_ranges"):
        if hasattr(module, name) and not callable(getattr(module, name)):
            return f"its {name} is not a function"
    return None


def _own() -> ModuleType:
    from uvms.observers import _dispatch

    return _dispatch


def _dispatch_of(modules: tuple[ModuleType, ...]) -> ModuleType:
    """The compiled dispatch for ``modules``: the package's own for :data:`SHIPPED`, else generated."""
    from uvms.observers.generate import dispatch_source

    return dispatch_of(GROUP, modules, len(SHIPPED), _own, dispatch_source)


def _spec(index: int, m: ModuleType) -> ObserverSpec:
    return ObserverSpec(m.KEY, m.GAINS, index, m)


OBSERVERS: tuple[ModuleType, ...] = load(GROUP, SHIPPED, module_rule)
"""The registered observers' modules: :data:`SHIPPED`, then the plug-ins (entry points of
:data:`GROUP`, then :func:`register`); an observer's kernel index is its place here."""

REGISTRY: dict[str, ObserverSpec] = {m.KEY: _spec(i, m) for i, m in enumerate(OBSERVERS)}
"""Observer key → :class:`ObserverSpec`, in the order of :data:`OBSERVERS`."""

_dispatch_module = _dispatch_of(OBSERVERS)
init = _dispatch_module.init
estimate = _dispatch_module.estimate
step = _dispatch_module.step


def register(module: ModuleType) -> ObserverSpec:
    """Register an observer module from outside the package, before the first run of this process.

    ``module`` is in the observer module form (``KEY``, ``GAINS``, compiled ``init``, ``estimate``
    and ``step``, optional ``defaults`` and ``check_settings``) and importable by its name. It takes the
    next kernel index; the dispatch for the new set is generated into the compile cache and the
    kernel is compiled (or loaded from the cache) for it at the first run. Refused with a
    :class:`~uvms.plugins.PluginError` of one line if the module breaks a rule, or if the kernel has
    already been compiled in this process (as :func:`uvms.controllers.register`). It holds for this
    process only: a sweep's Dask workers see the entry points, not a ``register`` call.
    """
    global OBSERVERS, init, estimate, step, _dispatch_module
    admit(module, tuple(REGISTRY), module_rule, GROUP, "observers")
    modules = (*OBSERVERS, module)
    _dispatch_module = _dispatch_of(modules)
    OBSERVERS = modules
    REGISTRY[module.KEY] = _spec(len(modules) - 1, module)
    init, estimate, step = _dispatch_module.init, _dispatch_module.estimate, _dispatch_module.step
    changed()
    return REGISTRY[module.KEY]


def observer_spec(key: str) -> ObserverSpec:
    """The registered observer ``key``, or a ``ValueError`` listing the known ones."""
    try:
        return REGISTRY[key]
    except KeyError:
        raise ValueError(f"unknown observer {key!r}; known: {', '.join(REGISTRY)}") from None


def observer_gains_type(key: str) -> type | None:
    """The gains type of observer ``key`` (None for ``none``), or a ``ValueError`` listing the known ones."""
    return observer_spec(key).gains
