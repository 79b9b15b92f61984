"""What the controllers share: ``sig``, ``sat``, the gains' shapes, the law's shape, its view and its state.

Every controller here is a task-space law on each task axis (EQUATIONS.md §3). The kernel calls one
compiled function per axis and control period, ``law(g, x, a) -> (s, u, ∂s/∂ė, x')`` (through the
generated dispatch :func:`uvms.controllers.law`), where ``g`` is that axis' packed gains ``[K, Φ,
c2, ..., c7]`` (:data:`GAIN_SLOTS`; the kernel reads ``Φ`` at slot 1 for the reaching time), ``x``
the axis' controller state, :data:`STATE_SLOTS` numbers that the kernel zeroes at the start of a run
and keeps between periods (the law returns the new state, it never writes it), and ``a`` the
:class:`AxisView`, everything a per-axis law may read: the time, the control period, the error and
its rate, the desired rate and acceleration, the measured task rate and the restoring force of the
nominal model on the axis. A module says what its ``u`` is by its ``OUTPUT`` (:data:`OUTPUTS`):

- ``"acceleration"`` (the default, every sliding law): ``u = v`` [m/s², rad/s² on orientation rows],
  a commanded task acceleration, and the kernel forms ``F_μ = Λ̂ v + N̂_μ − τ̂_dis``; for the
  sliding-mode family ``v = μ̈_d + a(e, ė) + K sat(s, Φ)``;
- ``"force"``: ``u`` [N, N m on orientation rows] is the task-space force itself, feed-forward
  included, and the kernel forms ``F_μ = u − τ̂_dis`` (``pid``: ``u = K_p e + K_i ∫e + K_d (μ̇_d −
  μ̇) + r̂_μ``). The law adds the restoring force ``r̂_μ`` itself, so that it decides how.

``r̂_μ = J̄ᵀ ĝ(q_m)`` (the axis' row) is computed only for a module that sets ``RESTORING = True``
(the kernel's ``ctrl_restoring``): every other law reads ``a.r = 0`` and costs nothing more.

A controller module gives one of two things:

- only ``surface(g, e, ė) -> (s, a, ∂s/∂ė)``: a memoryless sliding law, whose ``v`` is
  :func:`sliding` of its surface (``csmc``, ``ntsmc``, ``nftsmc``, ``ctc``);
- ``surface`` and its own ``step(g, x, a) -> (s, u, ∂s/∂ė, x')``: a law with state
  (``stsmc`` integrates a sign, ``pid`` the error) or of another output, which may use the
  surfaces of the family as helpers.

``surface`` is always there: the observer's coupling term (eq. 20) needs ``∂s/∂ė`` and the
reaching-time metric ``s``.

**A law that sees the whole task** (``VIEW = "task"``; :data:`VIEWS`) is called once per control
period, not per axis, with a :class:`TaskView` ``o`` of everything a controller may know: the time,
the desired and measured task coordinates and rates, the measured joint state ``q_m, v_m`` and the
nominal model's ``Λ̂, N̂_μ, J, J̄, P_N`` and ``τ̂_dis`` (the very observation a Python controller
gets, :class:`uvms.Simulator`, under the same names; and ``ĝ(q_m)``, the nominal restoring
forces). It gives

- ``step(G, X, o, u, s, ds) -> None``: it writes its command into ``u`` and its sliding variable
  and ``∂s/∂ė`` into ``s`` and ``ds`` (m each, zeroed before the call; they feed the reaching time,
  the log's ``s`` and ``V``, and the observer's coupling term), and updates its state ``X`` in
  place. ``u`` is what its ``OUTPUT`` says: ``"force"``, the task-space force ``F_μ`` (m), to
  which the kernel adds the null-space command ``P_N τ₀`` (a law that wants the observer subtracts
  ``o.tau_hat`` itself); or ``"generalized"``, generalized forces τ (nv), applied as they are (a
  joint-space law; the observer then takes ``F_μ = J̄ᵀ τ``). The same two commands a Python
  controller gives (``F_mu``, ``tau``);
- optionally ``init(G, X, o) -> None``: called once, at the first period before ``step``, with the
  first view; it sets the state from it (``X`` is zeroed before).

``G`` is the gains table, ``MAX_AXES × GAIN_SLOTS``, the first ``m`` rows the law's packed gains
per task axis (slot 1 ``Φ``, the reached band of the reaching time, as for every law), ``X`` the
state, ``MAX_AXES × STATE_SLOTS`` numbers, laid out as the law likes. The view's arrays are the
kernel's own: a law reads them and never writes them. Its module needs no ``surface``. An axis law
always starts from zero state; a law that needs its first sample takes the task view.
"""

from __future__ import annotations

import contextlib
import dataclasses
import typing
import warnings
from collections.abc import Iterator, Mapping
from numbers import Real
from types import ModuleType
from typing import Annotated, Any, NamedTuple

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.fields import POSITIVE, OddInteger, PerAxis, check, exponent_ratio, refuse, to_dict

GAIN_SLOTS = 8
"""Packed gains per axis: ``[K, Φ, c2, ..., c7]``; a controller uses as many ``c`` as it needs."""

STATE_SLOTS = 4
"""Controller state per task axis: a law keeps at most this many numbers on an axis (``stsmc`` one,
its integral ``z``; ``pid`` one, its clamped integral ``I``). The kernel holds them in its work
record, ``MAX_AXES × STATE_SLOTS`` float64, zeroed at the start of every run; a law that needs more
raises this number (and every kernel recompiles)."""

CONFIG = np.dtype([("index", np.int64), ("gains", np.float64, (2, GAIN_SLOTS))])
"""A controller's record in the kernel's configuration: its kernel index (``ControllerSpec.index``)
and its gains, one row per task axis (x, y) as :func:`pack_rows` lays them out."""

Array = npt.NDArray[np.float64]
"""A float array of the kernel: a task-view law's gains table ``G``, its state ``X``, its outputs."""
Pair = tuple[float, float]
GainRow = npt.NDArray[np.float64] | tuple[float, ...]
"""One axis' packed gains, as an array or a tuple (the kernel passes tuples: no reference counts)."""
State = tuple[float, float, float, float]
"""One axis' controller state, :data:`STATE_SLOTS` numbers passed and returned as values."""
ZERO_STATE: State = (0.0, 0.0, 0.0, 0.0)
"""The state every run starts from."""


ACCELERATION, FORCE, GENERALIZED = 0, 1, 2
OUTPUTS = {"acceleration": ACCELERATION, "force": FORCE, "generalized": GENERALIZED}
"""What a law's ``u`` is, by the name a module gives as its ``OUTPUT``: the kernel's ``ctrl_output``.
An axis law gives an acceleration or a force, a task-view law a force or generalized forces."""

AXIS, TASK = 0, 1
VIEWS = {"axis": AXIS, "task": TASK}
"""How a law is called, by the name a module gives as its ``VIEW``: the kernel's ``ctrl_view``.
``"axis"`` (the default): once per task axis with its :class:`AxisView`; ``"task"``: once per
period with the whole :class:`TaskView`."""

VIEW_OUTPUTS = {AXIS: ("acceleration", "force"), TASK: ("force", "generalized")}
"""The outputs each view allows."""


class AxisView(NamedTuple):
    """What a per-axis law may read at a control sample (all floats, passed by value).

    The kernel builds one per task axis ``a`` and period; a law reads the fields it needs by name,
    so a field added here later leaves every law as it is. Units: [m, m/s, m/s², N] on position
    rows, [rad, rad/s, rad/s², N m] on a pose task's orientation rows.
    """

    t: float
    """Time of the sample [s]."""
    Tc: float
    """Control period T_c [s]."""
    e: float
    """Error ``μ_d − μ_m`` of the measured task coordinate (orientation rows: the quaternion error e_o)."""
    ed: float
    """Error rate ``ė = μ̇_d − μ̇_m``."""
    dd: float
    """Desired task acceleration ``μ̈_d`` (orientation rows: 0)."""
    mu_dot_d: float
    """Desired task rate ``μ̇_d`` (orientation rows: ``ω_d = 0``)."""
    mu_dot: float
    """Measured task rate ``μ̇_m = J(q_m) v_m`` (the axis' row; sensor noise included)."""
    r: float
    """Restoring force of the nominal model on the axis, ``(J̄ᵀ ĝ(q_m))_a`` [N, N m]: ĝ is weight and
    buoyancy on the left-hand side of ``M v̇ + n = τ``, so a law adds ``+r`` to hold them. 0 unless
    the module sets ``RESTORING = True``."""


class TaskView(NamedTuple):
    """What a task-view law may read at a control sample: the Python controller's observation.

    ``m`` task rows (earth frame: x, y[, z][, ω_x, ω_y, ω_z]), ``nq``, ``nv`` coordinates; what is
    measured is seen through the sensors (their noise and bias), every model quantity is the
    controller's nominal model's (perturbed by the scenario's uncertainty, no current, no
    disturbance). Its field names (without ``Tc``) are :data:`uvms.Simulator.observation_names`.
    """

    t: float
    """Time of the sample [s]."""
    Tc: float
    """Control period T_c [s]."""
    mu_d: Array
    """Desired μ_d (m,) [m] (orientation rows: 0)."""
    mu_d_dot: Array
    """Desired μ̇_d (m,) [m/s] (orientation rows: 0)."""
    mu_d_ddot: Array
    """Desired μ̈_d (m,) [m/s²] (orientation rows: 0)."""
    mu: Array
    """Measured μ (m,) [m] (orientation rows: −e_o [rad])."""
    mu_dot: Array
    """Measured μ̇ = J v_m (m,) [m/s; rad/s]."""
    e: Array
    """Measured error μ_d − μ (m,) [m] (orientation rows: e_o [rad])."""
    e_dot: Array
    """Measured error rate μ̇_d − μ̇ (m,) [m/s] (orientation rows: −ω [rad/s])."""
    q: Array
    """Measured configuration q_m (nq,) [m, rad; a free base's attitude a quaternion]."""
    v: Array
    """Measured velocities v_m (nv,) [m/s, rad/s]."""
    Lam: Array
    """Λ̂ (m, m), the task-space inertia [kg; kg m²]."""
    N_mu: Array
    """N̂_μ (m,), the task-space bias forces [N; N m]."""
    J: Array
    """J (m, nv), the task Jacobian."""
    Jbar: Array
    """J̄ = M̂⁻¹ Jᵀ Λ̂ (nv, m), its dynamically consistent inverse."""
    P_N: Array
    """P_N = I − Jᵀ J̄ᵀ (nv, nv), the null-space projector."""
    g: Array
    """ĝ(q_m) (nv,), the nominal model's restoring forces, weight and buoyancy, on the left-hand side
    of ``M v̇ + n = τ`` [N, N m]: a law adds ``+ĝ`` to hold them (its task part ``J̄ᵀ ĝ`` is in N̂_μ
    already; ``P_N ĝ`` is the null space's)."""
    tau_hat: Array
    """τ̂_dis (m,) of the label's observer [N; N m] (0 without one)."""


def axis_view(
    e: float,
    ed: float = 0.0,
    dd: float = 0.0,
    Tc: float = 1e-3,
    t: float = 0.0,
    mu_dot_d: float = 0.0,
    mu_dot: float | None = None,
    r: float = 0.0,
) -> AxisView:
    """An :class:`AxisView` from Python (tests, scripts): ``μ̇_m`` left out is ``μ̇_d − ė``."""
    md = mu_dot_d - ed if mu_dot is None else mu_dot
    return AxisView(float(t), float(Tc), float(e), float(ed), float(dd), float(mu_dot_d), float(md), float(r))


def declared_view(module: ModuleType) -> int:
    """:data:`VIEWS` of a controller module's ``VIEW`` (``"axis"`` when it has none); else one line."""
    name = getattr(module, "VIEW", "axis")
    if name not in VIEWS:
        raise ValueError(
            f"controller {module.__name__}: VIEW = {name!r}; must be one of {', '.join(map(repr, VIEWS))}"
        )
    return VIEWS[name]


def declared_output(module: ModuleType) -> tuple[int, bool]:
    """``(output, restoring)`` that a controller module declares.

    :data:`OUTPUTS` of its ``OUTPUT`` (``"acceleration"`` for an axis law that has none, ``"force"``
    for a task-view one) and its ``RESTORING`` (False when it has none); an ``OUTPUT`` its
    ``VIEW`` does not allow (:data:`VIEW_OUTPUTS`) is refused in one line, as is ``RESTORING`` on a
    task-view law (it has no per-axis ``r̂_μ``).
    """
    view = declared_view(module)
    allowed = VIEW_OUTPUTS[view]
    name = getattr(module, "OUTPUT", allowed[0])
    if name not in allowed:
        raise ValueError(
            f"controller {module.__name__}: OUTPUT = {name!r}; a law of VIEW = "
            f"{getattr(module, 'VIEW', 'axis')!r} must give one of {', '.join(map(repr, allowed))}"
        )
    restoring = bool(getattr(module, "RESTORING", False))
    if restoring and view == TASK:
        raise ValueError(
            f"controller {module.__name__}: RESTORING = True; a law of VIEW = 'task' reads no r̂_μ "
            "(RESTORING is for an axis law)"
        )
    return OUTPUTS[name], restoring


class GainWarning(UserWarning):
    """A gain is allowed but breaks a condition the paper states (e.g. γ ≤ p/q)."""


@contextlib.contextmanager
def quiet_gains() -> Iterator[None]:
    """A block that says no :class:`GainWarning`: of gains already warned of, or documented defaults.

    The one way the package builds again gains whose warnings were said once (a file's, as it
    loaded; the paper's γ = 1.4 <= p/q, documented): other warnings pass as before.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        yield


@contextlib.contextmanager
def gain_messages() -> Iterator[list[str]]:
    r"""A block whose :class:`GainWarning`\ s are taken, not said: their messages, each once, in order.

    The list it gives is filled as the block ends, also when the block raises (the warning that
    foretold a diverging run is kept), for the caller to say as it says things (a CLI's
    ``warning:`` line, once per sweep). Every other warning of the block goes on as if the block
    were not there.
    """
    found: list[str] = []
    others: list[warnings.WarningMessage] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", GainWarning)
            try:
                yield found
            finally:
                for w in caught:
                    if not issubclass(w.category, GainWarning):
                        others.append(w)
                    elif str(w.message) not in found:
                        found.append(str(w.message))
    finally:
        for w in others:  # under the caller's filters again, as they would have been said
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno, source=w.source)


@jit
def sig(x: float, a: float) -> float:
    """``sig^a(x) = |x|^a sign(x)`` (EQUATIONS.md notation); odd, finite for negative ``x``."""
    if x > 0.0:
        return float(x**a)
    if x < 0.0:
        return -float((-x) ** a)
    return 0.0


@jit
def sat(s: float, phi: float) -> float:
    """Boundary-layer saturation (eq. 13): ``sign(s)`` outside ``|s| > Φ``, ``s / Φ`` inside."""
    if s > phi:
        return 1.0
    if s < -phi:
        return -1.0
    return s / phi


@jit
def sliding(
    surf: tuple[float, float, float], g: GainRow, dd: float, x: State
) -> tuple[float, float, float, State]:
    """The sliding family's law on one axis from its surface ``(s, a, ∂s/∂ė)``: ``(s, v, ∂s/∂ė, x)``.

    An acceleration law (:data:`ACCELERATION`).

    ``v = μ̈_d + a + K sat(s, Φ)`` [m/s²] (``dd`` is ``μ̈_d``, ``K, Φ = g[0], g[1]``), summed in
    this order (the paper's Table 1 bit for bit); the state passes unchanged.
    """
    s, a, ds = surf
    return s, dd + a + g[0] * sat(s, g[1]), ds, x


PerAxisGain = Annotated[Pair, PerAxis(POSITIVE)]
"""A per-axis gain, > 0 on each axis: two numbers (x, y), or one for both."""
Exponent = Annotated[int, OddInteger()]
"""An exponent p or q of a terminal surface: a positive odd integer."""


def check_gains(gains: Any) -> None:
    """Validate a gains dataclass: its settings, then ``1 < p/q < 2`` if it has exponents."""
    check(gains)
    if hasattr(gains, "p") and hasattr(gains, "q"):
        problem = exponent_ratio(gains.p, gains.q)
        if problem is not None:
            raise refuse(gains, problem)


def pack_rows(gains: Any, extra: tuple[str, ...], scalars: tuple[float, ...] = ()) -> npt.NDArray[np.float64]:
    """Pack ``[K, Φ, *extra per axis, *scalars]`` into the 2 × :data:`GAIN_SLOTS` kernel array."""
    out = np.zeros((2, GAIN_SLOTS))
    for axis in range(2):
        row = [gains.K[axis], gains.Phi[axis], *(getattr(gains, n)[axis] for n in extra), *scalars]
        out[axis, : len(row)] = row
    return out


gains_to_dict = to_dict
"""Plain-typed dict of a gains dataclass (pairs as lists): :func:`uvms.fields.to_dict`."""


def per_axis_fields(gains_type: type) -> tuple[str, ...]:
    """The fields of a gains dataclass that are per task axis (annotated :class:`~uvms.fields.PerAxis`)."""
    hints = typing.get_type_hints(gains_type, include_extras=True)
    return tuple(
        f.name
        for f in dataclasses.fields(gains_type)
        if any(isinstance(x, PerAxis) for x in getattr(hints[f.name], "__metadata__", ()))
    )


def axis_values(value: Any, m: int, where: str) -> tuple[Any, ...]:
    """``value`` on ``m`` task axes: one number (for every axis) or a sequence of ``m`` numbers.

    A sequence of another length is refused with a ``ValueError`` that names ``where``.
    """
    if not isinstance(value, bool) and isinstance(value, Real):
        return (value,) * m
    if isinstance(value, str | bytes | Mapping) or not isinstance(value, typing.Sequence | np.ndarray):
        raise ValueError(f"{where} = {value!r}: must be one number or {m} numbers (one per task axis)")
    items = tuple(np.asarray(value).tolist()) if isinstance(value, np.ndarray) else tuple(value)
    if len(items) != m:
        raise ValueError(
            f"{where} = {list(items)!r}: must be one number or {m} numbers (one per task axis), "
            f"not {len(items)}"
        )
    return items


def pack_axes(
    gains_type: type, values: Mapping[str, Any], m: int, where: str, slots: int = GAIN_SLOTS
) -> npt.NDArray[np.float64]:
    """The m × ``slots`` kernel rows of a controller's gains on an m-axis task (or an observer's).

    ``values`` maps the gains dataclass's fields to values: a per-axis field takes one number (for
    every axis) or ``m`` numbers; any other field (an exponent) one value; a missing field takes its
    default. Each axis' row is the dataclass's own packing of that axis' values (so each is
    validated by its own rules and packed exactly as the planar kernel packs it); an unknown field
    or a per-axis value of the wrong length is refused naming ``where.field``. ``slots``: the
    width of a row, :data:`GAIN_SLOTS` for a controller, an observer's
    :data:`~uvms.observers.base.OBS_GAIN_SLOTS`.
    """
    known = [f.name for f in dataclasses.fields(gains_type)]
    unknown = [k for k in values if k not in known]
    if unknown:
        raise ValueError(
            f"{where}.{unknown[0]}: not a gain of {gains_type.__name__} (it has {', '.join(known)})"
        )
    axes = per_axis_fields(gains_type)
    per = {n: axis_values(values[n], m, f"{where}.{n}") for n in axes if n in values}
    scalars = {n: v for n, v in values.items() if n not in axes}
    out = np.zeros((m, slots))
    seen: set[str] = set()
    for a in range(m):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            g = gains_type(**{n: v[a] for n, v in per.items()}, **scalars)
        for w in caught:  # once per run of axes, not once per axis
            if str(w.message) not in seen:
                seen.add(str(w.message))
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        out[a] = g.pack()[0]
    return out


def by_name(gains: Any) -> dict[str, Any]:
    """A gains dataclass's fields by name (a per-axis one as its tuple): the general face's form.

    ``CSMCGains(K=3.0)`` → ``{"K": (3.0, 3.0), "Phi": (0.05, 0.05), "lam": (1.0, 1.0)}``: the
    mapping that :func:`uvms.simulation.general.resolve_general` (and every layer above it: sweeps,
    studies, the benchmark) takes for the same run.
    """
    return {f.name: getattr(gains, f.name) for f in dataclasses.fields(gains)}
