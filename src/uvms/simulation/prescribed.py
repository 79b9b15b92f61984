"""Prescribed joint motion: chosen joints follow a trajectory, the rest of the machine responds.

``replay(model, trajectory)`` runs the core's dynamics partitioned into prescribed and free
coordinates (:mod:`uvms.simulation.prescribed_kernel` has the equations and the integration):
the free coordinates' accelerations come from the prescribed ones, and the torques that the
prescribed motion needs are reported, ``τ_p = M_pf v̇_f + M_pp v̇_p + n_p`` (what the arm's
actuators must give).

**Hold.** Base velocity coordinates named in ``hold`` are prescribed at zero velocity and zero
acceleration: an ideal hold, infinitely stiff and exact, as if a controller held them perfectly.
Its generalized force (the force or moment the holding controller must give, body axes for a free
base) is reported as ``tau_hold``. A free base's coordinates are the body-frame ν of Fossen
(``u v w p q r``; the names ``surge sway heave roll pitch yaw`` are the same six), so holding
``p q r`` keeps the attitude constant, and holding ``u v w`` keeps the position; holding some of
them holds those body-frame rates (not earth-frame angles). A planar base has ``x y yaw``
(earth frame). Chosen over a stiff PD on the pose: the PD needs gains (a choice the sources do not
make) and a step small enough for its stiffness, while the exact hold needs neither and reports
the force directly.

**Settle.** With ``settle = T_s > 0`` the run starts at ``t_start − T_s`` with the prescribed
joints held at their values at ``t_start`` (zero rate) and the base free (or held), so that it
comes to rest under weight and buoyancy before the log starts. The result's time is the
trajectory's own clock throughout (negative offsets from ``t_start`` during the settle).

**Checks, before any work.** A joint the model does not have, a joint not in the trajectory, a
sample outside a joint's position limits (``Joint.lower``, ``Joint.upper``) are refused in one line;
a trajectory faster than a joint's rated speed (``Joint.velocity``) is warned
(:class:`JointSpeedWarning`), not refused: the plant does not limit joint speeds.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms.errors import SimulationDiverged, SimulationInterrupted
from uvms.model.multibody.system import Multibody
from uvms.models import ModelSpec, preset
from uvms.simulation import prescribed_kernel as PK
from uvms.simulation.budget import check_memory
from uvms.simulation.interrupt import call_interruptibly, stop_flag
from uvms.simulation.joint_trajectory import JointTrajectory
from uvms.simulation.orientation import rpy_quaternion

__all__ = [
    "BASE_COORDINATES",
    "JointSpeedWarning",
    "ReplayResult",
    "base_rpy",
    "coordinate_names",
    "initial_pose",
    "replay",
]

Array = npt.NDArray[np.float64]

BASE_COORDINATES: dict[str, tuple[str, ...]] = {
    "free": ("u", "v", "w", "p", "q", "r"),
    "planar": ("x", "y", "yaw"),
    "fixed": (),
}
"""The base's velocity coordinates by base joint, the names ``hold`` takes."""

_ALIASES = {"surge": "u", "sway": "v", "heave": "w", "roll": "p", "pitch": "q", "yaw": "r"}
"""Other names of a free base's ν (Fossen's: surge, sway, heave, roll, pitch, yaw rates)."""

STATUSES = ("completed", "diverged", "interrupted")
BOUND = 1e6
"""Divergence bound on every |q_i|, |v_i|."""


class JointSpeedWarning(UserWarning):
    """A prescribed trajectory is faster than a joint's rated speed (``Joint.velocity``).

    ``joint`` names it and ``ratio`` is its largest ``|q̇| / velocity``, so a caller can say many
    of them in one line.
    """

    def __init__(self, message: str, joint: str = "", ratio: float = 0.0) -> None:
        super().__init__(message)
        self.joint = joint
        self.ratio = ratio


def coordinate_names(spec: ModelSpec) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Names of ``q``'s and ``v``'s entries: the base's, then each joint (its child body's name)."""
    joints = tuple(b.name for b in spec.bodies[1:])
    base = spec.base.joint
    if base == "free":
        return ("x", "y", "z", "qw", "qx", "qy", "qz", *joints), (*BASE_COORDINATES["free"], *joints)
    if base == "planar":
        return ("x", "y", "yaw", *joints), ("x", "y", "yaw", *joints)
    return joints, joints


def initial_pose(
    model: ModelSpec | str,
    position: Sequence[float] = (0.0, 0.0, 0.0),
    rpy_deg: Sequence[float] = (0.0, 0.0, 0.0),
) -> Array:
    """A configuration ``q`` with the base at ``position`` [m] and roll, pitch, yaw ``rpy_deg`` [deg].

    Free base: Fossen's ZYX angles (``R = R_z(ψ) R_y(θ) R_x(φ)``) as a unit quaternion; planar base:
    ``x, y`` and the yaw; joints at 0.
    """
    spec = _spec(model)
    q = Multibody(spec).neutral()
    pos = [float(x) for x in position]
    rpy = [math.radians(float(a)) for a in rpy_deg]
    if len(pos) != 3 or len(rpy) != 3 or not all(math.isfinite(x) for x in pos + rpy):
        raise ValueError(f"position = {position!r}, rpy_deg = {rpy_deg!r}: must be 3 finite numbers each")
    if spec.base.joint == "free":
        q[0:3] = pos
        q[3:7] = rpy_quaternion(*rpy)
    elif spec.base.joint == "planar":
        q[0:3] = (pos[0], pos[1], rpy[2])
    return q


def base_rpy(base: str, q: Array) -> tuple[Array, Array, Array]:
    """Roll, pitch, yaw [deg] of the base over the rows of ``q`` (Fossen ZYX); zeros where it has none."""
    n = q.shape[0]
    zero = np.zeros(n)
    if base == "free":
        w, x, y, z = (q[:, i] for i in range(3, 7))
        roll = np.arctan2(2 * (y * z + x * w), 1 - 2 * (x * x + y * y))
        pitch = np.arcsin(np.clip(-2 * (x * z - y * w), -1.0, 1.0))
        yaw = np.arctan2(2 * (x * y + z * w), 1 - 2 * (y * y + z * z))
        return np.degrees(roll), np.degrees(pitch), np.degrees(yaw)
    if base == "planar":
        return zero, zero.copy(), np.degrees(q[:, 2])
    return zero, zero.copy(), zero.copy()


@dataclass(frozen=True)
class ReplayResult:
    """One replay: the decimated log of the state and the prescribed coordinates' forces.

    ``t`` [s] on the trajectory's clock; ``q`` (n × nq) and ``v`` (n × nv) the state
    (:class:`uvms.Multibody`'s conventions); ``tau_joint`` (n × len(joints)) the generalized forces
    the prescribed joints need [N m, or N]; ``tau_hold`` (n × len(held)) those the hold needs
    [N, N m; body axes for a free base]; ``roll``, ``pitch``, ``yaw`` the base's attitude [deg].
    """

    spec: ModelSpec
    joints: tuple[str, ...]
    held: tuple[str, ...]
    t: Array
    q: Array
    v: Array
    tau_joint: Array
    tau_hold: Array
    roll: Array
    pitch: Array
    yaw: Array
    status: str
    t_end: float
    settings: Mapping[str, Any] = field(default_factory=dict)
    max_speed_ratio: float | None = None
    """The largest ``|q̇_j| / velocity_j`` of the trajectory over the rated joints (None: none rated)."""

    def to_frame(self) -> Any:
        """The log as a ``pandas.DataFrame`` of the log schema's columns (:data:`uvms.simulation.log.SCHEMA`).

        Columns: ``t`` [s]; ``roll_deg``, ``pitch_deg``, ``yaw_deg``; ``q_<name>`` for every
        configuration coordinate (free base ``x, y, z`` [m], ``qw … qz``; joints by name [rad, m]);
        ``nu_<name>`` for every velocity coordinate (``u, v, w`` [m/s], ``p, q, r`` [rad/s], joint
        rates); ``tau_<joint>`` [N m, N] of the prescribed joints; ``tau_hold_<name>`` of the hold.
        """
        import pandas as pd

        qn, vn = coordinate_names(self.spec)
        cols: dict[str, Any] = {
            "t": self.t,
            "roll_deg": self.roll,
            "pitch_deg": self.pitch,
            "yaw_deg": self.yaw,
        }
        for i, n in enumerate(qn):
            cols[f"q_{n}"] = self.q[:, i]
        for i, n in enumerate(vn):
            cols[f"nu_{n}"] = self.v[:, i]
        for i, n in enumerate(self.joints):
            cols[f"tau_{n}"] = self.tau_joint[:, i]
        for i, n in enumerate(self.held):
            cols[f"tau_hold_{n}"] = self.tau_hold[:, i]
        return pd.DataFrame(cols)


def _spec(model: ModelSpec | str) -> ModelSpec:
    if isinstance(model, ModelSpec):
        return model
    if isinstance(model, str):
        return preset(model)
    raise ValueError(f"model = {model!r}: must be a uvms.models.ModelSpec or a preset name")


def _number(name: str, value: Any, *, gt: float | None = None, ge: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{name} = {value!r}: must be a finite number")
    if gt is not None and not value > gt:
        raise ValueError(f"{name} = {value!r}: must be > {gt:g}")
    if ge is not None and not value >= ge:
        raise ValueError(f"{name} = {value!r}: must be >= {ge:g}")
    return float(value)


def _held(spec: ModelSpec, hold: Sequence[str]) -> tuple[str, ...]:
    base = spec.base.joint
    allowed = BASE_COORDINATES[base]
    if isinstance(hold, str):
        hold = [h for h in hold.replace(",", " ").split() if h]
    out: list[str] = []
    for h in hold:
        name = _ALIASES.get(h, h) if base == "free" else h
        if name not in allowed:
            names = ", ".join(allowed) + (
                " (or surge, sway, heave, roll, pitch, yaw)" if base == "free" else ""
            )
            raise ValueError(
                f"hold: {h!r} is not a coordinate of the {base} base; allowed: {names or 'none (fixed base)'}"
            )
        if name not in out:
            out.append(name)
    return tuple(sorted(out, key=allowed.index))


def check_limits(spec: ModelSpec, traj: JointTrajectory, t0: float, t1: float) -> float | None:
    """Refuse samples in ``[t0, t1]`` beyond a joint's position limits; warn above its rated speed.

    Returns the largest ``|q̇| / velocity`` over the rated joints (the spline's rate at the samples
    and midway between them), or None if none is rated.
    """
    bodies = {b.name: b for b in spec.bodies[1:]}
    inside = (traj.t >= t0) & (traj.t <= t1)
    ts = traj.t[inside]
    for j, name in enumerate(traj.joints):
        joint = bodies[name].joint
        assert joint is not None
        qs = traj.samples[inside, j]
        for bound, side, bad in (
            (joint.lower, "below its lower", (qs < joint.lower) if joint.lower is not None else None),
            (joint.upper, "above its upper", (qs > joint.upper) if joint.upper is not None else None),
        ):
            if bad is not None and bad.any():
                k = int(np.flatnonzero(bad)[0])
                raise ValueError(
                    f"joint {name!r}: {qs[k]:.6g} at t = {ts[k]:.6g} s is {side} limit {bound:.6g} "
                    f"({int(bad.sum())} samples); the trajectory must stay within the joint's limits"
                )
    mid = np.concatenate([ts, 0.5 * (ts[1:] + ts[:-1])])
    _, qd, _ = traj.evaluate(mid)
    worst: float | None = None
    for j, name in enumerate(traj.joints):
        joint = bodies[name].joint
        assert joint is not None
        if joint.velocity is None:
            continue
        k = int(np.argmax(np.abs(qd[:, j])))
        ratio = float(abs(qd[k, j]) / joint.velocity)
        worst = ratio if worst is None else max(worst, ratio)
        if ratio > 1.0:
            warnings.warn(
                JointSpeedWarning(
                    f"joint {name!r}: the trajectory reaches {abs(qd[k, j]):.3g} at t = {mid[k]:.6g} s, "
                    f"{ratio:.2f}x its rated speed {joint.velocity:g}; replayed as given (the plant does "
                    "not limit joint speeds)",
                    name,
                    ratio,
                ),
                stacklevel=3,
            )
    return worst


def replay(
    model: ModelSpec | str,
    trajectory: JointTrajectory,
    *,
    t_start: float | None = None,
    t_end: float | None = None,
    dt: float = 0.004,
    settle: float = 0.0,
    hold: Sequence[str] = (),
    q0: Any = None,
    v0: Any = None,
    current: Any = (0.0, 0.0, 0.0),
    log_period: float = 0.04,
) -> ReplayResult:
    """Replay ``trajectory`` on ``model``'s joints; the rest of the machine responds freely.

    Parameters
    ----------
    model
        A :class:`~uvms.models.ModelSpec` or a preset name.
    trajectory
        The prescribed joints' motion (:class:`JointTrajectory`); its joints are the model's joints
        by name (the child body's name).
    t_start, t_end
        The part of the trajectory replayed [s, the trajectory's clock]; default all of it.
    dt
        RK4 step [s]; the run's step is the largest ``<= dt`` that divides ``t_end − t_start + settle``.
    settle
        Seconds before ``t_start`` with the joints held at their ``t_start`` values [s].
    hold
        Base velocity coordinates held exactly at zero (see the module's docstring).
    q0, v0
        Initial configuration and velocity (:class:`uvms.Multibody`'s conventions; default at rest,
        base at the origin, level). Prescribed entries are replaced by the trajectory, held rates by 0.
    current
        ``V_c``, earth frame [m/s].
    log_period
        Log spacing [s]; rounded to a whole number of steps.

    Raises
    ------
    ValueError
        Bad input, one line naming it.
    SimulationDiverged
        With ``.result`` the :class:`ReplayResult` up to then.
    SimulationInterrupted
        On Ctrl-C, with ``.result``.
    """
    spec = _spec(model)
    if not isinstance(trajectory, JointTrajectory):
        raise ValueError(f"trajectory = {trajectory!r}: must be a JointTrajectory")
    mb = Multibody(spec)
    joints_of = {b.name: i for i, b in enumerate(spec.bodies) if i > 0}
    for name in trajectory.joints:
        if name not in joints_of:
            raise ValueError(
                f"joint {name!r}: the model {spec.name!r} has no such joint; joints: "
                f"{', '.join(joints_of) or 'none'}"
            )
    dt = _number("dt", dt, gt=0.0)
    settle = _number("settle", settle, ge=0.0)
    log_period = _number("log_period", log_period, gt=0.0)
    t0 = trajectory.t_start if t_start is None else _number("t_start", t_start)
    t1 = trajectory.t_end if t_end is None else _number("t_end", t_end)
    lo, hi = trajectory.t_start, trajectory.t_end
    if not lo <= t0 < t1 <= hi:
        raise ValueError(
            f"t_start = {t0!r}, t_end = {t1!r}: must satisfy {lo:.6g} <= t_start < t_end <= {hi:.6g} "
            "(the trajectory's span) [s]"
        )
    held = _held(spec, hold)
    current_v = Multibody.check_current(current)
    nq, nv = mb.nq, mb.nv
    nvb = nv - (len(spec.bodies) - 1)
    off = nq - nv
    jv = np.array([nvb + joints_of[n] - 1 for n in trajectory.joints], dtype=np.int64)
    hv = np.array([BASE_COORDINATES[spec.base.joint].index(h) for h in held], dtype=np.int64)
    p = np.concatenate([jv, hv]).astype(np.int64)
    f = np.array([i for i in range(nv) if i not in set(p.tolist())], dtype=np.int64)
    jq = (jv + off).astype(np.int64)

    duration = t1 - t0 + settle
    n_steps = max(1, math.ceil(duration / dt - 1e-9))
    h = duration / n_steps
    log_every = max(1, round(log_period / h))
    n_rows = n_steps // log_every + 2
    n_samples = 2 * n_steps + 1
    check_memory(
        8.0 * (3 * n_samples * len(jv) + n_rows * (1 + nq + nv + len(p))),
        "the replay's samples and log",
        "raise dt or log_period, or shorten the run",
    )
    max_ratio = check_limits(spec, trajectory, t0, t1)

    # the prescribed joints at every half step; the settle holds the first value at rest
    times = t0 - settle + 0.5 * h * np.arange(n_samples)
    qp = np.empty((n_samples, len(jv)))
    vp = np.zeros((n_samples, len(jv)))
    ap = np.zeros((n_samples, len(jv)))
    moving = times >= t0
    first, _, _ = trajectory.evaluate([t0])
    qp[~moving] = first[0]
    qm, vm, am = trajectory.evaluate(np.clip(times[moving], t0, t1))
    qp[moving], vp[moving], ap[moving] = qm, vm, am

    q_init = mb.neutral() if q0 is None else mb.check_q(q0)
    if spec.base.joint == "free":
        q_init[3:7] /= np.linalg.norm(q_init[3:7])
    v_init = np.zeros(nv) if v0 is None else mb.check_v(v0, "v0")
    state = np.concatenate([q_init, v_init])
    config = np.zeros(1, dtype=PK.CONFIG)
    c = config[0]
    c["dt"] = h
    c["n_steps"] = n_steps
    c["log_every"] = log_every
    c["bound"] = BOUND
    c["t0"] = t0 - settle
    c["n_joint"] = len(jv)
    c["current"] = current_v
    log_t = np.empty(n_rows)
    log_q = np.empty((n_rows, nq))
    log_v = np.empty((n_rows, nv))
    log_tau = np.empty((n_rows, len(p)))
    out = np.zeros(3)
    work = mb._work
    tb = mb.tables
    _, interrupted = call_interruptibly(
        PK.run, stop_flag(), tb.info, tb.bodies, work, config, p, f, jq, qp, vp, ap, state,
        log_t, log_q, log_v, log_tau, out,
    )  # fmt: skip
    status = STATUSES[int(out[0])]
    rows = int(out[2])
    q_log = log_q[:rows].copy()
    roll, pitch, yaw = base_rpy(spec.base.joint, q_log)
    settings = {
        "model": spec.name,
        "joints": list(trajectory.joints),
        "smoothing": trajectory.smoothing,
        "t_start": t0,
        "t_end": t1,
        "dt": h,
        "settle": settle,
        "hold": list(held),
        "current": current_v.tolist(),
        "log_period": h * log_every,
        "q0": q_init.tolist(),
        "v0": v_init.tolist(),
    }
    result = ReplayResult(
        spec=spec,
        joints=trajectory.joints,
        held=held,
        t=log_t[:rows].copy(),
        q=q_log,
        v=log_v[:rows].copy(),
        tau_joint=log_tau[:rows, : len(jv)].copy(),
        tau_hold=log_tau[:rows, len(jv) :].copy(),
        roll=roll,
        pitch=pitch,
        yaw=yaw,
        status=status,
        t_end=float(out[1]),
        settings=settings,
        max_speed_ratio=max_ratio,
    )
    if status == "diverged":
        raise SimulationDiverged(float(out[1]), state[:nq], state[nq:], result)
    if status == "interrupted" or interrupted:
        raise SimulationInterrupted(float(out[1]), result)
    return result
