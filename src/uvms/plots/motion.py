"""A machine's motion, as the spatial views draw it: a model, times and configurations.

:class:`Motion` is the neutral input of the machine views (:mod:`uvms.plots.views`: 2-D or 3-D by
the base) and of the interactive 3-D view (:mod:`uvms.report.view3d`): any run that logs ``q``
provides it. It is checked when made, so that every view can trust it. :func:`skeleton` turns it
into what is drawn (earth frame, NED, metres), from the model's own kinematics
(:class:`uvms.model.multibody.Multibody`); :func:`released` makes a motion to look at with today's
core: the vehicle released in a current while its arm sweeps its joints.

Conventions (Fossen's): the earth frame is North-East-Down (``z`` grows with depth), the body
frame forward-right-down; a free base's ``q`` is ``[x, y, z, qw, qx, qy, qz, joints…]``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from uvms.model.multibody import Multibody
from uvms.models import ModelSpec
from uvms.plots.machine import box_dimensions
from uvms.simulation import prescribed_kernel as PK
from uvms.simulation.log import columns_of

if TYPE_CHECKING:
    from uvms.simulation.result import Result

__all__ = [
    "Motion",
    "Skeleton",
    "end_effector_frame",
    "motion_of",
    "motion_of_folder",
    "released",
    "skeleton",
    "vehicle_box",
]

Array = npt.NDArray[np.float64]

END_EFFECTOR = "end_effector"
"""The frame followed when the model has one of this name (the presets do)."""


def _points(value: Any, name: str, rows: int | None = None) -> Array:
    """``value`` as a finite float array of shape (rows, 3); ``ValueError`` naming ``name``."""
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: must be numbers, shape (k, 3) [m]") from None
    if a.ndim != 2 or a.shape[1] != 3 or len(a) == 0 or (rows is not None and len(a) != rows):
        want = f"({rows}, 3)" if rows is not None else "(k, 3) with k >= 1"
        raise ValueError(f"{name}: shape {a.shape}, must be {want} [m]")
    if not np.isfinite(a).all():
        raise ValueError(f"{name}: has a non-finite value at row {int(np.where(~np.isfinite(a))[0][0])}")
    return a


def end_effector_frame(spec: ModelSpec) -> str:
    """The frame drawn as the arm's tip.

    ``end_effector`` if the model names one, else its last named frame, else its last body.
    """
    names = [f.name for f in spec.frames]
    if END_EFFECTOR in names:
        return END_EFFECTOR
    return names[-1] if names else spec.bodies[-1].name


def vehicle_box(spec: ModelSpec) -> Array:
    """The sides [m] along the body axes (forward, right, down) of the box drawn as the vehicle.

    The model holds no hull shape, so the box is the uniform box with the base body's mass and
    principal moments of inertia (:func:`uvms.plots.machine.box_dimensions`, as ``uvms model
    plot`` draws it): for the BlueROV2 Heavy 0.39 × 0.42 × 0.23 m against 0.46 × 0.58 × 0.25 m
    measured over its frame. If a side comes out 0 (an inertia far from a box's), a cube of the
    displaced volume (or of ``mass / density`` if it displaces nothing) instead.
    """
    base = spec.bodies[0]
    sides = box_dimensions(base.mass, base.inertia.matrix())
    if np.all(sides > 0.0):
        return sides
    volume = base.volume if base.volume > 0.0 else base.mass / max(spec.water.density, 1.0)
    return np.full(3, volume ** (1.0 / 3.0))


@dataclass(frozen=True, eq=False)
class Motion:
    """A machine moving: the neutral input of the spatial views. Checked when made.

    Attributes
    ----------
    spec
        The machine.
    t
        Times [s], shape (k,), finite and non-decreasing, k ≥ 1.
    q
        Configurations, shape (k, nq): free base ``[x, y, z, qw, qx, qy, qz, joints…]`` [m, -, rad]
        (NED earth frame, body forward-right-down); a planar or fixed base as
        :class:`~uvms.model.multibody.Multibody` takes it.
    path
        Desired path points [m], shape (k', 3), earth frame; None: none drawn.
    ee
        The end effector's actual points [m], shape (k, 3), drawn as its trace; None (default):
        computed from ``q`` (:meth:`Multibody.frame_position` of :attr:`end_effector`).
    current
        The water current ``V_c`` [m/s], earth frame, 3 numbers; drawn as an arrow.
    title
        Shown above the views; default the model's name.
    end_effector
        The frame at the arm's tip; default :func:`end_effector_frame`.
    box
        The vehicle's box sides [m] (forward, right, down); default :func:`vehicle_box`.

    Raises
    ------
    ValueError
        Naming the field, its value or shape and what is allowed.
    """

    spec: ModelSpec
    t: Any
    q: Any
    path: Any = None
    ee: Any = None
    current: Any = (0.0, 0.0, 0.0)
    title: str | None = None
    end_effector: str | None = None
    box: Any = None
    model: Multibody = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.spec, ModelSpec):
            raise ValueError(
                f"spec = {self.spec!r}: must be a uvms.models.ModelSpec (uvms.models.preset(NAME))"
            )
        model = Multibody(self.spec)
        try:
            t = np.array(self.t, dtype=np.float64) if not isinstance(self.t, str) else np.array([])
        except (TypeError, ValueError):
            raise ValueError(f"t = {self.t!r}: must be numbers, shape (k,) [s]") from None
        if t.ndim != 1 or len(t) == 0:
            raise ValueError(f"t: shape {t.shape}, must be (k,) with k >= 1 times [s]")
        if not np.isfinite(t).all() or np.any(np.diff(t) < 0):
            raise ValueError("t: must be finite and non-decreasing [s]")
        try:
            q = np.array(self.q, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"q = {self.q!r}: must be numbers, shape (k, nq)") from None
        if q.shape != (len(t), model.nq):
            raise ValueError(
                f"q: shape {q.shape}, must be ({len(t)}, {model.nq}) (k times × nq of {self.spec.name})"
            )
        if not np.isfinite(q).all():
            raise ValueError(f"q: has a non-finite value at row {int(np.where(~np.isfinite(q))[0][0])}")
        if model.base == "free":
            norms = np.linalg.norm(q[:, 3:7], axis=1)
            if np.any(norms == 0.0):
                raise ValueError(f"q[{int(np.argmin(norms))}, 3:7]: the base quaternion has zero norm")
        frames = model.frame_names
        ee_name = end_effector_frame(self.spec) if self.end_effector is None else self.end_effector
        if ee_name not in frames:
            raise ValueError(f"end_effector = {ee_name!r}: no such frame; frames: {', '.join(frames)}")
        current = model.check_current(self.current)
        box = vehicle_box(self.spec) if self.box is None else np.array(self.box, dtype=np.float64)
        if box.shape != (3,) or not (np.isfinite(box).all() and np.all(box > 0)):
            raise ValueError(f"box = {self.box!r}: must be 3 finite sides > 0 [m] (forward, right, down)")
        path = None if self.path is None else _points(self.path, "path")
        if self.ee is None:
            ee = np.array([model.frame_position(row, ee_name) for row in q]).reshape(len(t), 3)
        else:
            ee = _points(self.ee, "ee", len(t))
        title = self.spec.name if self.title is None else str(self.title)
        for name, value in (
            ("model", model),
            ("t", t),
            ("q", q),
            ("path", path),
            ("ee", ee),
            ("current", current),
            ("title", title),
            ("end_effector", ee_name),
            ("box", box),
        ):
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class Skeleton:
    """What the views draw at each of a motion's rows, in the earth frame [m].

    Attributes
    ----------
    box
        The vehicle's box at each row: its 8 corners, shape (rows, 8, 3); corner ``i`` is at the
        signs of bits (x, y, z) = (i & 4, i & 2, i & 1) of the half-sides, so edges join corners
        one bit apart (:data:`EDGES`).
    arm
        The arm's polyline at each row, shape (rows, n, 3): the joint origins (the origins of the
        bodies from the base's child to the end effector's body) and last the end effector.
    vehicle
        The base body's origin at each row, shape (rows, 3).
    """

    box: Array
    arm: Array
    vehicle: Array


EDGES = tuple((a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1)
"""The 12 edges of the box, as pairs of corner numbers."""
_SIGNS = np.array([[(i >> 2) & 1, (i >> 1) & 1, i & 1] for i in range(8)], dtype=np.float64) * 2.0 - 1.0


def _chain(spec: ModelSpec, end: str) -> list[str]:
    """The bodies from the base's child to the body carrying the frame ``end``."""
    parents = {b.name: b.parent for b in spec.bodies}
    frames = {f.name: f.body for f in spec.frames}
    body: str | None = frames.get(end, end)
    chain = []
    while body is not None and body != spec.bodies[0].name:
        chain.append(body)
        body = parents[body]
    return chain[::-1]


def skeleton(motion: Motion, rows: Any = None) -> Skeleton:
    """The box, the arm and the vehicle's origin of ``motion`` at ``rows`` (default: all).

    Poses from :meth:`Multibody.frame_pose`; the box is centred on the base body's centre of
    mass and aligned with its axes.
    """
    model, spec = motion.model, motion.spec
    picked = np.arange(len(motion.t)) if rows is None else np.asarray(rows, dtype=np.intp).reshape(-1)
    base = spec.bodies[0]
    tip = str(motion.end_effector)
    chain = _chain(spec, tip)
    half = 0.5 * np.asarray(motion.box) * _SIGNS
    boxes = np.empty((len(picked), 8, 3))
    arms = np.empty((len(picked), len(chain) + 1, 3))
    origins = np.empty((len(picked), 3))
    for k, row in enumerate(picked):
        q = motion.q[row]
        R0, p0 = model.frame_pose(q, base.name)
        origins[k] = p0
        boxes[k] = p0 + R0 @ np.asarray(base.com) + half @ R0.T
        for j, name in enumerate(chain):
            arms[k, j] = model.frame_position(q, name)
        arms[k, -1] = model.frame_position(q, tip)
    return Skeleton(box=boxes, arm=arms, vehicle=origins)


def motion_of(result: Result, title: str | None = None) -> Motion:
    """The motion of a spatial closed-loop run: its true ``q``, path, end-effector trace and current."""
    scenario = result.run.scenario
    return Motion(
        result.spec,
        result.t,
        result.q,
        path=result.mu_d,
        ee=result.mu,
        current=tuple(float(c) for c in scenario.current()),
        title=title or f"{result.label}, seed {result.run.seed}: {scenario.path} on {result.spec.name}",
        end_effector=scenario.end_effector,
    )


def motion_of_folder(directory: str | os.PathLike[str]) -> Motion:
    """The motion of a spatial run saved by ``uvms compare --scenario spatial --out`` (a run folder).

    The model is the scenario's (a preset name, or the model file it named), the path and trace
    are the logged ``mu_d_*`` and ``mu_*``. Raises ``ValueError`` naming the file that is wrong.
    """
    from uvms.io import read_general_run
    from uvms.models import PRESETS, load_file, preset

    info, log = read_general_run(directory)
    model = info["scenario"]["model"]
    spec = preset(model) if model in PRESETS else load_file(model)
    xyz = ("x", "y", "z")
    return Motion(
        spec,
        log["t"].to_numpy(),
        log[columns_of(log.columns, "q")].to_numpy(),  # by coordinate (q_0 … in files of before)
        path=log[[f"mu_d_{a}" for a in xyz]].to_numpy(),
        ee=log[[f"mu_{a}" for a in xyz]].to_numpy(),
        current=tuple(float(c) for c in info["current"]),
        title=f"{info['label']}, seed {info['seed']}: {info['scenario']['path']} on {spec.name}",
        end_effector=info["scenario"]["end_effector"],
    )


def released(
    spec: ModelSpec,
    seconds: float = 5.0,
    current: Any = (0.3, 0.1, 0.0),
    dt: float = 0.02,
    amplitude: float = 0.6,
    period: float = 4.0,
) -> Motion:
    """A motion to look at: the vehicle released at rest in a current, its arm sweeping.

    The base gets no force (``τ_base = 0``) and drifts, turns, sinks or rises as the water makes it;
    each joint ``i`` follows ``θ_i(t) = A sin(2π t / T + i π / 2)`` (mid-range 0), prescribed
    exactly (``θ``, ``θ̇``, ``θ̈``), and the base's acceleration follows from ``M v̇ + n = τ`` with
    ``τ_base = 0``, so the arm's reaction moves the vehicle. The run is the replay's compiled loop
    (:mod:`uvms.simulation.prescribed_kernel`: RK4, a free base by Runge-Kutta-Munthe-Kaas).

    Parameters
    ----------
    spec
        The machine; starts at its neutral configuration, at rest.
    seconds
        Duration [s], > 0.
    current
        ``V_c`` [m/s], earth frame (3 numbers, or 2 for x, y).
    dt
        Step [s], > 0; every step is logged.
    amplitude, period
        ``A`` [rad] and ``T`` [s] of the joints' sweep.

    Raises
    ------
    ValueError
        If a number is not finite and positive (``amplitude``: finite), naming it.
    """
    for name, value in (("seconds", seconds), ("dt", dt), ("period", period)):
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not (math.isfinite(value) and value > 0)
        ):
            raise ValueError(f"{name} = {value!r}: must be a finite number > 0 [s]")
    if isinstance(amplitude, bool) or not isinstance(amplitude, int | float) or not math.isfinite(amplitude):
        raise ValueError(f"amplitude = {amplitude!r}: must be a finite number [rad]")
    model = Multibody(spec)
    vc = model.check_current(current)
    nbase = {"free": 6, "planar": 3}.get(model.base, 0)
    nj = model.nv - nbase
    w = 2.0 * math.pi / period
    phase = 0.5 * math.pi * np.arange(nj)

    def desired(t: Array) -> tuple[Array, Array, Array]:
        s = np.sin(w * t + phase)
        c = np.cos(w * t + phase)
        return amplitude * s, amplitude * w * c, -amplitude * w * w * s

    steps = max(1, round(seconds / dt))
    # the joints at every half step; the base free (the replay's compiled RK4, order 4)
    theta, rate, acc = desired(0.5 * dt * np.arange(2 * steps + 1, dtype=np.float64)[:, None])
    jv = np.arange(nbase, model.nv, dtype=np.int64)
    q = model.neutral()
    q[model.nq - nj :] = theta[0]
    v = np.zeros(model.nv)
    v[nbase:] = rate[0]
    config = np.zeros(1, dtype=PK.CONFIG)
    c = config[0]
    c["dt"] = dt
    c["n_steps"] = steps
    c["log_every"] = 1
    c["bound"] = 1e6
    c["n_joint"] = nj
    c["current"] = vc
    log_q = np.empty((steps + 1, model.nq))
    out = np.zeros(3)
    tb = model.tables
    PK.run(
        tb.info, tb.bodies, model._work, config, jv, np.arange(nbase, dtype=np.int64),
        jv + (model.nq - model.nv), theta, rate, acc, np.concatenate([q, v]), np.empty(steps + 1),
        log_q, np.empty((steps + 1, model.nv)), np.empty((steps + 1, max(nj, 1))), out, np.zeros(1, np.int64),
    )  # fmt: skip
    rows = int(out[2])
    if out[0] != 0:
        raise ValueError(
            f"released: the motion diverged at t = {out[1]:.6g} s (seconds = {seconds!r}, dt = {dt!r})"
        )
    qs = log_q[:rows]
    times = dt * np.arange(rows)
    return Motion(spec, times, qs, current=vc, title=f"{spec.name}: released in a current, arm sweeping")
