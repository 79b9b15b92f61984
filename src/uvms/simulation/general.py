"""Run a controller (and observer) on a spatial scenario: ``simulate_general(spatial(), "nftsmc+do")``.

The Python face of :mod:`uvms.simulation.kernel`: it resolves the label and the gains
(per task axis), draws the controller's model and the noise stream from the seed, packs the
kernel's records and wraps what comes back in a :class:`Result`.

**Seeds.** As the planar runs: ``SeedSequence(seed)`` spawns two children, the first draws the
controller's model (:func:`~uvms.scenario.general.perturbed_spec`), the second seeds the sensor
noise; every label on one seed sees the same model error and the same noise.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from uvms.controllers import REGISTRY, GainWarning, quiet_gains
from uvms.controllers.base import axis_values, by_name, pack_axes, per_axis_fields
from uvms.errors import SimulationDiverged, SimulationInterrupted
from uvms.metrics import Metrics
from uvms.model.kinematics import end_effector
from uvms.model.multibody import algorithms as A
from uvms.model.multibody.backend import PLANAR as PLANAR_BACKEND
from uvms.model.multibody.system import TASK_ROWS, Multibody
from uvms.model.multibody.tables import Tables, compile_spec, work_array
from uvms.model.spatial import quat_rotation
from uvms.model.thrusters import Allocation, lag_factors
from uvms.models import ModelSpec
from uvms.models.payload import with_payload
from uvms.models.planar import from_planar_params, planar_params
from uvms.models.spec import THRUSTER_DOFS
from uvms.observers import REGISTRY as OBSERVER_REGISTRY
from uvms.observers.base import OBS_GAIN_SLOTS
from uvms.observers.do import GAIN_MODES, default_form, default_gamma, machine_diagonal, machine_form
from uvms.params import UncertaintyWeights
from uvms.rng import seed_state
from uvms.scenario.events import PayloadWarning
from uvms.scenario.general import (
    GeneralScenario,
    perturbed_spec,
)
from uvms.simulation import kernel as SK
from uvms.simulation.budget import check_memory
from uvms.simulation.defaults import MachineDefaults, machine_defaults
from uvms.simulation.interrupt import call_interruptibly, stop_flag
from uvms.simulation.labels import make_label, parse_label
from uvms.simulation.orientation import rpy_quaternion
from uvms.simulation.result import Result

if TYPE_CHECKING:
    pass

__all__ = [
    "GeneralRun",
    "SpatialMetrics",
    "SpatialResult",
    "SpatialRun",
    "StepWarning",
    "default_gains",
    "default_observer_gain",
    "default_observer_gamma",
    "new_log",
    "pack_general",
    "pack_spatial",
    "resolve_general",
    "resolve_spatial",
    "run_general",
    "run_records",
    "run_result",
    "run_spatial",
    "simulate_general",
    "simulate_spatial",
]

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class GeneralRun:
    """A resolved spatial run: the scenario, the label's parts, the packed gains, the seed."""

    scenario: GeneralScenario
    controller: str
    observer: str
    gains: Array
    """Packed gains, m × GAIN_SLOTS (one row per task axis)."""
    observer_gains: Array
    """The observer's packed settings, m × :data:`~uvms.observers.base.OBS_GAIN_SLOTS` (one row per
    task axis; zeros for ``none``)."""
    seed: int
    observer_values: Mapping[str, Any] = field(default_factory=dict)
    """The observer's settings by name, as resolved (its gains type's fields: a per-axis one as m
    numbers); empty for ``none``."""
    gain_values: Mapping[str, Any] = field(default_factory=dict)
    """The controller's gains by name, as resolved (a per-axis one as m numbers): what :attr:`gains`
    packs."""
    source: Any = None
    """The run as it was asked when it is not this one itself: the resolved paper run
    (:class:`uvms.simulation.closed_loop.RunSpec`: its planar scenario, whose
    :meth:`~uvms.scenario.Scenario.to_general` this run runs, and its gains objects) that
    :func:`uvms.simulation.one_loop.general_run_of` mapped; None otherwise. Its result describes the
    run by it (its scenario, its gains by name)."""

    @property
    def label(self) -> str:
        """``controller`` or ``controller+observer``."""
        return make_label(self.controller, self.observer)

    @property
    def gamma(self) -> Array:
        """The disturbance observer's Γ [kg/s] (γ [1/s]: scheduled, rate) per axis; zeros for another."""
        if self.observer != "do":
            return np.zeros(self.scenario.task_dim)
        return np.asarray(self.observer_values["Gamma"], dtype=float)

    @property
    def coupling(self) -> bool:
        """Whether the disturbance observer keeps its −(∂s/∂ė) ∘ s term (eq. 20)."""
        return bool(self.observer_values.get("coupling", True))

    @property
    def observer_gain(self) -> str:
        """The disturbance observer gain's form (:data:`uvms.observers.do.GAIN_MODES`)."""
        return str(self.observer_values.get("form", default_form(self.scenario.task_dim)))

    @property
    def bandwidth(self) -> Array | None:
        """The extended-state observer's ω_o per task axis [rad/s] (``eso``; None for another)."""
        if self.observer != "eso":
            return None
        return np.asarray(self.observer_values["omega"], dtype=float)


def resolve_general(
    scenario: GeneralScenario,
    label: str,
    *,
    seed: int = 0,
    gains: Mapping[str, Any] | Any | None = None,
    observer_gamma: float | Sequence[float] | None = None,
    orientation_gains: Mapping[str, Any] | None = None,
    observer_gain: str | None = None,
    observer_coupling: bool | None = None,
    observer_bandwidth: float | Sequence[float] | None = None,
    observer_gains: Mapping[str, Any] | Any | None = None,
) -> GeneralRun:
    """Check the label, the gains (per axis, length m) and the seed; fill in the defaults.

    Every default is the machine's (:func:`uvms.simulation.defaults.machine_defaults` of the
    scenario's machine: the paper's on ``paper-planar``, :data:`~uvms.simulation.defaults.SPATIAL`
    on the others); below, the general machines' are named.
    ``gains`` maps the controller's gain names to one number (every axis) or m numbers, or is the
    controller's gains object (``CSMCGains(K=3.0)``: its every field, by name, as the paper's
    face takes it; ``observer_gains`` likewise takes ``DOGains(...)``); names it leaves out take
    :data:`~uvms.scenario.general.SPATIAL_GAINS`, then the gains type's defaults.
    On a pose task (m = 6) the defaults of the orientation rows (3-5) are
    :data:`~uvms.scenario.general.SPATIAL_ORIENTATION_GAINS`, and ``orientation_gains``
    (one number or 3 per name) sets those rows alone, after ``gains``; for m < 6 it is refused.
    ``observer_gains`` maps the label's observer's settings (the fields of its gains type,
    :data:`uvms.observers.REGISTRY`) to one number (every axis) or m numbers, as ``gains`` the
    controller's (``{"Gamma": 150.0, "form": "rate"}`` for ``do``, ``{"omega": 30.0}`` for ``eso``):
    names it leaves out take the observer's ``defaults`` (the machine's), then its gains type's; a
    name the observer does not have is refused (:func:`resolve_observer`). The keywords below are
    the old names of ``do``'s and ``eso``'s settings, kept as aliases (:data:`ALIASES`):
    ``observer_gamma``: Γ [kg/s; kg m²/s on the orientation rows], one number or m (default
    :data:`~uvms.scenario.general.SPATIAL_OBSERVER_GAMMA`, then
    :data:`~uvms.scenario.general.SPATIAL_OBSERVER_GAMMA_ORIENTATION`).
    ``observer_coupling``: keep the observer's −(∂s/∂ė) ∘ s term (eq. 20; default true).
    ``observer_gain``: the form of the observer's gain (:mod:`uvms.observers.do`),
    ``"diagonal"`` (a constant Γ, the paper's), ``"scheduled"`` (``Γ = diag(γ_a / (Λ̂⁻¹)_aa)`` at
    each sample, default γ :data:`~uvms.scenario.general.SPATIAL_OBSERVER_SCHEDULED`) or
    ``"rate"`` (``Γ = diag(γ) Λ̂``, default γ
    :data:`~uvms.scenario.general.SPATIAL_OBSERVER_RATE`); in the last two
    ``observer_gamma`` is γ [1/s] per axis. Left out: ``"scheduled"`` on a pose task (m = 6),
    ``"diagonal"`` otherwise; a pose task given ``observer_gamma`` must name its form (the two
    read it in different units).
    ``observer_bandwidth``: the extended-state observer's ω_o [rad/s] (label ``+eso``), one number or
    m (default :class:`~uvms.observers.ESOGains`'s), each below the Nyquist frequency
    ``π/control_period`` (``eso``'s own ``check_settings``).
    """
    if not isinstance(scenario, GeneralScenario):
        raise ValueError(
            f"scenario = a {type(scenario).__name__}: must be a GeneralScenario; a (planar) Scenario "
            "runs with uvms.simulation.closed_loop.simulate"
        )
    controller, observer = parse_label(label)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed = {seed!r}: must be an integer >= 0")
    gains = _named(gains, REGISTRY[controller].gains, "gains", label)
    observer_gains = _named(observer_gains, OBSERVER_REGISTRY[observer].gains, "observer_gains", label)
    m = scenario.task_dim
    machine = machine_defaults(scenario.spec().name)
    values = default_gains(controller, m, machine)
    for name, given in (("gains", gains), ("orientation_gains", orientation_gains)):
        if given is not None and not isinstance(given, Mapping):
            raise ValueError(f"{name} = {given!r}: must be a mapping of gain names to values")
    if orientation_gains is not None and m != 6:
        raise ValueError(
            f"orientation_gains = {dict(orientation_gains)!r}: only a pose task (task_dim = 6) has "
            f"orientation rows; this task has task_dim = {m}"
        )
    if gains is not None:
        values.update(gains)
    if orientation_gains is not None:
        where = f"orientation_gains.{controller}"
        known = per_axis_fields(REGISTRY[controller].gains)
        for name, value in orientation_gains.items():
            if name not in known:
                raise ValueError(
                    f"{where}.{name}: not a per-axis gain of {REGISTRY[controller].gains.__name__} "
                    f"(it has {', '.join(known)})"
                )
            rows = axis_values(
                values.get(name, _type_default(controller, name)), m, f"gains.{controller}.{name}"
            )
            values[name] = (*rows[:3], *axis_values(value, 3, f"{where}.{name}"))
    packed = pack_axes(REGISTRY[controller].gains, values, m, f"gains.{controller}")
    gains_type = REGISTRY[controller].gains
    axes = per_axis_fields(gains_type)
    every = {
        f.name: values[f.name] if f.name in values else _type_default(controller, f.name)
        for f in dataclasses.fields(gains_type)
    }
    named = {n: axis_values(v, m, n) if n in axes else v for n, v in every.items()}
    given = _observer_asked(
        observer,
        label,
        m,
        observer_gains,
        {
            "observer_gamma": observer_gamma,
            "observer_gain": observer_gain,
            "observer_coupling": observer_coupling,
            "observer_bandwidth": observer_bandwidth,
        },
        scenario.control_period,
    )
    packed_observer, observed = resolve_observer(observer, given, m, machine, scenario.control_period)
    return GeneralRun(
        scenario,
        controller,
        observer,
        packed,
        packed_observer,
        int(seed),
        observer_values=observed,
        gain_values=named,
    )


def _named(given: Any, cls: type | None, name: str, label: str) -> Any:
    """Gains given as a gains object (``CSMCGains(K=3.0)``, ``DOGains(...)``) by name; else as given.

    One form for every machine (:func:`uvms.controllers.base.by_name`): the object's every field,
    a per-axis one as its tuple (the paper's (x, y) pair is a 2-axis task's). An object of another
    type than the label's is refused in one line.
    """
    if given is None or isinstance(given, Mapping) or not dataclasses.is_dataclass(given):
        return given
    if cls is None or type(given) is not cls:
        wanted = "no settings" if cls is None else f"a {cls.__name__} (or its settings by name)"
        raise ValueError(f"{name} = {given!r}: label {label!r} takes {wanted}")
    return by_name(given)


ALIASES: Mapping[str, tuple[str, str]] = {
    "observer_gamma": ("do", "Gamma"),
    "observer_gain": ("do", "form"),
    "observer_coupling": ("do", "coupling"),
    "observer_bandwidth": ("eso", "omega"),
}
"""The general face's old observer keywords: keyword → (observer, setting of its gains type)."""


def _check_alias(keyword: str, value: Any, m: int, control_period: float) -> None:
    """An old keyword's value, checked by its observer's own ``check_settings``, named by the keyword.

    ``keyword`` is one of :data:`ALIASES` (``observer_bandwidth``: ``eso``'s ``omega``, refused at
    or above Nyquist as ``observer_bandwidth[a] = ...``), so that no observer's module is imported here.
    """
    key, name = ALIASES[keyword]
    module = OBSERVER_REGISTRY[key].module
    if not hasattr(module, "check_settings"):
        return
    where = f"observer_gains.{key}"
    try:
        module.check_settings({name: value}, m, control_period, where)
    except ValueError as exc:
        raise ValueError(str(exc).replace(f"{where}.{name}", keyword)) from None


def _observer_asked(
    observer: str,
    label: str,
    m: int,
    observer_gains: Mapping[str, Any] | None,
    aliases: Mapping[str, Any],
    control_period: float,
) -> dict[str, Any]:
    """The observer's settings asked by name: ``observer_gains``, with the old keywords folded in.

    The old keywords (:data:`ALIASES`) keep their rules and their words: ``observer_gamma`` and
    ``observer_bandwidth`` are refused for a label without their observer, ``observer_gain`` and
    ``observer_coupling`` are checked for any label (a sweep passes them beside every label) and
    taken by ``do`` alone. A name given both ways is refused.
    """
    if observer_gains is not None and not isinstance(observer_gains, Mapping):
        raise ValueError(f"observer_gains = {observer_gains!r}: must be a mapping of setting names to values")
    given = dict(observer_gains or {})
    gamma, form = aliases["observer_gamma"], aliases["observer_gain"]
    coupling, bandwidth = aliases["observer_coupling"], aliases["observer_bandwidth"]
    if form is None and m == 6 and gamma is not None:
        axis_values(gamma, m, "observer_gamma")  # its length first
        raise ValueError(
            f"observer_gamma = {gamma!r} on a pose task (task_dim = 6) needs observer_gain: "
            "'scheduled' or 'rate' read it as γ [1/s] per axis, 'diagonal' as Γ [kg/s; kg m²/s]"
        )
    if form is not None and form not in GAIN_MODES:
        raise ValueError(f"observer_gain = {form!r}: must be one of {', '.join(map(repr, GAIN_MODES))}")
    if gamma is not None:
        if observer != "do":
            raise ValueError(f"observer_gamma given for a label without the disturbance observer ({label!r})")
        axis_values(gamma, m, "observer_gamma")
    if bandwidth is not None:
        if observer != "eso":
            raise ValueError(f"observer_bandwidth given for a label without the eso observer ({label!r})")
        _check_alias("observer_bandwidth", axis_values(bandwidth, m, "observer_bandwidth"), m, control_period)
    if coupling is not None and not isinstance(coupling, bool):
        raise ValueError(f"observer_coupling = {coupling!r}: must be true or false")
    for keyword, value in aliases.items():
        key, name = ALIASES[keyword]
        if value is None or key != observer:
            continue
        if name in given:
            raise ValueError(f"{keyword} and observer_gains.{name} both given: give one")
        given[name] = value
    return given


def resolve_observer(
    observer: str, given: Mapping[str, Any], m: int, machine: MachineDefaults, control_period: float
) -> tuple[Array, dict[str, Any]]:
    """The packed settings (m × OBS_GAIN_SLOTS) and the settings by name of the run's ``observer``.

    ``given`` maps its gains type's fields to one number (every axis) or m numbers; the names it
    leaves out take the module's ``defaults(given, m, machine)`` if it has one, then its gains
    type's own. Each axis is packed by the gains type (its rules, :func:`pack_axes`), then the
    module's ``check_settings(values, m, control_period)`` runs if it has one (``eso``: below Nyquist). An
    unknown name, or any name for an observer without gains (``none``), is refused in one line.
    """
    spec = OBSERVER_REGISTRY[observer]
    where = f"observer_gains.{observer}"
    if spec.gains is None:
        if given:
            raise ValueError(f"{where}.{next(iter(given))}: the observer {observer!r} has no settings")
        return np.zeros((m, OBS_GAIN_SLOTS)), {}
    module = spec.module
    values = dict(module.defaults(given, m, machine)) if hasattr(module, "defaults") else {}
    values.update(given)
    packed = pack_axes(spec.gains, values, m, where, slots=OBS_GAIN_SLOTS)
    axes = per_axis_fields(spec.gains)
    own = spec.gains()
    resolved = {f.name: values.get(f.name, getattr(own, f.name)) for f in dataclasses.fields(spec.gains)}
    for name in axes:
        value = resolved[name] if name in values else getattr(own, name)[0]  # the type's: alike per axis
        resolved[name] = tuple(float(x) for x in axis_values(value, m, f"{where}.{name}"))
    if hasattr(module, "check_settings"):
        module.check_settings(resolved, m, control_period)
    return packed, resolved


def default_observer_gain(m: int, machine: MachineDefaults | None = None) -> str:
    """The observer gain's form an ``m``-axis task takes unnamed: the ``machine``'s, else the task's.

    :func:`uvms.observers.do.machine_form` on the ``machine`` (:mod:`uvms.simulation.defaults`);
    ``machine`` None: :func:`uvms.observers.do.default_form`, the task's.
    """
    return default_form(m) if machine is None else machine_form(machine, m)


def default_observer_gamma(
    observer_gain: str, m: int, machine: MachineDefaults | None = None
) -> tuple[float, ...]:
    """The observer's default gain per task axis for the form ``observer_gain`` on an ``m``-axis task.

    :func:`uvms.observers.do.default_gamma` of the form on the ``machine`` (:mod:`uvms.simulation.defaults`;
    the diagonal form's Γ on the general machines is
    :data:`~uvms.scenario.general.SPATIAL_OBSERVER_GAMMA`, then
    :data:`~uvms.scenario.general.SPATIAL_OBSERVER_GAMMA_ORIENTATION` [kg m²/s] on a pose
    task's orientation rows). ``machine`` None: the general machines'
    (:data:`uvms.simulation.defaults.SPATIAL`, read at the call). An unknown form is refused.
    """
    machine = machine_defaults("") if machine is None else machine
    return default_gamma(observer_gain, m, machine_diagonal(machine, m))


def _type_default(controller: str, name: str) -> Any:
    """The gains type's own default of a per-axis gain (its first axis: the defaults are alike).

    Its gains' warnings are the packed run's to give (:func:`~uvms.controllers.base.pack_axes`).
    """
    with quiet_gains():
        value = getattr(REGISTRY[controller].gains(), name)
    return value[0] if isinstance(value, tuple) else value


def default_gains(controller: str, m: int, machine: MachineDefaults | None = None) -> dict[str, Any]:
    """The ``machine``'s default gains of ``controller`` on an ``m``-axis task (what ``gains`` leaves out).

    One value per name of its ``gains`` (every axis; the general machines'
    :data:`~uvms.scenario.general.SPATIAL_GAINS`), or on a pose task (m = 6) six per name:
    3 position rows of it, 3 orientation rows of its ``orientation_gains`` (the general machines'
    :data:`~uvms.scenario.general.SPATIAL_ORIENTATION_GAINS`; the gains type's own
    default where either leaves a name out). ``machine`` None: the general machines'
    (:data:`uvms.simulation.defaults.SPATIAL`, read at the call).
    """
    machine = machine_defaults("") if machine is None else machine
    values = dict(machine.gains.get(controller, {}))
    if m != 6:
        return values
    orient = machine.orientation_gains.get(controller, {})
    for name in set(values) | set(orient):
        p = values.get(name, _type_default(controller, name))
        o = orient.get(name, _type_default(controller, name))
        values[name] = (p, p, p, o, o, o)
    return values


def controller_model(scenario: GeneralScenario, seed: int) -> ModelSpec:
    """The controller's model for ``seed``: the true spec perturbed by the scenario's uncertainty.

    By its ``uncertainty_draw``: ``bodies``, :func:`~uvms.scenario.general.perturbed_spec`;
    ``planar``, the paper's machine's parameters (:func:`~uvms.models.planar.planar_params`) drawn
    by :meth:`~uvms.params.UVMSParams.perturbed` (with its ``uncertainty_weights``) as the planar
    scenario's controller model
    (:func:`uvms.simulation.closed_loop.nominal_params`), written back into the spec's bodies.
    """
    model_seq, _ = np.random.SeedSequence(seed).spawn(2)
    rng = np.random.default_rng(model_seq)
    spec = scenario.spec()
    if scenario.uncertainty_draw == "planar":
        w = scenario.uncertainty_weights
        drawn = planar_params(spec).perturbed(
            scenario.uncertainty,
            rng=rng,
            model=scenario.uncertainty_model,
            weights=None if w is None else UncertaintyWeights(*w),
        )
        return replace(spec, bodies=from_planar_params(drawn, spec.name).bodies)
    return perturbed_spec(spec, scenario.uncertainty, rng, scenario.uncertainty_model)


def _frame_pose(tables: Tables, q: Array, frame: str) -> tuple[Array, Array]:
    """``(R, p)`` of ``frame`` at ``q``: its axes (frame → earth) and origin [m]."""
    work = work_array(tables)
    A.kinematics(tables.info, tables.bodies, work, q)
    R = np.empty((3, 3))
    p = np.empty(3)
    A.frame_pose(tables.bodies, tables.frames, work, tables.frame_index[frame], R, p)
    return R, p


def _frame_position(tables: Tables, q: Array, frame: str) -> Array:
    """The origin of ``frame`` at ``q`` [m] by the tables' backend.

    On the planar backend the paper's closed form of its end-effector (eq. 2,
    :func:`~uvms.model.kinematics.end_effector`: what the planar scenario places its vehicle by),
    elsewhere the core's kinematics.
    """
    i0 = tables.info[0]
    if i0["backend"] == PLANAR_BACKEND and tables.frame_index[frame] == i0["planar_tip"]:
        x, y = end_effector(i0["planar"], q)
        return np.array([x, y, 0.0])
    return _frame_pose(tables, q, frame)[1]


def initial_state(
    scenario: GeneralScenario, tables: Tables, spec: ModelSpec | None = None
) -> tuple[Array, Array]:
    """``(q0, v0)``: the joints at the posture, the base placed to put the end-effector on the path.

    The posture is :meth:`~uvms.scenario.GeneralScenario.joint_posture`; ``spec`` the scenario's
    model, if the caller holds it (else it is loaded again). A free base starts at the attitude
    ``initial_attitude`` (level, facing north by default), a planar base at its yaw as ψ, each at
    the position that puts the end-effector at the path's start plus ``initial_offset`` (a planar
    base's x, y; its z is the arm's), both moving as one rigid translation at ``initial_velocity``
    (earth frame; a free base's ``ν₁ = Rᵀ v``, a planar base's ẋ, ẏ), the joints at rest. A fixed
    base stays where it is (the path's start is then the arm's to reach: on a planar or fixed base
    its default centre is the end-effector's initial position,
    :meth:`~uvms.scenario.GeneralScenario.path_spec`). The end-effector's position at the posture
    is the tables' backend's (the paper's closed forms on the planar backend, as the planar
    scenario's :meth:`~uvms.scenario.Scenario.initial_state`).
    """
    nq = int(tables.info[0]["nq"])
    nv = int(tables.info[0]["nv"])
    base = int(tables.info[0]["base"])
    n = len((scenario.spec() if spec is None else spec).bodies) - 1
    q = np.zeros(nq)
    v = np.zeros(nv)
    roll, pitch, yaw = scenario.initial_attitude
    if base == A.FREE:
        q[3:7] = rpy_quaternion(roll, pitch, yaw)
    elif base == A.PLANAR:
        q[2] = yaw
    q[nq - n :] = scenario.joint_posture(spec)
    if base != A.FIXED:
        p = _frame_position(tables, q, scenario.end_effector)
        start = scenario.path_spec().evaluate(0.0)[0, :3]
        k = 3 if base == A.FREE else 2  # a planar base's x, y
        q[:k] = (start[:k] + np.array(scenario.initial_offset[:k])) - p[:k]
        velocity = np.array(scenario.initial_velocity, dtype=np.float64)
        if base == A.FREE:
            R = np.array(quat_rotation(q[3], q[4], q[5], q[6])).reshape(3, 3)  # body → earth
            v[:3] = R.T @ velocity
        else:
            v[:2] = velocity[:2]
    return q, v


def _trimmed(model: Tables, true: Tables) -> Tables:
    """The controller's model with the true weight and buoyancy of every body.

    A vehicle is weighed and trimmed before it dives: its restoring forces are known, while its
    inertia, added mass and damping carry the parameter error. (A 20 % mass error read as a weight
    error would put 27 N of phantom weight on a neutrally buoyant BlueROV2 Heavy.)
    """
    bodies = model.bodies.copy()
    bodies["weight"] = true.bodies["weight"]
    bodies["buoyancy"] = true.bodies["buoyancy"]
    bodies.setflags(write=False)
    return Tables(model.info, bodies, model.frames, model.frame_index)


def desired_orientation(scenario: GeneralScenario, tables: Tables, q0: Array) -> Array:
    """The pose task's desired orientation ``Q_d = (w, x, y, z)`` of the end-effector frame (earth frame).

    ``scenario.orientation`` (roll, pitch, yaw [rad], ``R = R_z R_y R_x``) if set, else the frame's
    orientation at the initial state ``q0``. The kernel reads it only when ``task_dim = 6``.
    """
    from uvms.simulation.orientation import rotation_quaternion

    if scenario.orientation is not None:
        return np.array(rpy_quaternion(*scenario.orientation))
    return np.array(rotation_quaternion(_frame_pose(tables, q0, scenario.end_effector)[0]))


ROW_NAMES = ("x", "y", "z", "ω_x", "ω_y", "ω_z")
"""The task rows of :data:`~uvms.model.multibody.system.TASK_ROWS` by name (earth frame)."""


def disturbance_acceleration(scenario: GeneralScenario, spec: ModelSpec, q0: Array) -> Array:
    """``J M⁻¹ τ_dis`` (m): the task acceleration the constant disturbances give at rest at ``q0``.

    ``τ_dis`` is the scenario's ``disturbance`` on the vehicle and ``joint_disturbance`` on the
    joints; ``M`` and ``J`` are the true model's (``spec``, the scenario's) at ``q0``, the frame's m
    task rows [m/s²; rad/s² on the orientation rows], taken as ``Λ⁻¹ J̄ᵀ τ_dis`` (``J̄ = M⁻¹ Jᵀ Λ``).
    It is what the feedback must overcome at the start, before the observer's estimate has grown:
    a sliding-mode law reaches its surface on row ``a`` only if its switching gain ``K_a`` exceeds
    ``|a_a|`` (the reaching condition, Slotine and Li 1991, §7.1; the current's drag, which grows
    with the motion, is left out).
    """
    body = Multibody(spec)
    ts = body.task_space(q0, np.zeros(body.nv), scenario.end_effector, scenario.task_dim)
    tau = np.zeros(body.nv)
    n = len(spec.bodies) - 1
    nvb = body.nv - n
    tau[:nvb] = scenario.base_disturbance(spec)
    tau[nvb:] = scenario.per_joint("joint_disturbance", n)
    return np.asarray(np.linalg.solve(ts.Lambda, ts.J_bar.T @ tau))


def warn_unreachable(run: GeneralRun, a_dis: Array) -> None:
    """A :class:`~uvms.controllers.GainWarning` per task row whose switching gain is below ``|a_dis|``.

    ``a_dis`` is :func:`disturbance_acceleration`. Only a sliding-mode controller (a gains type
    with ``K``, packed first) is checked; with the observer, the row holds once its estimate has
    grown, if the run survives until then.
    """
    if "K" not in per_axis_fields(REGISTRY[run.controller].gains):
        return
    for a, r in enumerate(TASK_ROWS[run.scenario.task_dim]):
        K = float(run.gains[a, 0])
        if abs(a_dis[a]) > K:
            until = "" if run.observer == "none" else " until the observer's estimate covers it"
            unit = "m/s²" if r < 3 else "rad/s²"
            warnings.warn(
                f"{run.label}: gains.{run.controller}.K on task row {ROW_NAMES[r]} is {K:g} {unit}, below "
                f"the {abs(a_dis[a]):.3g} {unit} that the constant disturbances give that row at the "
                f"initial state (J M⁻¹ τ_dis): its sliding mode cannot be reached{until} "
                "(docs/spatial.md, 'The reaching condition')",
                GainWarning,
                stacklevel=3,
            )


RK4_REAL_BOUND = 2.785
"""RK4's stability interval on the negative real axis, ``|λ| dt <= 2.785`` (Hairer and Wanner,
*Solving ODEs II*, §IV.2, Fig. 2.1: the stability region of the classical 4-stage method)."""


class StepWarning(GainWarning):
    """The RK4 step is too long for a joint of the model: the run will diverge within steps.

    A :class:`~uvms.controllers.GainWarning` (a setting of the run that does not suit the machine),
    so that the command line says it in one line as it says the gains' warnings.
    """


def warn_stiff_joints(scenario: GeneralScenario, spec: ModelSpec, q0: Array) -> None:
    """A :class:`StepWarning` per joint whose friction decays faster than RK4 at ``dt`` can follow.

    A joint's viscous friction ``b_j`` on its effective inertia ``1/(M⁻¹)_jj`` (the true model at
    ``q0``) is the decay rate ``λ_j = b_j (M⁻¹)_jj`` [1/s]; RK4 at step ``dt`` is stable on it only
    while ``λ_j dt <= 2.785`` (:data:`RK4_REAL_BOUND`). The rexrov's forearm roll (300 N m s/rad on
    0.043 kg m²: 7e3 1/s) needs ``dt <= 4e-4 s``; at the default 2 ms its run diverges at the first
    step. A warning, not a refusal: the bound is the joint's alone, the coupled system's differs.
    """
    body = Multibody(spec)
    n = len(spec.bodies) - 1
    inverse = np.diag(np.linalg.inv(body.mass_matrix(q0)))[body.nv - n :]
    for b, m_inv in zip(spec.bodies[1:], inverse, strict=True):
        assert b.joint is not None
        rate = b.joint.friction * m_inv
        if rate * scenario.dt > RK4_REAL_BOUND:
            units = ("N m s/rad", "kg m²") if b.joint.type == "revolute" else ("N s/m", "kg")
            warnings.warn(
                f"model {spec.name!r}: joint {b.name!r} (friction {b.joint.friction:g} {units[0]} on an "
                f"effective inertia of {1.0 / m_inv:.3g} {units[1]}) decays at {rate:.3g} 1/s, faster "
                f"than RK4 at dt = "
                f"{scenario.dt:g} s follows ({RK4_REAL_BOUND / scenario.dt:.3g} 1/s): the run will "
                f"diverge; set dt <= {RK4_REAL_BOUND / rate:.2g} s",
                StepWarning,
                stacklevel=3,
            )


def pack_general(run: GeneralRun, backend: str = "auto") -> tuple[np.ndarray, Tables, Tables]:
    """The kernel's configuration and the tables of the true model and of the controller's model.

    The configuration is one :data:`~uvms.simulation.kernel.CONFIG` record (an array of 1).
    ``backend`` is :func:`~uvms.model.multibody.tables.compile_spec`'s, for both models.
    """
    sc = run.scenario
    spec = sc.spec()
    true = compile_spec(spec, _plant_backend(sc, backend))
    model = _trimmed(compile_spec(controller_model(sc, run.seed), backend), true)
    nq = int(true.info[0]["nq"])
    nv = int(true.info[0]["nv"])
    if nv > SK.MAX_NV or len(spec.thrusters) > SK.MAX_THRUSTERS:
        raise ValueError(
            f"model {spec.name!r}: nv = {nv}, {len(spec.thrusters)} thrusters; the spatial kernel takes "
            f"at most {SK.MAX_NV} and {SK.MAX_THRUSTERS}"
        )
    m = sc.task_dim
    C = np.zeros(1, SK.CONFIG)
    c = C[0]
    c["dt"] = sc.dt
    c["n_sub"] = sc.steps_per_control()
    c["n_ctrl"] = sc.control_samples()
    c["log_every"] = sc.controls_per_log()
    c["bound"] = sc.divergence_bound
    c["nq"] = nq
    c["nv"] = nv
    q0, v0 = initial_state(sc, true, spec)
    n_joints = len(spec.bodies) - 1
    nvb = nv - n_joints  # the base's velocity coordinates: 6 free, 3 planar, 0 fixed
    rows = list(sc.base_rows(spec))  # their rows of a vehicle 6-vector (a planar base: x, y, ψ)
    base = spec.base.joint
    warn_unreachable(run, disturbance_acceleration(sc, spec, q0))
    warn_stiff_joints(sc, spec, q0)
    c["q0"][:nq] = q0
    c["v0"][:nv] = v0
    c["current"] = sc.current()
    c["tau_ext"][:nvb] = sc.base_disturbance(spec)
    c["tau_ext"][nvb:nv] = sc.per_joint("joint_disturbance", n_joints)
    c["q_std"][:nv] = sc.noise.q_std(nv, base)
    c["q_mean"][:nv] = sc.noise.q_mean(nv, base)
    c["v_std"][:nv] = sc.noise.v_std(nv, base)
    c["v_noise_on"] = 1 if np.any(c["v_std"][:nv] > 0.0) else 0
    c["noise_on"] = (
        1 if c["v_noise_on"] or np.any(c["q_std"][:nv] > 0.0) or np.any(c["q_mean"][:nv] != 0.0) else 0
    )
    c["frame"] = true.frame_index[sc.end_effector]
    c["m"] = m
    c["rows"][:m] = TASK_ROWS[m]
    kind, params = sc.path_spec().pack()
    c["path_kind"] = kind
    c["path"] = params
    c["orient_d"] = desired_orientation(sc, true, q0)
    c["settle_tol"][:m] = sc.settle_tolerance
    c["hf_cutoff"] = sc.high_frequency_cutoff()
    c["control"] = 1
    law = REGISTRY[run.controller]
    c["ctrl"] = law.index
    c["ctrl_output"] = law.output
    c["ctrl_restoring"] = 1 if law.restoring else 0
    c["ctrl_view"] = law.view
    c["gains"][:m] = run.gains
    c["obs"] = OBSERVER_REGISTRY[run.observer].index
    c["obs_gains"][:m] = run.observer_gains
    c["null_damping"][:nvb] = np.asarray(sc.null_damping)[rows]
    c["null_damping"][nvb:nv] = sc.per_joint("joint_damping", n_joints)
    c["null_stiffness"][:nvb] = np.asarray(sc.null_stiffness)[rows]
    c["null_stiffness"][nvb:nv] = sc.per_joint("joint_stiffness", n_joints)
    c["null_integral"][:nvb] = np.asarray(sc.null_integral)[rows]
    c["null_bias"] = 1 if sc.null_bias else 0
    c["null_weighting"] = SK.TORQUE_UNITS if sc.null_weighting == "none" else SK.INERTIA_WEIGHTED
    c["null_wrap"][:nv] = _angle_coordinates(spec, nvb)
    c["joint_servo"] = 1 if sc.joint_servo else 0
    c["joint_kp"][nvb:nv], c["joint_kd"][nvb:nv], c["joint_ki"][nvb:nv] = sc.servo_gains(spec)
    c["posture"][:nq] = null_reference(sc, spec, q0)
    c["hold"] = 1 if sc.roll_pitch_hold and base == "free" else 0  # a free base's alone (docs/spatial.md)
    c["hold_kp"] = sc.hold_stiffness
    c["hold_kd"] = sc.hold_damping
    c["effort"][:] = np.inf
    for i, b in enumerate(spec.bodies[1:]):
        assert b.joint is not None
        if b.joint.effort is not None:
            c["effort"][nvb + i] = b.joint.effort
        if b.joint.velocity is not None:
            c["inv_speed"][nvb + i] = 1.0 / b.joint.velocity
    if sc.actuation == "thrusters":
        _pack_thrusters(c, sc, spec)
    else:
        _pack_direct(c, sc, nvb, nv)
    return C, _pack_events(c, sc, spec, true), model


def _plant_backend(sc: GeneralScenario, backend: str) -> str:
    """The true model's backend: ``backend``, but the core for a run with a payload.

    The planar closed forms (:mod:`uvms.model.multibody.backend`) hold the paper's parameters,
    not a body table a payload could change, so a payload run's plant is the general core (which
    they are verified equal to); ``backend = "planar"`` asked with a payload is refused.
    """
    if sc.payload() is None:
        return backend
    if backend == "planar":
        raise ValueError(
            "backend = 'planar': a payload event changes the plant's bodies, which the planar closed "
            "forms do not read; use auto or core"
        )
    return "core"


def _pack_events(c: Any, sc: GeneralScenario, spec: ModelSpec, true: Tables) -> Tables:
    """The events' part of ``c`` (:data:`~uvms.simulation.kernel.EVENTS`), and the plant's tables.

    A payload: the plant's ``bodies`` get a second set of records, those of
    :func:`~uvms.models.payload.with_payload` (its frame, or the task's), which the kernel takes
    from the event's control period on; the controller's model is left as it was (trimmed for the
    machine without it). A thruster loss: its period and index, and, told, the allocation without
    it (:meth:`~uvms.model.thrusters.Allocation.without`). Warns (:func:`warn_sinking`) if the
    payload makes the machine sink faster than its actuators can hold.
    """
    c["payload_k"] = -1
    c["loss_k"] = -1
    c["loss_i"] = -1
    payload = sc.payload()
    if payload is not None:
        frame = sc.end_effector if payload.frame is None else payload.frame
        carried = with_payload(spec, frame, payload.mass, payload.volume, payload.offset)
        warn_sinking(sc, carried, payload)
        bodies = np.concatenate([true.bodies, compile_spec(carried, "core").bodies])
        bodies.setflags(write=False)
        true = Tables(true.info, bodies, true.frames, true.frame_index)
        c["payload_k"] = sc.event_period(payload)
    loss = sc.thruster_loss()
    if loss is not None:
        i = loss.index([t.name for t in spec.thrusters])
        c["loss_k"] = sc.event_period(loss)
        c["loss_i"] = i
        c["loss_told"] = 1 if loss.told else 0
        if loss.told:
            alloc = Allocation.of(spec, sc.thrusters.allocation).without(i)
            nt = len(spec.thrusters)
            k = len(alloc.dofs)
            c["Bc_lost"][:k, :nt] = alloc.B
            c["pinv_lost"][:nt, :k] = alloc.pinv
            c["H_lost"][:nt, :nt] = alloc.H
            c["lo_lost"][:nt] = sc.thrusters.thrust_fraction * alloc.lower
            c["hi_lost"][:nt] = sc.thrusters.thrust_fraction * alloc.upper
    return true


def upward_force(sc: GeneralScenario, spec: ModelSpec) -> float:
    """The most upward force (−Z, body frame, level) the base's actuators can give [N] (inf: no limit).

    Thrusters: ``Σ_i max(−B_Zi T_fwd,i, B_Zi T_rev,i)`` times ``thrust_fraction`` (each thruster at
    whichever limit pushes up; the moments this leaves are not counted, so it is an upper bound);
    direct actuation: the limit on the base's Z. Only a free base carries its weight.
    """
    if sc.actuation == "thrusters":
        B = spec.allocation_matrix()
        alloc = Allocation.of(spec, sc.thrusters.allocation)
        up = np.maximum(-B[2] * alloc.upper, -B[2] * alloc.lower)
        return float(sc.thrusters.thrust_fraction * np.sum(up))
    return float(sc.direct.limits(6)[2])


def warn_sinking(sc: GeneralScenario, carried: ModelSpec, payload: Any) -> None:
    """A :class:`~uvms.scenario.events.PayloadWarning` if the machine with the payload sinks past its thrust.

    ``carried`` is the machine with the payload (:func:`~uvms.models.payload.with_payload`); its wet
    weight ``Σ (m − ρ V) g`` over every body [N, down] is set against :func:`upward_force`. A free
    base only (a planar or fixed base does not carry its weight).
    """
    if carried.base.joint != "free":
        return
    rho, g = carried.water.density, carried.water.gravity
    wet = sum((b.mass - rho * b.volume) * g for b in carried.bodies)
    up = upward_force(sc, carried)
    if wet > up:
        i = next(k for k, e in enumerate(sc.events or ()) if e is payload)
        warnings.warn(
            f"events[{i}]: the payload's wet weight of {payload.wet_weight(rho, g):.3g} N makes "
            f"{carried.name!r} {wet:.3g} N heavier than the water it displaces, above the {up:.3g} N of "
            f"upward force its {sc.actuation} can give: it will sink",
            PayloadWarning,
            stacklevel=3,
        )


def null_reference(sc: GeneralScenario, spec: ModelSpec, q0: Array) -> Array:
    """``q_ref`` of the null-space command's deviation (nq): the start ``q0``, or the scenario's references.

    ``null_base_pose`` (x, y, z, roll, pitch, yaw; a free base's attitude as the quaternion of
    ``R = R_z R_y R_x``, a planar base's x, y and ψ = yaw) on the base's coordinates,
    ``null_posture`` on the joints'; each left out: the start's.
    """
    r = np.array(q0, dtype=np.float64)
    n = len(spec.bodies) - 1
    if sc.null_posture is not None:
        r[r.size - n :] = sc.per_joint("null_posture", n)
    if sc.null_base_pose is not None:
        x, y, z, roll, pitch, yaw = sc.null_base_pose
        if spec.base.joint == "free":
            r[:7] = (x, y, z, *rpy_quaternion(roll, pitch, yaw))
        elif spec.base.joint == "planar":
            r[:3] = (x, y, yaw)
    return r


def _angle_coordinates(spec: ModelSpec, nvb: int) -> npt.NDArray[np.int64]:
    """1 per velocity coordinate that is an angle on the circle: a planar base's ψ, a revolute joint."""
    out = np.zeros(nvb + len(spec.bodies) - 1, dtype=np.int64)
    if spec.base.joint == "planar":
        out[2] = 1
    for i, b in enumerate(spec.bodies[1:]):
        assert b.joint is not None
        out[nvb + i] = 1 if b.joint.type == "revolute" else 0
    return out


def _pack_thrusters(c: Any, sc: GeneralScenario, spec: ModelSpec) -> None:
    """The thrusters' part of the configuration record ``c``: allocation, limits, lag."""
    th = sc.thrusters
    alloc = Allocation.of(spec, th.allocation)
    nt = len(spec.thrusters)
    k = len(alloc.dofs)
    c["n_thr"] = nt
    c["n_dof"] = k
    c["dof_rows"][:k] = [THRUSTER_DOFS["free"].index(d) for d in alloc.dofs]
    c["method"] = SK.BOUNDED if th.allocation == "bounded" else SK.PSEUDO_INVERSE
    c["B"][:, :nt] = spec.allocation_matrix()
    c["Bc"][:k, :nt] = alloc.B
    c["pinv"][:nt, :k] = alloc.pinv
    c["H"][:nt, :nt] = alloc.H
    c["lo"][:nt] = th.thrust_fraction * alloc.lower
    c["hi"][:nt] = th.thrust_fraction * alloc.upper
    tc = np.array([t.time_constant if th.time_constant is None else th.time_constant for t in spec.thrusters])
    decay = lag_factors(tc, sc.dt)
    c["decay"][:nt] = decay
    c["mean_gain"][:nt] = np.where(tc > 0.0, (1.0 - decay) * tc / sc.dt, 0.0)


def _pack_direct(c: Any, sc: GeneralScenario, nvb: int, nv: int) -> None:
    """Direct actuation's part of ``c``: every coordinate's |τ_i| limit and its lag (no thrusters).

    The base's ``direct.limit``; the joints' the tighter of ``direct.joint_limit`` and their effort
    rating (``c["effort"]``, packed before). The lag's factors ``exp(−dt/T)`` and
    ``(1 − e^{−dt/T}) T/dt`` by :func:`math.exp`, the planar kernel's.
    """
    c["n_thr"] = 0
    limit = c["direct_limit"]
    limit[:] = np.inf
    limit[:nvb] = sc.direct.limits(nvb)
    limit[nvb:nv] = np.minimum(sc.direct.joint_limits(nv - nvb), c["effort"][nvb:nv])
    for i in range(nv):
        tc = sc.direct.time_constant if i < nvb else sc.direct.joint_time_constant
        if tc > 0.0:
            decay = math.exp(-sc.dt / tc)
            c["direct_decay"][i] = decay
            c["direct_mean_gain"][i] = (1.0 - decay) * tc / sc.dt


SpatialMetrics = Metrics
"""The old name of the one :class:`uvms.metrics.Metrics` (a general run's): a thin alias."""


SpatialResult = Result
"""The old name of the one :class:`uvms.simulation.result.Result`: a thin alias."""


def kernel_tables(true: Tables, model: Tables) -> tuple[np.ndarray, ...]:
    """The kernel's eight model arguments: the plant's and the controller's tables, each with its work array.

    Each table is a writable copy, as the batch's private copies of a run's rows are
    (:func:`uvms.simulation.batch.run_batch`). Numba compiles a function once per argument type,
    and a read-only array is a type of its own, so the one kind keeps the kernel to one
    compilation: a cold one takes about a minute.
    """
    return (
        *(t.copy() for t in (true.info, true.bodies, true.frames)),
        work_array(true),
        *(t.copy() for t in (model.info, model.bodies, model.frames)),
        work_array(model),
    )


def run_kernel(C: np.ndarray, true: Any, model: Any, seed: int, log: np.ndarray, out: np.ndarray) -> int:
    """One interruptible call of the general kernel: its status (0 done, 1 diverged, 2 interrupted).

    ``true`` and ``model`` are the compiled plant and controller's model, ``C`` the run's
    :data:`~uvms.simulation.kernel.CONFIG`; the sensors' noise stream is the second child of
    ``SeedSequence(seed)`` (the first draws the model error), as in every loop. ``log`` and ``out``
    are filled in place.
    """
    status, _ = call_interruptibly(
        SK.run,
        stop_flag(),
        *kernel_tables(true, model),
        C,
        np.zeros(1, SK.WORK),
        seed_state(np.random.SeedSequence(seed).spawn(2)[1]),
        log,
        out,
        int(C[0]["n_ctrl"]),  # the whole run in one call
    )
    return int(status)


def new_log(sc: GeneralScenario) -> np.ndarray:
    """The whole log of a run of ``sc`` (its :data:`~uvms.simulation.kernel.LOG` rows) if it fits."""
    n_rows = math.ceil(sc.control_samples() / sc.controls_per_log())
    check_memory(
        n_rows * SK.LOG.itemsize * 1.0,
        f"the log of {n_rows:,} rows ({sc.duration:g} s at a log period of {sc.log_period:g} s)",
        "shorten the duration, or set a coarser log_period",
    )
    return np.zeros(n_rows, SK.LOG)


def run_records(run: GeneralRun) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Simulate a resolved run: its status (:func:`run_kernel`'s), ``C``, its log and ``OUT`` records.

    The kernel's :data:`~uvms.simulation.kernel.CONFIG` record array (:func:`pack_general`),
    its :data:`~uvms.simulation.kernel.LOG` rows (all allocated; the first
    ``out[0]["rows"]`` written) and its :data:`~uvms.simulation.kernel.OUT` record array.
    The one way a single run is run: :func:`run_general` reads them into a result.
    """
    C, true, model = pack_general(run)
    log = new_log(run.scenario)
    out = np.zeros(1, SK.OUT)
    status = run_kernel(C, true, model, run.seed, log, out)
    return status, C, log, out


def run_general(run: GeneralRun) -> Result:
    """Simulate a resolved spatial run (raises as :func:`simulate_general` does)."""
    status, C, log, out = run_records(run)
    result = run_result(run, C, log, out)
    if status == 2:
        raise SimulationInterrupted(result.t_end, result)
    if status == 1:
        raise SimulationDiverged(result.t_end, result.q_end, result.v_end, result)
    return result


def run_result(run: GeneralRun, C: np.ndarray, log: np.ndarray, out: np.ndarray) -> Result:
    """What the kernel gave for ``run``: its log and accumulators read into a :class:`Result`.

    ``C`` is the run's :data:`~uvms.simulation.kernel.CONFIG` record array
    (:func:`pack_general`), ``log`` its :data:`~uvms.simulation.kernel.LOG` rows (the
    first ``out[0]["rows"]`` are kept; an empty one for a run that keeps no log) and ``out`` its
    :data:`~uvms.simulation.kernel.OUT` record array, whose status the result carries
    (nothing is raised). The one reader of a run's outputs: :func:`run_general` and the batch
    (:mod:`uvms.simulation.batch`) both use it.
    """
    sc = run.scenario
    spec = sc.spec()  # the true plant's, for the result and the joints' names
    status = int(out[0]["status"])
    o = out[0]
    nq = int(C[0]["nq"])
    nv = int(C[0]["nv"])
    m = sc.task_dim
    T = max(float(o["t_end"]), 1e-300)
    e2 = o["e2"][:m]
    sat_share = float(o["sat_time"]) / T
    pose = m == 6
    inv = 1.0 / T

    def axes(x: Array) -> tuple[float, ...]:
        return tuple(float(v) for v in x[:m])

    tau2 = float(o["tau2"])
    observer = run.observer != "none"
    metrics = Metrics(
        rms=math.sqrt(float(e2[: min(m, 3)].sum()) / T),
        rms_axes=tuple(float(math.sqrt(x * inv)) for x in e2),  # the planar metrics' rounding
        e_max=float(o["e_max"]),
        thrust_energy=float(o["thrust_energy"]),
        saturation_share=sat_share,
        effort_saturation_share=float(o["effort_sat_time"]) / T,
        chattering=sum(float(v) * inv for v in o["tv"][:nv]),  # per second, as Table 1's tooling
        chattering_axes=tuple(float(v) * inv for v in o["tv"][:nv]),
        tau_rms=math.sqrt(float(o["tau2"]) / T),
        max_roll_pitch_deg=math.degrees(float(o["max_tilt"])),
        force_gap=float(o["force_gap"]),
        max_posture_deviation_deg=math.degrees(float(o["max_dev"])),
        completed=status == 0,
        saturated=sat_share > sc.thrusters.saturation_warning,
        l2_axes=axes(np.sqrt(o["e2"])),
        max_axes=axes(o["e_abs_max"]),
        iae_axes=axes(o["iae"]),
        rms_meas_axes=axes(np.sqrt(o["em2"] * inv)),
        l2_meas_axes=axes(np.sqrt(o["em2"])),
        max_meas_axes=axes(o["em_max"]),
        reach_time_axes=axes(np.where(o["reach"] >= 0.0, o["reach"], np.nan)),
        settle_time_axes=axes(o["settle"]),
        observer_rms_axes=axes(np.sqrt(o["obs2"] * inv) if observer else np.full(m, np.nan)),
        control_energy=float(o["energy"]),
        peak_tau=math.sqrt(float(o["peak2"])),
        hf_share=float(o["hf2"]) / tau2 if tau2 > 0 else math.nan,
        rms_orientation_deg=math.degrees(math.sqrt(float(o["rot2"]) / T)) if pose else None,
        max_orientation_deg=math.degrees(float(o["rot_max"])) if pose else None,
        **_speed_metrics(spec, C[0]["inv_speed"][:nv], o["v_max"][:nv], float(o["overspeed_time"]) / T),
    )
    result = Result(
        run=run,
        spec=spec,
        log=log[: int(o["rows"])],
        metrics=metrics,
        status=("completed", "diverged", "interrupted")[status],
        t_end=float(o["t_end"]),
        q_end=o["q_end"][:nq].copy(),
        v_end=o["v_end"][:nv].copy(),
    )
    return result


def _speed_metrics(spec: ModelSpec, inv_speed: Array, v_max: Array, share: float) -> dict[str, Any]:
    """``max_joint_speed_ratio``, ``overspeed_share`` and ``fastest_joint``; empty with no rated joint."""
    rated = np.flatnonzero(inv_speed > 0.0)
    if rated.size == 0:
        return {}
    ratio = v_max[rated] * inv_speed[rated]
    k = int(np.argmax(ratio))
    nvb = len(inv_speed) - (len(spec.bodies) - 1)  # the base's velocities come first
    return {
        "max_joint_speed_ratio": float(ratio[k]),
        "overspeed_share": share,
        "fastest_joint": spec.bodies[1 + int(rated[k]) - nvb].name,
    }


def simulate_general(
    scenario: GeneralScenario | None = None,
    label: str = "nftsmc+do",
    *,
    seed: int = 0,
    gains: Mapping[str, Any] | None = None,
    observer_gamma: float | Sequence[float] | None = None,
    orientation_gains: Mapping[str, Any] | None = None,
    observer_gain: str | None = None,
    observer_coupling: bool | None = None,
    observer_bandwidth: float | Sequence[float] | None = None,
    observer_gains: Mapping[str, Any] | None = None,
) -> Result:
    """Simulate ``label`` (e.g. ``"csmc"``, ``"nftsmc+do"``) on a spatial scenario with ``seed``.

    ``scenario`` defaults to :func:`uvms.scenario.spatial`; the settings are
    :func:`resolve_general`'s (``observer_gains``: the observer's, by name). Raises
    :class:`~uvms.errors.SimulationDiverged` (carrying the partial :class:`Result` as
    ``.result``) if the state leaves the scenario's bound or the controller's model turns
    singular, and :class:`~uvms.errors.SimulationInterrupted` on Ctrl-C (carrying it too).
    """
    if scenario is None:
        scenario = GeneralScenario()
    return run_general(
        resolve_general(
            scenario,
            label,
            seed=seed,
            gains=gains,
            observer_gamma=observer_gamma,
            orientation_gains=orientation_gains,
            observer_gain=observer_gain,
            observer_coupling=observer_coupling,
            observer_bandwidth=observer_bandwidth,
            observer_gains=observer_gains,
        )
    )


# --- the old names, kept so that users' scripts keep working (thin aliases of the one path) ------

SpatialRun = GeneralRun
"""The old name of :class:`GeneralRun`."""
simulate_spatial = simulate_general
"""The old name of :func:`simulate_general` (docs/spatial.md shows it)."""
run_spatial = run_general
"""The old name of :func:`run_general`."""
resolve_spatial = resolve_general
"""The old name of :func:`resolve_general`."""
pack_spatial = pack_general
"""The old name of :func:`pack_general`."""
