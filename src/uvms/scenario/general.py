"""The spatial working condition: a free-floating vehicle with an arm tracks a 3-D path in a current.

:func:`spatial` is the spatial counterpart of :func:`uvms.scenario.paper`: the
``bluerov2-heavy-alpha`` preset holds station at depth while its end-effector tracks a helix
(default) or a lemniscate, in a current of 0.3 m/s, with a constant disturbance, sensor noise, 20 %
parameter error and real thrusters. Every number a user might change is a field of
:class:`GeneralScenario`; the controller's gains tuned for it are :data:`SPATIAL_GAINS`.

Any machine runs: a free, planar or fixed base, with thrusters or direct actuation (the paper's
generalized forces, :class:`DirectSettings`); the fields of :data:`MACHINE_DEFAULTS` and a planar
or fixed base's path default to the machine's (docs/spatial.md, "Every machine").
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Annotated, Any

import numpy as np

from uvms.fields import (
    FINITE,
    NON_NEGATIVE,
    POSITIVE,
    Doc,
    Flag,
    FrozenMap,
    Invalid,
    Number,
    NumberMap,
    OneOf,
    PerJoint,
    Problem,
    Vector,
    check,
    refuse,
    show,
)
from uvms.fields import to_dict as _to_dict
from uvms.fields.shapes import Optional
from uvms.models import PRESETS, ModelSpec, load_file, preset
from uvms.models.spec import THRUSTER_DOFS, Inertia
from uvms.params import UNCERTAINTY_MODELS
from uvms.scenario import (
    HfCutoff,
    Noise,
    high_frequency_cutoff,
)  # defined before the package imports this module
from uvms.scenario.events import EventList, Payload, Text, ThrusterLoss, event_period
from uvms.scenario.paths import PATH_KINDS, GeneralPath

__all__ = [
    "ACTUATIONS",
    "ALLOCATION_METHODS",
    "BASE_DISTURBANCE",
    "JOINT_SERVO_BANDWIDTH",
    "JOINT_SERVO_GAINS",
    "NULL_WEIGHTINGS",
    "PER_JOINT",
    "PRESET_POSTURES",
    "SERVO_REACH",
    "SERVO_TURN",
    "SPATIAL_GAINS",
    "SPATIAL_OBSERVER_GAMMA",
    "SPATIAL_OBSERVER_GAMMA_ORIENTATION",
    "SPATIAL_OBSERVER_RATE",
    "SPATIAL_OBSERVER_SCHEDULED",
    "SPATIAL_ORIENTATION_GAINS",
    "TASK_DIMENSIONS",
    "UNCERTAINTY_DRAWS",
    "WRIST_INERTIA",
    "DirectSettings",
    "GeneralScenario",
    "SensorNoise",
    "SpatialScenario",
    "ThrusterSettings",
    "perturbed_spec",
    "planar_sensors",
    "spatial",
    "velocity_count",
]

TASK_DIMENSIONS = (2, 3, 6)
"""The task dimensions the spatial loop runs: 2 (the end-effector's x, y), 3 (its position) and 6
(its pose: the position and the orientation, with the quaternion error of
:mod:`uvms.simulation.orientation`; rows ``[p; ω]``, earth frame)."""
ALLOCATION_METHODS = ("pseudo-inverse", "bounded")
UNCERTAINTY_DRAWS = ("bodies", "planar")
"""How the controller's model is drawn (``uncertainty_draw``): per body of any machine
(:func:`perturbed_spec`), or per parameter of the paper's planar machine
(:meth:`uvms.params.UVMSParams.perturbed`)."""
NULL_WEIGHTINGS = ("inertia", "none")
"""How the null-space command's gains act (``null_weighting``): as rates weighted by M̂, or in torque units."""
ACTUATIONS = ("thrusters", "direct")
"""How the base's generalized forces reach the plant: through the thrusters' allocation, or
directly (the paper's way: generalized forces on the base's coordinates, :class:`DirectSettings`)."""
BASE_DISTURBANCE = (4.0, 2.0, -1.0, 0.2, 0.2, 0.3)
"""The default constant disturbance on a free base [X, Y, Z, K, M, N] (N, N m): a tether's pull
and a trim error. A planar base takes its X, Y, N (it has no Z, K, M); a fixed base none."""
NAMES = {
    "initial_attitude": ("roll", "pitch", "yaw"),
    "initial_offset": ("x", "y", "z"),
    "initial_velocity": ("x", "y", "z"),
    "null_base_pose": ("x", "y", "z", "roll", "pitch", "yaw"),
}
"""The components of the base's start and station settings, by name (for the refusals)."""
BASE_ROWS = {"free": (0, 1, 2, 3, 4, 5), "planar": (0, 1, 5), "fixed": ()}
"""The rows of a 6-vector of the vehicle ([X, Y, Z, K, M, N], or [x, y, z, roll, pitch, yaw]) that
each base joint's velocity coordinates take: a planar base's x, y, ψ are rows 0, 1 and 5."""


def velocity_count(spec: ModelSpec) -> int:
    """The machine's velocity coordinates nv: its base's (:data:`BASE_ROWS`), then one per joint."""
    return len(BASE_ROWS[spec.base.joint]) + len(spec.bodies) - 1


@dataclass(frozen=True)
class Machine(Text):
    """A machine: a non-empty string (a preset name or a model file path), or a :class:`ModelSpec`."""

    def describe(self, plural: bool = False) -> str:
        return "presets, model files or ModelSpecs" if plural else "a preset, a model file or a ModelSpec"

    def check(self, value: Any) -> Any:
        return value if isinstance(value, ModelSpec) else super().check(value)


@dataclass(frozen=True)
class PerCoordinate(PerJoint):
    """One number (every coordinate of the base), or a list of one per velocity coordinate of the base.

    How many is the base's (6 free, 3 planar, 0 fixed); :class:`GeneralScenario` checks the length.
    """

    element: Number = POSITIVE

    def describe(self, plural: bool = False) -> str:
        each = self.element.describe(plural=False)
        return f"{each}, or a list of one per velocity coordinate of the base (6 free, 3 planar)"


@dataclass(frozen=True)
class PerTangent(PerJoint):
    """One number (every coordinate), or a list of one per tangent coordinate of the machine's ``q``.

    How many is the machine's velocity coordinates (the base's 6, 3 or 0, then one per joint);
    :class:`GeneralScenario` checks the length.
    """

    def describe(self, plural: bool = False) -> str:
        each = self.element.describe(plural=False)
        return f"{each}, or a list of one per velocity coordinate (the base's, then the joints')"


MAX_COORDINATES = 16
"""Velocity coordinates enough for any machine the kernel takes (its ``MAX_NV``): :attr:`SensorNoise.on`."""

Six = Annotated[tuple[float, float, float, float, float, float], Vector(6, FINITE)]
Three = Annotated[tuple[float, float, float], Vector(3, NON_NEGATIVE)]

SPATIAL_GAINS: Mapping[str, Mapping[str, Any]] = {
    "csmc": {"K": 2.0, "Phi": 0.05, "lam": 2.0},
    "ntsmc": {"K": 2.0, "Phi": 0.05},
    "nftsmc": {"K": 2.0, "Phi": 0.05},
    "ctc": {"kp": 36.0, "kd": 12.0},
    "stsmc": {"L": 2.0},
    "pid": {"Kp": 160.0, "Ki": 80.0, "Kd": 15.0, "I_max": 20.0},
}
"""The default gains of each controller on the spatial scenario (one number = every task axis).

Chosen by hand on seeds 0-4 of :func:`spatial` (docs/spatial.md gives the runs): the planar
defaults where they work (K = 2 m/s², Φ = 0.05 and the paper's α, β, γ, p, q); CSMC's slope
λ = 2 s⁻¹ and CTC's bandwidth 6 rad/s (critically damped), the values at which each tracked best
without tipping the vehicle, so that no controller is handicapped by a gain made for another
system. A switching gain K below the task-space disturbance per unit of task inertia (about
0.75 m/s² on x here, where Λ̂ is 0.2 kg) loses the sliding mode: K = 0.5 gave 10-40 cm errors;
K = 4 halves the error of the observer-less laws and doubles their chattering. Super-twisting's
rate bound L = 2 m/s³ (0.5 on the paper's machine): with 0.5 its integral lags the disturbance
here (RMS 26-144 mm on seeds 0-2, 20 s), with 2 the RMS is 2.8-4.3 mm at less chattering than
CSMC's; above, the RMS gains little and the chattering grows as √L (docs/controllers.md). PID's
gains are forces [N/m, N/(m s), N s/m], one number for axes whose task inertia spans 0.2-6 kg:
K_p = 160 N/m (ω_n 28 rad/s on x, 5 on z), K_d = 15 N s/m (K_d T_c/Λ̂ = 0.75 on x, below explicit
Euler's bound of 2), K_i = 80 N/(m s), I_max = 20 N; on seed 0, 20 s: RMS 5.5 mm, where K_p = 20
gave 22 mm and K_p = 300 5.5 mm at twice the chattering (docs/controllers.md).
"""
SPATIAL_ORIENTATION_GAINS: Mapping[str, Mapping[str, Any]] = {
    "csmc": {"K": 2.0, "Phi": 0.05, "lam": 2.0},
    "ntsmc": {"K": 2.0, "Phi": 0.05},
    "nftsmc": {"K": 2.0, "Phi": 0.05},
    "ctc": {"kp": 36.0, "kd": 12.0},
    "pid": {"Kp": 0.05, "Ki": 0.0, "Kd": 0.005},
}
"""The default gains of each controller on the orientation rows (3-5) of a pose task (m = 6).

Rows 0-2 take :data:`SPATIAL_GAINS`; a gain given to the run for every axis overrides both, and
``orientation_gains`` (:func:`uvms.simulation.general.resolve_general`) overrides these alone. K
is a rate of the angular acceleration [rad/s²], Φ a boundary layer on ``s`` [rad/s], λ [1/s].
PID's are torques (a PD law there, K_p [N m/rad], K_d [N m s/rad]) for task inertias of about
(0.5, 0.005, 1e-4) kg m²: K_p = 0.01 lost the orientation (RMS 2.3 m on seed 0, 20 s), K_p = 1
diverged at 3.7 s, K_p = 0.05 with K_d = 0.005 tracks at 47 mm.
"""
SPATIAL_OBSERVER_GAMMA = (1.0, 15.0, 25.0)
"""Γ of the observer on the spatial scenario [kg/s] per task axis (x, y, z): the task inertia Λ̂
at the initial posture is about (0.21, 3.9, 6.1) kg on the diagonal (the arm moves the end-effector
along x lightly), so the bandwidths Γ/Λ̂ are about 4-5 rad/s on every axis and Γ T_c / Λ̂ about
0.05 at the 10 ms control period (explicit Euler needs it well below 1)."""
SPATIAL_OBSERVER_GAMMA_ORIENTATION = (2.0, 0.025, 0.0004)
"""Γ of the observer on the orientation rows (3-5: ω_x, ω_y, ω_z, earth frame) of a pose task
[kg m²/s]: the diagonal of Λ̂⁻¹ = J M̂⁻¹ Jᵀ on those rows is about (2.1, 184, 10900) (kg m²)⁻¹ at the
initial posture (roll is the vehicle's alone; yaw about the vertical is mostly the wrist's,
1e-4 kg m²), so Γ (Λ̂⁻¹)_aa is about 4-4.6 rad/s on each, as on the position rows. A first choice
from the diagonal of Λ̂ instead, (3.0, 0.2, 0.0005), put an eigenvalue of Γ Λ̂⁻¹ at 41 rad/s.
These are the diagonal form's (``observer_gain = "diagonal"``). They diverge on the pose task even in
still water: Λ̂⁻¹ there moves by orders of magnitude with the posture (the roll row's diagonal from
2 to over 100 within a second of the helix, as joint 1 and the wrist wind), and T_c Γ Λ̂⁻¹ passes
explicit Euler's bound of 2. A pose task takes the scheduled form by default
(:data:`SPATIAL_OBSERVER_SCHEDULED`; docs/spatial.md, "The observer on the pose task")."""
SPATIAL_OBSERVER_RATE = 5.0
"""γ of the observer's rate form [1/s] on every axis (``observer_gain = "rate"``: ``Γ = diag(γ) Λ̂``,
so ``Γ Λ̂⁻¹ = γ I`` and the estimation error of a constant disturbance decays at γ on every axis at
any posture; γ T_c = 0.05 at the 10 ms control period). Stable in still water on the pose task; with
the scenario's sensor noise it diverges within 2 s for any γ from 1 to 20 (docs/spatial.md)."""
SPATIAL_OBSERVER_SCHEDULED = (5.0, 5.0, 5.0, 0.02, 0.02, 0.02)
"""γ of the observer's scheduled form [1/s] per task axis (``observer_gain = "scheduled"``:
``Γ = diag(γ_a / (Λ̂⁻¹)_aa)`` at each sample), the default of a pose task (task_dim = 6; the first
m for a smaller task given this form). 5/s on the position rows, the bandwidth of the diagonal
defaults at the initial posture; 0.02/s on the orientation rows, where the observer is all but off:
with the scenario's sensor noise an observer faster there loses the run (0.03/s: seeds 1 and 3
diverge after 36-46 s; 0.2/s after 17-33 s), and so, on seed 1 after 52 s, does 0.005/s. A margin
this thin is a finding, not a design (docs/spatial.md, "The observer on the pose task")."""

JOINT_SERVO_BANDWIDTH = 20.0
"""ω [rad/s] of the default joint servos (``joint_servo_bandwidth``): the triple pole ``(s + ω)³`` of
``J s³ + K_d s² + K_p s + K_i``, i.e. ``K_p = 3 J ω², K_d = 3 J ω, K_i = J ω³`` with ``J = M_jj``, the
joint's own inertia at the posture (:meth:`GeneralScenario.servo_gains`). At the 10 ms control
period (zero-order hold, the integral taken up to and with the sample) the sampled loop on an
inertia between 0.4 J and J has its eigenvalues within 0.89 of the unit circle (ω T = 0.2; they
reach it at 0.3 J), so the servo stays stable where the joint's effective inertia
``1/(M⁻¹)_jj`` (0.82 J on the Alpha's wrist, the links beyond it none) or the model make it smaller.
The scenario's 0.05 N m joint torque, a step at t = 0, then peaks at 21.5° of deviation on the
sampled loop alone (20-25° in the closed loop) after about 0.1 s and vanishes (docs/spatial.md,
"Joint servos")."""
WRIST_INERTIA = 8.70e-5
"""``M_jj`` [kg m²] of the Alpha's wrist (joint B, m1_link and the jaws, about its axis; no added
inertia about a cylinder's own axis) in ``bluerov2-heavy-alpha``, at any posture (8.69575e-5 from
the model, which :meth:`GeneralScenario.servo_gains` reads; this rounded value documents
:data:`JOINT_SERVO_GAINS`)."""
JOINT_SERVO_GAINS: tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]] = (
    (0.0, 0.0, 0.0, float(f"{3.0 * WRIST_INERTIA * JOINT_SERVO_BANDWIDTH**2:.3g}")),
    (0.0, 0.0, 0.0, float(f"{3.0 * WRIST_INERTIA * JOINT_SERVO_BANDWIDTH:.3g}")),
    (0.0, 0.0, 0.0, float(f"{WRIST_INERTIA * JOINT_SERVO_BANDWIDTH**3:.3g}")),
)
"""The ``(K_p, K_d, K_i)`` that :meth:`GeneralScenario.servo_gains` derives for
``bluerov2-heavy-alpha``, per joint (E, D, C, B) [N m/rad, N m s/rad, N m/(rad s)]: the wrist's by
:data:`JOINT_SERVO_BANDWIDTH` (three significant figures), none on the other three, which keep the
inertia-weighted rates alone (kept to document the default; the run derives it from the machine).
The wrist lies on the end-effector's axis, outside the position task (its column of the position
Jacobian is zero, its row of ``P_N`` the unit row): the task never moves it and its servo has
nothing to fight. Joints E, D and C move the end-effector, and the null-space posture shares the
helix with the vehicle's station; a servo torque there goes through ``P_N`` onto the vehicle (about
42 N of sway per N m on joint E at the posture), and servos on E (ω = 5-20 rad/s), or in place of
the rates on D and C (0-10 rad/s), raised the RMS of most labels, the thrust energy by up to 10x,
or diverged (docs/spatial.md, "Joint servos")."""
SERVO_REACH = 1e-6
"""The reach [m/rad, or m/m for a prismatic joint] below which a joint counts as outside the
position task: the norm of its column of the end-effector origin's Jacobian at the posture. Such
joints (a wrist rolling about the tool axis) get the default servos; the Alpha's wrist has
1.6e-17, its other joints 5e-3 to 0.23; the rexrov's gripper roll 1e-16, its forearm roll 8e-11 at
its zero posture (the arm stretched along the roll axis) but 0.12 with the joints turned by
:data:`SERVO_TURN`, so it gets none."""
SERVO_TURN = 0.3
"""The turn [rad, or m] of every joint off the posture at which :data:`SERVO_REACH` is checked a
second time: a joint outside the task at both is outside it by the arm's design (a wrist rolling
about the tool axis), not by a stretched posture that happens to line it up (the rexrov's forearm
roll at q = 0, which a servo there would make fight the task as soon as the arm bends)."""
PRESET_POSTURES: Mapping[str, tuple[float, ...]] = {"bluerov2-heavy-alpha": (0.0, -0.5, -0.5, 0.0)}
"""The working posture [rad] of a shipped machine, where one is known: the Alpha's elbow-up stance
(joints E, D, C, B), the end-effector ahead of and below the vehicle. Any other machine starts at
its model's zero (``q = 0``: the pose the model file is drawn in)."""
PER_JOINT = (
    "posture",
    "null_posture",
    "joint_kp",
    "joint_kd",
    "joint_ki",
    "joint_damping",
    "joint_stiffness",
    "joint_disturbance",
)
"""The scenario's per-joint settings: each is one number (every joint) or one per joint."""

PerJointValue = float | tuple[float, ...]


@dataclass(frozen=True)
class SensorNoise:
    """Gaussian sensor noise, one draw per control sample (standard deviations; 0 = exact).

    The levels are of the sensors a BlueROV2 Heavy carries or is commonly fitted with.
    """

    position: Annotated[
        float,
        NON_NEGATIVE,
        Doc(
            "Horizontal position x, y (an acoustic or visual position fix)",
            "m",
            "the paper's 0.01 m on its planar position: centimetre level, that of a short-baseline "
            "or visual fix at a few metres' range",
        ),
    ] = 0.01
    depth: Annotated[
        float,
        NON_NEGATIVE,
        Doc(
            "Depth z (pressure sensor)",
            "m",
            "Blue Robotics Bar30 (MS5837-30BA): 0.2 mbar resolution, 2 mm of water",
        ),
    ] = 0.002
    roll_pitch: Annotated[
        float,
        NON_NEGATIVE,
        Doc("Roll and pitch (IMU attitude)", "deg", "the paper's 0.2° on the vehicle's orientation"),
    ] = 0.2
    yaw: Annotated[
        float,
        NON_NEGATIVE,
        Doc("Yaw (magnetometer-aided heading)", "deg", "heading is the worst angle of an AHRS: 0.5°"),
    ] = 0.5
    dvl: Annotated[
        float,
        NON_NEGATIVE,
        Doc(
            "Body-frame linear velocity u, v, w (DVL)",
            "m/s",
            "about 1 % of a 0.3 m/s relative speed, a DVL's stated long-term accuracy (Water Linked A50)",
        ),
    ] = 0.003
    gyro: Annotated[
        float,
        NON_NEGATIVE,
        Doc(
            "Body angular rates p, q, r (gyro)",
            "rad/s",
            "a MEMS gyro's noise density of 0.01 °/s/√Hz over a 100 Hz bandwidth: 0.1 °/s",
        ),
    ] = 0.002
    joint: Annotated[
        float,
        NON_NEGATIVE,
        Doc(
            "Joint angles (encoders)",
            "rad",
            "a 12-bit magnetic encoder's quantisation, (2π/4096)/√12",
        ),
    ] = 0.00044
    joint_rate: Annotated[
        float,
        NON_NEGATIVE,
        Doc("Joint rates (filtered differences of the encoders)", "rad/s", "an estimate"),
    ] = 0.01
    position_bias: Annotated[
        float,
        FINITE,
        Doc(
            "Bias of the horizontal position fix, on x and y alike, added before the noise "
            "(x_m = (x + b) + σ z)",
            "m",
            "none; the paper prints a mean of 0.01 m (the planar noise preset `paper`)",
        ),
    ] = 0.0
    coordinate_std: Annotated[
        float | tuple[float, ...] | None,
        Optional(PerTangent(NON_NEGATIVE)),
        Doc(
            "Standard deviation per tangent coordinate of q, replacing position, depth, roll_pitch, yaw "
            "and joint (then not read): the base's (a free base's x, y, z and its attitude's body-frame "
            "rotation vector, a planar base's x, y, ψ), then the joints'; one number = every coordinate",
            "m, rad",
            "left out: by sensor, the fields above",
            example=(0.01, 0.01, 0.0035, 0.0, 0.0),
        ),
    ] = None
    coordinate_bias: Annotated[
        float | tuple[float, ...] | None,
        Optional(PerTangent(FINITE)),
        Doc(
            "Bias per tangent coordinate of q, added before the noise, replacing position_bias (then not "
            "read); one number = every coordinate",
            "m, rad",
            "left out: position_bias on x and y",
            example=(0.01, 0.01, 0.0, 0.0, 0.0),
        ),
    ] = None
    rate_std: Annotated[
        float | tuple[float, ...] | None,
        Optional(PerTangent(NON_NEGATIVE)),
        Doc(
            "Standard deviation per velocity coordinate (the base's ν, then the joint rates), replacing "
            "dvl, gyro and joint_rate (then not read); one number = every coordinate",
            "m/s, rad/s",
            "left out: by sensor, the fields above",
            example=(0.0, 0.0, 0.0, 0.0, 0.0),
        ),
    ] = None

    def __post_init__(self) -> None:
        check(self)

    @classmethod
    def off(cls) -> SensorNoise:
        """Exact sensors."""
        return cls(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    @classmethod
    def preset(cls, name: str, base: str = "free", nv: int | None = None) -> SensorNoise:
        """The sensors of ``--noise name`` on a machine with a ``base`` joint and ``nv`` velocity coordinates.

        - On a planar base (``paper-planar``, ``paper-planar-thrusters``): the paper's presets
          (:meth:`uvms.scenario.Noise.preset`: ``zero-mean``, ``paper`` with its printed mean of
          0.01 m on x and y, ``off``) per coordinate, x, y and ψ, the joints exact, no rate noise:
          the noise a planar scenario file's run draws, bit for bit (``uvms scenario convert``).
        - On a free or fixed base: ``zero-mean`` (the documented sensor levels, this type's
          defaults) or ``off`` (exact sensors); ``paper`` is refused in one line.

        A general scenario whose noise is left out (``None``; a file without ``[scenario.noise]``)
        takes ``zero-mean`` of its machine (:data:`MACHINE_DEFAULTS`), so a run without ``--noise``
        is the run with ``--noise zero-mean`` on every base; on a planar base that is not this
        type's defaults (yaw 0.2° rather than 0.5°, the joints exact, no rate noise).
        """
        if base == "planar":
            return planar_sensors(Noise.preset(name), (3 if nv is None else nv) - 3)
        if name == "zero-mean":
            return cls()
        if name == "off":
            return cls.off()
        raise ValueError(
            f"noise = {name!r}: a {base} base takes zero-mean or off (paper, the paper's printed mean "
            "of 0.01 m on x and y, is a planar base's: paper-planar)"
        )

    def q_std(self, nv: int, base: str = "free") -> np.ndarray:
        """Standard deviations per tangent coordinate of ``q``: the base's, then the joints'.

        A free base has x, y, z, then its attitude (a body-frame rotation vector); a planar base
        x, y (``position``) and ψ (``yaw``); a fixed base none (its fields here do not apply: the
        base is not measured because it does not move).
        """
        if self.coordinate_std is not None:
            return _per_coordinate(self.coordinate_std, nv)
        out = np.full(nv, self.joint)
        a = math.radians(self.roll_pitch)
        full = (self.position, self.position, self.depth, a, a, math.radians(self.yaw))
        rows = BASE_ROWS[base]
        out[: len(rows)] = [full[r] for r in rows]
        return out

    def v_std(self, nv: int, base: str = "free") -> np.ndarray:
        """Standard deviations per velocity coordinate: the base's, then the joint rates.

        A free base's ν (DVL, gyro); a planar base's ẋ, ẏ (``dvl``) and ψ̇ (``gyro``); a fixed base none.
        """
        if self.rate_std is not None:
            return _per_coordinate(self.rate_std, nv)
        out = np.full(nv, self.joint_rate)
        full = (self.dvl, self.dvl, self.dvl, self.gyro, self.gyro, self.gyro)
        rows = BASE_ROWS[base]
        out[: len(rows)] = [full[r] for r in rows]
        return out

    def q_mean(self, nv: int, base: str = "free") -> np.ndarray:
        """The bias per tangent coordinate of ``q``: ``coordinate_bias``, else ``position_bias`` on x, y."""
        if self.coordinate_bias is not None:
            return _per_coordinate(self.coordinate_bias, nv)
        out = np.zeros(nv)
        if base != "fixed":
            out[:2] = self.position_bias
        return out

    @property
    def on(self) -> bool:
        """Whether the sensors differ from the true state at all: a spread > 0 or a bias (on any machine)."""
        return bool(np.any(self.q_std(MAX_COORDINATES) > 0.0)) or bool(
            np.any(self.v_std(MAX_COORDINATES) > 0.0) or np.any(self.q_mean(MAX_COORDINATES) != 0.0)
        )


def planar_sensors(noise: Noise, joints: int = 2) -> SensorNoise:
    """The planar noise as the general sensors' spreads and biases per coordinate: x, y, ψ, the joints.

    x, y and ψ as the planar ``std``, ``mean`` and ``velocity_std`` give them (ψ in rad), then one
    entry per joint: the planar θ1, θ2 for the paper's two, and for another count of joints (a
    planar-base machine of its own, :meth:`SensorNoise.preset`) θ1, θ2 on the first two and the
    rest exact, as the paper's encoders are in every preset. The converter's mapping
    (:func:`uvms.scenario.from_planar.general_scenario_of`) and the planar base's presets.
    """
    exact = (0.0,) * max(0, joints - 2)  # the joints beyond the paper's two

    def rows(values: tuple[float, ...]) -> tuple[float, ...]:
        return (*values[: 3 + joints], *exact)

    return replace(
        SensorNoise.off(),
        coordinate_std=rows(noise.std),
        coordinate_bias=rows(noise.mean),
        rate_std=rows(noise.velocity_std),
    )


@dataclass(frozen=True)
class ThrusterSettings:
    """How the vehicle's generalized forces become thrusts (:mod:`uvms.model.thrusters`)."""

    allocation: Annotated[
        str,
        OneOf(ALLOCATION_METHODS),
        Doc("pseudo-inverse (clipped weighted least norm) or bounded (saturation-aware least squares)"),
    ] = "pseudo-inverse"
    time_constant: Annotated[
        float | None,
        Optional(Number(ge=0, lt=1)),
        Doc(
            "First-order lag of every thruster, 0 = ideal",
            "s",
            "leave it out for the model's own (the T200's 0.029 s in the preset)",
            example=0.05,
        ),
    ] = None
    thrust_fraction: Annotated[
        float,
        Number(gt=0),
        Doc("Share of each thrust curve's limits that the allocation may use, 0 < f <= 1", "-"),
    ] = 1.0
    saturation_warning: Annotated[
        float,
        Number(ge=0),
        Doc(
            "Share of the run's time at a thrust limit above which the result says the run saturated",
            "-",
            "10 %",
        ),
    ] = 0.1

    def __post_init__(self) -> None:
        check(self)
        if self.thrust_fraction > 1.0:
            raise refuse(self, Problem(("thrust_fraction",), show(self.thrust_fraction), "must be <= 1"))
        if self.saturation_warning > 1.0:
            raise refuse(
                self, Problem(("saturation_warning",), show(self.saturation_warning), "must be <= 1")
            )


@dataclass(frozen=True)
class DirectSettings:
    """Direct actuation: the controller's generalized forces on every coordinate, as the paper's.

    The command of each velocity coordinate (a free base's ν, body frame; a planar base's ẋ, ẏ, ψ̇,
    earth frame; the joints') is saturated at ``|τ_i| <= limit_i`` (the base's ``limit``, the
    joints' ``joint_limit`` or their effort ratings): the commanded τ that is logged and measured
    (chattering, RMS, high-frequency share) is the saturated one, as the planar kernel's. It then
    reaches the plant through a first-order lag ``T τ̇ = τ_c − τ`` (the base's ``time_constant``,
    the joints' ``joint_time_constant``; exact decay over each RK4 step, the step's mean applied,
    as the thrusters' lag and the planar kernel's; the actuator starts at rest).
    """

    limit: Annotated[
        float | tuple[float, ...] | None,
        Optional(PerCoordinate()),
        Doc(
            "Limit on |τ_i| of each base coordinate: one number = every coordinate, or one per "
            "velocity coordinate of the base (6 free, 3 planar)",
            "N, N m",
            "left out: none (ideal, as the paper)",
            example=150.0,
        ),
    ] = None
    time_constant: Annotated[
        float,
        NON_NEGATIVE,
        Doc("First-order lag of the base's generalized forces, 0 = ideal", "s", "the paper: none"),
    ] = 0.0
    joint_limit: Annotated[
        float | tuple[float, ...] | None,
        Optional(PerJoint(POSITIVE)),
        Doc(
            "Limit on |τ_j| of each joint's command: one number = every joint, or one per joint; "
            "the tighter of it and the joint's effort rating",
            "N m, or N",
            "left out: the joints' effort ratings (none on paper-planar)",
            example=150.0,
        ),
    ] = None
    joint_time_constant: Annotated[
        float,
        NON_NEGATIVE,
        Doc("First-order lag of the joints' torques, 0 = ideal", "s", "the paper: none"),
    ] = 0.0

    def __post_init__(self) -> None:
        check(self)

    def limits(self, nvb: int) -> np.ndarray:
        """``|τ_i|`` limits of the base's ``nvb`` coordinates (``inf``: none)."""
        return _per_coordinate(self.limit, nvb)

    def joint_limits(self, n_joints: int) -> np.ndarray:
        """``|τ_j|`` limits of the ``n_joints`` joints' commands given here (``inf``: none)."""
        return _per_coordinate(self.joint_limit, n_joints)


def _per_coordinate(value: float | tuple[float, ...] | None, n: int) -> np.ndarray:
    """One number per coordinate (``n``) of a setting given as one number or ``n`` (``inf``: left out)."""
    if value is None:
        return np.full(n, np.inf)
    out = np.array(value, dtype=np.float64).reshape(-1)
    return np.full(n, out[0]) if out.size == 1 else out


MACHINE_DEFAULTS = ("task_dim", "disturbance", "actuation", "noise")
"""The fields whose default follows the machine (left out, or ``None``): resolved on construction
(``noise``: the machine's ``zero-mean`` preset, :meth:`SensorNoise.preset`), and kept left out by
:meth:`GeneralScenario.replace` unless given with it (resolved again for a new ``model``)."""


@dataclass(frozen=True)
class GeneralScenario:
    """A spatial run's world: the model, the path, the water, the sensors, the thrusters.

    The defaults are :func:`spatial`'s station keeping with a helix in a 0.3 m/s current.
    """

    model: Annotated[
        str | ModelSpec,
        Machine(),  # from Python also a ModelSpec (a planar scenario's own parameters, to_general)
        Doc("The true plant: a preset name (uvms model list) or a model file path"),
    ] = "bluerov2-heavy-alpha"
    end_effector: Annotated[str, Text(), Doc("The task's frame (a frame of the model)")] = "end_effector"
    task_dim: Annotated[  # None on construction alone: __post_init__ resolves it (the machine's)
        int,
        Optional(Number(integer=True)),
        Doc(
            "Task dimension m: 3 = the end-effector's position, 2 = its x, y, 6 = its pose (position and "
            "orientation, the quaternion error; rows [p; ω] in the earth frame)",
            "-",
            "left out: the machine's, 2 on a planar base (it moves in x, y), else 3",
            example=3,
        ),
    ] = None  # type: ignore[assignment]
    orientation: Annotated[
        tuple[float, float, float] | None,
        Optional(Vector(3, FINITE)),
        Doc(
            "Desired orientation of the end-effector frame for a pose task (task_dim = 6): roll, pitch, "
            "yaw in the earth frame (R = Rz Ry Rx), held constant (zero angular velocity); leave it out "
            "for the frame's orientation at the initial state",
            "rad",
            example=(0.0, 0.0, 0.0),
        ),
    ] = None
    path: Annotated[
        str,
        OneOf(tuple(PATH_KINDS)),
        Doc("The end-effector's path: helix, lemniscate, circle, figure8 or paper (the paper's)"),
    ] = "helix"
    path_params: Annotated[
        Mapping[str, float],
        NumberMap(),
        Doc("Parameters of the path (uvms.scenario.paths.PATH_KINDS); missing ones take its defaults"),
    ] = field(default_factory=FrozenMap)
    current_speed: Annotated[float, Number(ge=0), Doc("Speed of the current", "m/s", "0.3 (0.2-0.5)")] = 0.3
    current_direction: Annotated[
        float,
        FINITE,
        Doc("Azimuth the current flows towards, from north (x) towards east (y)", "deg"),
    ] = 45.0
    current_elevation: Annotated[
        float,
        Number(ge=-90),
        Doc("Elevation of the current above the horizontal (up is −z in NED)", "deg"),
    ] = 0.0
    current_velocity: Annotated[
        tuple[float, float, float] | None,
        Optional(Vector(3, FINITE)),
        Doc(
            "The current's earth-frame velocity (NED) given directly; it replaces current_speed, "
            "current_direction and current_elevation (which must then keep their defaults)",
            "m/s",
            "left out: from the speed, direction and elevation",
            example=(0.1, 0.2, 0.0),
        ),
    ] = None
    disturbance: Annotated[  # None on construction alone, as task_dim
        tuple[float, float, float, float, float, float],
        Optional(Vector(6, FINITE)),
        Doc(
            "Constant disturbance on the vehicle, body frame [X, Y, Z, K, M, N] (a planar base: X, Y, N "
            "on its x, y, ψ, earth frame; Z, K, M must be 0; a fixed base: all 0)",
            "N, N, N, N m, N m, N m",
            "left out: the machine's, a tether's pull and a trim error (4, 2, -1, 0.2, 0.2, 0.3) on a "
            "free base, its X, Y, N on a planar one, none on a fixed one",
            example=BASE_DISTURBANCE,
        ),
    ] = None  # type: ignore[assignment]
    joint_disturbance: Annotated[
        PerJointValue,
        PerJoint(FINITE),
        Doc("Constant disturbance torque (or force) on the joints: one number = every joint", "N m, or N"),
    ] = 0.05
    noise: Annotated[  # None on construction alone, as task_dim
        SensorNoise,
        Optional(),
        Doc(
            "Sensor noise",
            None,
            "left out: the machine's zero-mean preset (uvms.scenario.SensorNoise.preset, as --noise "
            "zero-mean): on a planar base the paper's per coordinate (x, y 0.01 m, ψ 0.2°, the joints "
            "exact, no rate noise), on a free or fixed base SensorNoise's defaults (each key's source); "
            "a table given takes those defaults for the keys it leaves out (from Python or a plain dict: "
            "a file gives every key)",
        ),
    ] = None  # type: ignore[assignment]
    uncertainty: Annotated[
        float,
        Number(ge=0, lt=1),
        Doc(
            "Parameter error of the controller's model: every body's mass, inertia, added mass and "
            "damping scaled (uvms.scenario.general.perturbed_spec)",
            "-",
            "20 %",
        ),
    ] = 0.2
    uncertainty_model: Annotated[
        str, OneOf(UNCERTAINTY_MODELS), Doc("uniform, under, over or normal, as the planar scenario's")
    ] = "uniform"
    uncertainty_draw: Annotated[
        str,
        OneOf(UNCERTAINTY_DRAWS),
        Doc(
            "Which parameters the uncertainty scales: bodies (5 factors per body: mass, inertia, added "
            "mass, linear and quadratic damping; perturbed_spec) or planar (the paper's machine alone: "
            "one factor per parameter of uvms.params.UNCERTAIN_FIELDS, the planar scenario's draw, "
            "UVMSParams.perturbed; refused on a machine without the planar model's form)",
        ),
    ] = "bodies"
    uncertainty_weights: Annotated[
        tuple[float, float, float, float] | None,
        Optional(Vector(4, NON_NEGATIVE)),
        Doc(
            "With uncertainty_draw = planar: per-group weights of the uncertainty fraction, in the order "
            "vehicle_inertia, added_mass, damping, links (uvms.params.UncertaintyWeights), as the planar "
            "scenario's",
            "",
            "leave it out for 1 on every group",
            example=(1.0, 1.0, 0.5, 1.0),
        ),
    ] = None
    posture: Annotated[
        PerJointValue | None,
        Optional(PerJoint(FINITE)),
        Doc(
            "Initial joint angles (and the null-space posture): one number = every joint",
            "rad, or m",
            "left out: the machine's (PRESET_POSTURES: bluerov2-heavy-alpha 0, -0.5, -0.5, 0), else the "
            "model's zero",
            example=0.0,
        ),
    ] = None
    initial_attitude: Annotated[
        tuple[float, float, float],
        Vector(3, FINITE),
        Doc(
            "Initial attitude of the base: roll, pitch, yaw in the earth frame (R = Rz Ry Rx); a planar "
            "base takes the yaw alone as its ψ (roll and pitch must be 0), a fixed base none (all 0)",
            "rad",
            "level, facing north",
        ),
    ] = (0.0, 0.0, 0.0)
    initial_offset: Annotated[
        tuple[float, float, float],
        Vector(3, FINITE),
        Doc(
            "Initial offset of the end-effector from the path's start, earth frame (the base is placed "
            "so that the end-effector starts there); a planar base: z must be 0; a fixed base: all 0",
            "m",
            "on the path",
        ),
    ] = (0.0, 0.0, 0.0)
    initial_velocity: Annotated[
        tuple[float, float, float],
        Vector(3, FINITE),
        Doc(
            "Initial velocity of the whole machine as one rigid translation, earth frame (a free base's "
            "ν = Rᵀ v, the joints at rest); a planar base: z must be 0; a fixed base: all 0",
            "m/s",
            "at rest",
        ),
    ] = (0.0, 0.0, 0.0)
    null_posture: Annotated[
        PerJointValue | None,
        Optional(PerJoint(FINITE)),
        Doc(
            "The joints' reference of the null-space posture term (dev = q_j − ref_j; and of the posture "
            "deviation metric): one number = every joint",
            "rad, or m",
            "left out: the initial joint angles (posture)",
            example=0.0,
        ),
    ] = None
    null_base_pose: Annotated[
        tuple[float, float, float, float, float, float] | None,
        Optional(Vector(6, FINITE)),
        Doc(
            "The base's reference of the null-space station term: x, y, z, roll, pitch, yaw in the earth "
            "frame (R = Rz Ry Rx); a planar base takes x, y and the yaw as ψ (z, roll, pitch must be 0); "
            "a fixed base has none (leave it out)",
            "m, rad",
            "left out: the initial pose of the base",
            example=(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        ),
    ] = None
    null_damping: Annotated[
        Six,
        Doc(
            "Null-space damping rate of the vehicle's ν: τ₀ = M̂ (−D v − K dev), inertia-weighted by the "
            "controller's model",
            "1/s",
        ),
    ] = (3.0, 3.0, 3.0, 3.0, 3.0, 3.0)
    null_stiffness: Annotated[
        Six,
        Doc(
            "Null-space stiffness of the vehicle's station (position, in body axes) and attitude "
            "(rotation vector from the initial attitude; roll and pitch are the hold's)",
            "1/s²",
        ),
    ] = (2.0, 2.0, 2.0, 0.0, 0.0, 2.0)
    null_integral: Annotated[
        Six,
        Doc(
            "Null-space integral gain on the vehicle's station and attitude (removes the offset the "
            "current's drag, unknown to the controller's model, would leave)",
            "1/s³",
        ),
    ] = (1.0, 1.0, 1.0, 0.0, 0.0, 1.0)
    null_bias: Annotated[
        bool,
        Flag(),
        Doc("Add the model's bias forces n̂ (gravity, buoyancy, Coriolis, damping) to τ₀ before projection"),
    ] = True
    null_weighting: Annotated[
        str,
        OneOf(NULL_WEIGHTINGS),
        Doc(
            "How the null-space gains act: inertia (τ₀ = M̂ a₀, the gains rates in 1/s, 1/s², 1/s³) or "
            "none (τ₀ = a₀: the gains null_*, joint_damping, joint_stiffness in torque units, N s/m, "
            "N m s/rad, N/m, N m/rad, and the deviation of revolute joints and a planar base's ψ "
            "wrapped to (-π, π], the planar scenario's null-space command)",
        ),
    ] = "inertia"
    joint_servo: Annotated[
        bool,
        Flag(),
        Doc(
            "Add joint servos in torque units to the null-space command, τ_s = −K_p dev − K_d q̇ − K_i ∫dev "
            "(joint_kp, joint_kd, joint_ki), as a real arm's joints hold their posture; off: the "
            "inertia-weighted rates alone, which leave the Alpha's wrist to wind under joint_disturbance"
        ),
    ] = True
    joint_servo_bandwidth: Annotated[
        float | None,
        Optional(POSITIVE),
        Doc(
            "ω of the default joint servos: K_p = 3 J ω², K_d = 3 J ω, K_i = J ω³ with J = M_jj at the "
            "posture, on the joints the position task does not move (SERVO_REACH), none on the others",
            "rad/s",
            f"left out: {JOINT_SERVO_BANDWIDTH:g} (JOINT_SERVO_BANDWIDTH); on the Alpha, its wrist alone",
            example=JOINT_SERVO_BANDWIDTH,
        ),
    ] = None
    joint_kp: Annotated[
        PerJointValue | None,
        Optional(PerJoint(NON_NEGATIVE)),
        Doc(
            "Joint servo stiffness K_p: one number = every joint",
            "N m/rad",
            "left out: 3 J ω² on the joints the task does not move, 0 on the others (joint_servo_bandwidth)",
            example=0.0,
        ),
    ] = None
    joint_kd: Annotated[
        PerJointValue | None,
        Optional(PerJoint(NON_NEGATIVE)),
        Doc("Joint servo damping K_d: one number = every joint", "N m s/rad", "left out: 3 J ω, as K_p", 0.0),
    ] = None
    joint_ki: Annotated[
        PerJointValue | None,
        Optional(PerJoint(NON_NEGATIVE)),
        Doc(
            "Joint servo integral gain K_i (0: a constant joint torque d leaves d / K_p): one number = "
            "every joint",
            "N m/(rad s)",
            "left out: J ω³, as K_p",
            example=0.0,
        ),
    ] = None
    joint_damping: Annotated[
        PerJointValue,
        PerJoint(NON_NEGATIVE),
        Doc(
            "Null-space damping rate of the joints (inertia-weighted, with the servos): one number = "
            "every joint",
            "1/s",
        ),
    ] = 4.0
    joint_stiffness: Annotated[
        PerJointValue,
        PerJoint(NON_NEGATIVE),
        Doc(
            "Null-space stiffness of the joints towards the posture (inertia-weighted): one number = "
            "every joint",
            "1/s²",
        ),
    ] = 4.0
    roll_pitch_hold: Annotated[
        bool,
        Flag(),
        Doc(
            "Hold roll and pitch level: a PD on the tilt of the body's down axis, added to the "
            "null-space command before its projection"
        ),
    ] = True
    hold_stiffness: Annotated[
        float,
        NON_NEGATIVE,
        Doc(
            "Roll/pitch hold stiffness (of M̂-weighted τ₀)",
            "1/s²",
            "15 rad/s, critically damped with the damping",
        ),
    ] = 225.0
    hold_damping: Annotated[float, NON_NEGATIVE, Doc("Roll/pitch hold damping", "1/s")] = 30.0
    actuation: Annotated[  # None on construction alone, as task_dim
        str,
        Optional(OneOf(ACTUATIONS)),
        Doc(
            "How the base's generalized forces reach the plant: thrusters (allocation, limits, lag) or "
            "direct (generalized forces on the base's coordinates, the paper's way; [scenario.direct])",
            "-",
            "left out: thrusters where the machine has them, else direct",
            example="thrusters",
        ),
    ] = None  # type: ignore[assignment]
    thrusters: Annotated[ThrusterSettings, Doc("Thrust allocation, limits and lag")] = field(
        default_factory=ThrusterSettings
    )
    direct: Annotated[DirectSettings, Doc("Direct actuation's limits and lag (actuation = direct)")] = field(
        default_factory=DirectSettings
    )
    duration: Annotated[float, POSITIVE, Doc("Simulated time", "s")] = 60.0
    dt: Annotated[float, POSITIVE, Doc("RK4 step", "s")] = 2e-3
    control_period: Annotated[
        float, POSITIVE, Doc("Controller, observer and allocation period", "s", "a multiple of dt")
    ] = 1e-2
    log_period: Annotated[float, POSITIVE, Doc("Logging period", "s", "a multiple of control_period")] = 0.05
    divergence_bound: Annotated[
        float, POSITIVE, Doc("A run stops as diverged when any |q_i| or |v_i| exceeds this", "m, rad, m/s")
    ] = 1e3
    settle_tolerance: Annotated[
        float,
        POSITIVE,
        Doc(
            "|e_a| band for the settling time, on every task axis", "m; rad on a pose task's orientation rows"
        ),
    ] = 0.005
    hf_cutoff: HfCutoff = None
    events: Annotated[
        tuple[Payload | ThrusterLoss, ...] | None,
        Optional(EventList()),
        Doc(
            "Events during the run, each a table with its kind: payload (time [s], mass [kg], volume "
            "[m³], frame, offset [m]: a point payload the true plant picks up, unknown to the "
            "controller's model) or thruster_loss (time [s], thruster: index or name, told: whether "
            "the allocation knows); in a file [[scenario.events]] tables (docs/spatial.md, 'Events "
            "during a run')",
            "-",
            "left out: none",
            example=[{"kind": "payload", "time": 20.0, "mass": 0.5, "volume": 0.000194}],
        ),
    ] = None

    def __post_init__(self) -> None:
        check(self)
        spec = self.spec()  # the model must load
        base = spec.base.joint
        given = {n for n in MACHINE_DEFAULTS if getattr(self, n) is not None}
        object.__setattr__(self, "_machine_defaults", frozenset(MACHINE_DEFAULTS) - given)
        rows = BASE_ROWS[base]
        machine: dict[str, Callable[[], Any]] = {
            "task_dim": lambda: 2 if base == "planar" else 3,
            "disturbance": lambda: tuple(BASE_DISTURBANCE[r] if r in rows else 0.0 for r in range(6)),
            "actuation": lambda: "thrusters" if spec.thrusters else "direct",
            "noise": lambda: SensorNoise.preset("zero-mean", base, velocity_count(spec)),
        }
        for name in MACHINE_DEFAULTS:
            if name not in given:
                object.__setattr__(self, name, machine[name]())
        problems: list[Problem] = []
        if self.task_dim not in TASK_DIMENSIONS:
            rule = "must be 2 (x, y), 3 (position) or 6 (pose)"
            problems.append(Problem(("task_dim",), show(self.task_dim), rule))
        if self.orientation is not None and self.task_dim != 6:
            problems.append(
                Problem(("orientation",), show(self.orientation), "is the pose task's (task_dim = 6) alone")
            )
        try:
            GeneralPath(self.path, dict(self.path_params))
        except ValueError as exc:
            problems.append(Problem(("path_params",), show(dict(self.path_params)), str(exc)))
        for name, value, unit in (
            ("control_period", self.control_period, self.dt),
            ("log_period", self.log_period, self.control_period),
        ):
            n = round(value / unit)
            if n < 1 or abs(n * unit - value) > 1e-9 * value:
                problems.append(Problem((name,), show(value), f"must be a whole multiple of {unit!r}"))
        if self.duration < self.log_period:
            problems.append(Problem(("duration",), show(self.duration), "must be at least one log period"))
        nyquist = 0.5 / self.control_period
        if self.hf_cutoff is not None and self.hf_cutoff >= nyquist:
            rule = f"must be below the control rate's Nyquist frequency 1/(2 control_period), {nyquist:g} Hz"
            problems.append(Problem(("hf_cutoff",), show(self.hf_cutoff), rule))
        if problems:
            raise Invalid(problems, type(self).__name__)
        nv = velocity_count(spec)
        if self.task_dim > nv or (self.task_dim == 6 and base != "free"):
            raise refuse(
                self,
                Problem(
                    ("task_dim",),
                    show(self.task_dim),
                    f"must be at most what the model provides: {spec.name!r} has a {base} base "
                    f"and {nv} degrees of freedom; a pose (6) needs a free base",
                ),
            )
        if self.task_dim == 3 and base == "planar":
            raise refuse(
                self,
                Problem(
                    ("task_dim",),
                    show(self.task_dim),
                    f"must be 2 (x, y) on {spec.name!r}: a planar base moves in x, y and ψ, not in z",
                ),
            )
        names = spec.frame_names()
        if self.end_effector not in names:
            raise refuse(
                self,
                Problem(
                    ("end_effector",),
                    show(self.end_effector),
                    f"must be a frame of {spec.name!r} ({', '.join(names)})",
                ),
            )
        n_joints = len(spec.bodies) - 1
        self._check_base(spec)
        lengths = [
            Problem(
                (name,),
                show(list(value)),
                f"must be one number (every joint) or a list of 1 or {n_joints} (one per joint of "
                f"{spec.name!r}); got {len(value)}",
            )
            for name in PER_JOINT
            if isinstance(value := getattr(self, name), tuple) and len(value) not in (1, n_joints)
        ]
        if lengths:
            raise Invalid(lengths, type(self).__name__)
        self._check_actuation(spec)
        self._check_reach(spec)
        self._check_settings(spec)
        self._check_events(spec)

    def _check_events(self, spec: ModelSpec) -> None:
        """Refuse an event the run or the machine cannot have: its time, frame, thruster or rank.

        At most one event of each kind; the time inside the run (0 < time < duration); a payload's
        frame one of the model's; a thruster loss on a machine actuated by thrusters, of one of its
        thrusters, leaving thrusters that still control the base's surge, sway, heave and yaw (as
        :meth:`_check_actuation` asks of the whole set): a run that cannot hold its station is
        refused rather than run, told or not.
        """
        events = self.events or ()
        problems: list[Problem] = []
        seen: set[str] = set()
        for i, ev in enumerate(events):
            at = ("events", i)
            if ev.kind in seen:
                rule = f"a second {ev.kind} event: give at most one event of each kind"
                problems.append(Problem((*at, "kind"), show(ev.kind), rule))
            seen.add(ev.kind)
            if not ev.time < self.duration:
                rule = f"must be inside the run, 0 < time < duration = {self.duration:g} s"
                problems.append(Problem((*at, "time"), show(ev.time), rule))
            if isinstance(ev, Payload):
                frame = self.end_effector if ev.frame is None else ev.frame
                if frame not in spec.frame_names():
                    rule = f"must be a frame of {spec.name!r} ({', '.join(spec.frame_names())})"
                    problems.append(Problem((*at, "frame"), show(frame), rule))
            else:
                problems.extend(self._loss_problems(spec, ev, at))
        if problems:
            raise Invalid(problems, type(self).__name__)

    def _loss_problems(self, spec: ModelSpec, ev: ThrusterLoss, at: tuple[str | int, ...]) -> list[Problem]:
        """The problems of a thruster loss on ``spec``: no thrusters, no such thruster, lost rank."""
        if self.actuation != "thrusters":
            why = "it has none" if not spec.thrusters else "actuation = direct"
            rule = f"needs a machine actuated by thrusters: {spec.name!r} ({spec.base.joint} base): {why}"
            return [Problem((*at, "thruster"), show(ev.thruster), rule)]
        names = [t.name for t in spec.thrusters]
        i = ev.index(names)
        if i < 0:
            rule = (
                f"must be an index 0-{len(names) - 1} or a name of the thrusters of {spec.name!r} "
                f"({', '.join(names)})"
            )
            return [Problem((*at, "thruster"), show(ev.thruster), rule)]
        need = [d for d in THRUSTER_DOFS[spec.base.joint] if d not in ("roll", "pitch")]
        B = np.delete(spec.allocation_matrix()[[THRUSTER_DOFS["free"].index(d) for d in need]], i, axis=1)
        rank = int(np.linalg.matrix_rank(B))
        if rank < len(need):
            rule = (
                f"the other thrusters of {spec.name!r} cannot control {', '.join(need)} (allocation rank "
                f"{rank} of {len(need)} without {names[i]!r}): the run could not hold its station"
            )
            return [Problem((*at, "thruster"), show(ev.thruster), rule)]
        return []

    def payload(self) -> Payload | None:
        """The payload event, if any."""
        return next((e for e in self.events or () if isinstance(e, Payload)), None)

    def thruster_loss(self) -> ThrusterLoss | None:
        """The thruster loss event, if any."""
        return next((e for e in self.events or () if isinstance(e, ThrusterLoss)), None)

    def event_period(self, event: Payload | ThrusterLoss) -> int:
        """The control period ``k_e`` that ``event`` acts from (:func:`uvms.scenario.events.event_period`)."""
        return event_period(event.time, self.control_period)

    def _check_settings(self, spec: ModelSpec) -> None:
        """Refuse a current given twice, the planar draw off the paper's machine, wrong noise lengths."""
        nv = velocity_count(spec)
        for name in ("coordinate_std", "coordinate_bias", "rate_std"):
            value = getattr(self.noise, name)
            if isinstance(value, tuple) and len(value) not in (1, nv):
                raise refuse(
                    self,
                    Problem(
                        ("noise", name),
                        show(list(value)),
                        f"must be one number or {nv} (one per velocity coordinate of {spec.name!r}); "
                        f"got {len(value)}",
                    ),
                )
        if self.current_velocity is not None:
            changed = [
                n
                for n in ("current_speed", "current_direction", "current_elevation")
                if getattr(self, n) != type(self).__dataclass_fields__[n].default
            ]
            if changed:
                raise refuse(
                    self,
                    Problem(
                        ("current_velocity",),
                        show(list(self.current_velocity)),
                        f"replaces {', '.join(changed)}: give the current one way",
                    ),
                )
        if self.uncertainty_weights is not None and self.uncertainty_draw != "planar":
            raise refuse(
                self,
                Problem(
                    ("uncertainty_weights",),
                    show(list(self.uncertainty_weights)),
                    "weighs the planar draw's groups: needs uncertainty_draw = planar",
                ),
            )
        if self.uncertainty_draw == "planar":
            from uvms.models.planar import planar_params

            try:
                planar_params(spec)
            except ValueError as exc:
                raise refuse(
                    self,
                    Problem(
                        ("uncertainty_draw",),
                        show(self.uncertainty_draw),
                        f"needs the paper's planar machine; {spec.name!r}: {exc}",
                    ),
                ) from None

    def _check_base(self, spec: ModelSpec) -> None:
        """Refuse what the base cannot do: a disturbance, start or station on rows it lacks.

        A fixed base has none (it does not move); a planar base moves in x, y and ψ alone.
        """
        base = spec.base.joint
        rows = BASE_ROWS[base]
        if base != "free":
            moves = "a fixed base does not move" if base == "fixed" else "a planar base moves in x, y, ψ only"
            if base == "fixed" and self.null_base_pose is not None:
                rule = f"must be left out: a fixed base has no station ({spec.name!r})"
                raise refuse(self, Problem(("null_base_pose",), show(list(self.null_base_pose)), rule))
            for name, lacks in (
                ("initial_attitude", (0, 1, 2) if base == "fixed" else (0, 1)),
                ("initial_offset", (0, 1, 2) if base == "fixed" else (2,)),
                ("initial_velocity", (0, 1, 2) if base == "fixed" else (2,)),
                ("null_base_pose", (0, 1, 2, 3, 4, 5) if base == "fixed" else (2, 3, 4)),
            ):
                value = getattr(self, name)
                if value is not None and any(value[i] != 0.0 for i in lacks):
                    which = NAMES[name]
                    rule = f"must be 0 on {', '.join(which[i] for i in lacks)}: {moves} ({spec.name!r})"
                    raise refuse(self, Problem((name,), show(list(value)), rule))
        extra = [i for i, x in enumerate(self.disturbance) if x != 0.0 and i not in rows]
        if extra:
            names = ["X", "Y", "Z", "K", "M", "N"]
            rule = (
                "must be 0 on every row: a fixed base does not move"
                if base == "fixed"
                else f"must be 0 on {', '.join(names[i] for i in extra)}: a planar base moves in x, y, ψ only"
            )
            raise refuse(
                self, Problem(("disturbance",), show(list(self.disturbance)), f"{rule} ({spec.name!r})")
            )

    def _check_actuation(self, spec: ModelSpec) -> None:
        """Refuse an actuation that cannot provide the task: no thrusters, or too few base DOFs."""
        base = spec.base.joint
        if self.actuation == "thrusters":
            if not spec.thrusters:
                raise refuse(
                    self,
                    Problem(
                        ("actuation",),
                        show(self.actuation),
                        f"{spec.name!r} has no thrusters ({base} base): use direct, or a model with "
                        "thrusters (a URDF: uvms model import FILE --thrusters-from PRESET)",
                    ),
                )
            need = tuple(d for d in THRUSTER_DOFS[base] if d not in ("roll", "pitch"))
            rows = [THRUSTER_DOFS["free"].index(d) for d in need]
            B = spec.allocation_matrix()[rows]
            missing = [d for d in need if d not in spec.controlled_dofs()]
            rank = int(np.linalg.matrix_rank(B))
            if missing or rank < len(need):
                lacks = (
                    f"its thruster_dofs are {', '.join(spec.controlled_dofs())}, without {', '.join(missing)}"
                    if missing
                    else f"their allocation matrix has rank {rank} of {len(need)} on those rows"
                )
                raise refuse(
                    self,
                    Problem(
                        ("actuation",),
                        show(self.actuation),
                        f"the thrusters of {spec.name!r} must control {', '.join(need)} (the task and "
                        f"the null-space station need them; roll and pitch may be left to the restoring "
                        f"moments): {lacks}",
                    ),
                )
        nvb = len(BASE_ROWS[base])
        limit = self.direct.limit
        if isinstance(limit, tuple) and len(limit) not in (1, nvb):
            raise refuse(
                self,
                Problem(
                    ("direct", "limit"),
                    show(list(limit)),
                    f"must be one number or {nvb} (one per velocity coordinate of the {base} base of "
                    f"{spec.name!r}); got {len(limit)}",
                ),
            )
        n_joints = len(spec.bodies) - 1
        limit = self.direct.joint_limit
        if isinstance(limit, tuple) and len(limit) not in (1, n_joints):
            raise refuse(
                self,
                Problem(
                    ("direct", "joint_limit"),
                    show(list(limit)),
                    f"must be one number or {n_joints} (one per joint of {spec.name!r}); got {len(limit)}",
                ),
            )

    def high_frequency_cutoff(self) -> float:
        """The cutoff of ``hf_share`` [Hz]: ``hf_cutoff``, else 5 Hz; NaN if that is too high.

        :func:`uvms.scenario.high_frequency_cutoff`, the planar scenario's rule.
        """
        return high_frequency_cutoff(self.hf_cutoff, self.control_period)

    @property
    def machine(self) -> str:
        """The machine's name: ``model`` as given (a preset or a model file), or its ModelSpec's name."""
        return self.model.name if isinstance(self.model, ModelSpec) else self.model

    def spec(self) -> ModelSpec:
        """The true plant's :class:`~uvms.models.ModelSpec`."""
        if isinstance(self.model, ModelSpec):
            return self.model
        if self.model in PRESETS:
            return preset(self.model)
        path = Path(self.model)
        if not path.is_file():
            raise refuse(
                self,
                Problem(
                    ("model",), show(self.model), f"must be a preset ({', '.join(PRESETS)}) or a model file"
                ),
            )
        return load_file(path)

    def per_joint(self, name: str, n_joints: int) -> np.ndarray:
        """The per-joint setting ``name`` (one of :data:`PER_JOINT`, given) as ``n_joints`` numbers.

        One number (or a list of one) is every joint's. A setting left out (``None``: the posture
        and the servo gains) is derived from the machine by :meth:`joint_posture` and
        :meth:`servo_gains`, which call this for a given one.
        """
        value = getattr(self, name)
        if name not in PER_JOINT or value is None:
            raise ValueError(f"{name!r}: not a given per-joint setting ({', '.join(PER_JOINT)})")
        out = np.array(value, dtype=np.float64).reshape(-1)
        return np.full(n_joints, out[0]) if out.size == 1 else out

    def joint_posture(self, spec: ModelSpec | None = None) -> np.ndarray:
        """The joints' posture [rad, or m]: ``posture``, else the machine's (:data:`PRESET_POSTURES`, else 0).

        ``spec`` is the scenario's model (:meth:`spec`), if the caller holds it.
        """
        spec = self.spec() if spec is None else spec
        n = len(spec.bodies) - 1
        if self.posture is not None:
            return self.per_joint("posture", n)
        if isinstance(self.model, str) and self.model in PRESET_POSTURES:
            return np.array(PRESET_POSTURES[self.model], dtype=np.float64)
        return np.zeros(n)

    def servo_gains(self, spec: ModelSpec | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(K_p, K_d, K_i)`` of the joint servos, one per joint [N m/rad, N m s/rad, N m/(rad s)].

        A gain given (``joint_kp``, ``joint_kd``, ``joint_ki``) is taken as given. One left out is
        derived from the machine (the true model ``spec``, at :meth:`joint_posture`): on each joint
        that the position task does not move, whose column of the end-effector origin's Jacobian
        is shorter than :data:`SERVO_REACH` at the posture and with every joint turned by
        :data:`SERVO_TURN` off it (a wrist that rolls about the tool axis), the triple
        pole at ω = ``joint_servo_bandwidth``, ``K_p = 3 J ω², K_d = 3 J ω, K_i = J ω³`` with
        ``J = M_jj`` at the posture, each to three significant figures; on the others 0, which
        leaves them to the inertia-weighted rates (a servo there fights the task through ``P_N``:
        docs/spatial.md, "Joint servos"). On ``bluerov2-heavy-alpha`` that is
        :data:`JOINT_SERVO_GAINS`.
        """
        spec = self.spec() if spec is None else spec
        n = len(spec.bodies) - 1
        names = ("joint_kp", "joint_kd", "joint_ki")
        if all(getattr(self, k) is not None for k in names):
            return self.per_joint("joint_kp", n), self.per_joint("joint_kd", n), self.per_joint("joint_ki", n)
        from uvms.model.multibody.system import Multibody

        body = Multibody(spec)
        q = body.neutral()
        q[body.nq - n :] = self.joint_posture(spec)
        inertia = np.diag(body.mass_matrix(q))[body.nv - n :]
        reach = np.zeros(n)
        for turn in (0.0, SERVO_TURN):  # at the posture, and with every joint moved off it
            q[body.nq - n :] = self.joint_posture(spec) + turn
            J = body.frame_jacobian(q, self.end_effector)[:3, body.nv - n :]
            reach = np.maximum(reach, np.linalg.norm(J, axis=0))
        w = JOINT_SERVO_BANDWIDTH if self.joint_servo_bandwidth is None else self.joint_servo_bandwidth
        derived = [
            np.array(
                [
                    float(f"{g:.3g}") if r < SERVO_REACH else 0.0
                    for g, r in zip(inertia * k, reach, strict=True)
                ]
            )
            for k in (3.0 * w**2, 3.0 * w, w**3)
        ]
        gains = tuple(
            derived[i] if getattr(self, k) is None else self.per_joint(k, n) for i, k in enumerate(names)
        )
        return gains[0], gains[1], gains[2]

    def path_spec(self) -> GeneralPath:
        """The desired path: ``path`` with ``path_params``, the parameters left out by the machine's rule.

        On a free base the kind's defaults (:data:`~uvms.scenario.paths.PATH_KINDS`, made for the
        BlueROV2 Heavy with the Alpha: the vehicle is placed so that the end-effector starts on the
        path). On a planar or fixed base, whose arm cannot be carried to the path, the rule of
        :func:`machine_path_defaults`: the centre left out puts the path's start at the end-effector's
        initial position, and the lengths left out scale with the arm's reach.
        """
        cached = self.__dict__.get("_path_spec")
        if cached is None:
            params = dict(self.path_params)
            spec = self.spec()
            if spec.base.joint != "free":
                start, _, reach = arm_geometry(spec, self.joint_posture(spec), self.end_effector)
                params = {**machine_path_defaults(self.path, start, reach, spec.base.joint), **params}
            cached = GeneralPath(self.path, params)
            object.__setattr__(self, "_path_spec", cached)
        return cached

    def _check_reach(self, spec: ModelSpec) -> None:
        """Refuse, on a fixed base, a path whose start the arm cannot reach from where it stands."""
        if spec.base.joint != "fixed":
            return
        start = self.path_spec().evaluate(0.0)[0, :3]
        _, origin, reach = arm_geometry(spec, self.joint_posture(spec), self.end_effector)
        distance = float(np.linalg.norm(start - origin))
        if distance > reach:
            at = ", ".join(f"{x:.3g}" for x in start)
            raise refuse(
                self,
                Problem(
                    ("path_params",),
                    show(dict(self.path_params)),
                    f"the path starts at ({at}) m, {distance:.3g} m from the first joint of {spec.name!r} "
                    f"(a fixed base), beyond the arm's reach of {reach:.3g} m (its links' lengths from "
                    f"the first joint to {self.end_effector!r}); leave the centre out to start at the "
                    "end-effector",
                ),
            )

    def current(self) -> np.ndarray:
        """The current's earth-frame velocity (NED) [m/s]: ``current_velocity``, else from the speed."""
        if self.current_velocity is not None:
            return np.array(self.current_velocity, dtype=np.float64)
        az = math.radians(self.current_direction)
        el = math.radians(self.current_elevation)
        h = self.current_speed * math.cos(el)
        return np.array([h * math.cos(az), h * math.sin(az), -self.current_speed * math.sin(el)])

    def steps_per_control(self) -> int:
        """RK4 steps per control period."""
        return round(self.control_period / self.dt)

    def controls_per_log(self) -> int:
        """Control periods per log row."""
        return round(self.log_period / self.control_period)

    def control_samples(self) -> int:
        """Control periods in the run."""
        return math.floor(self.duration / self.control_period + 1e-9)

    def to_general(self) -> GeneralScenario:
        """The scenario itself: it is its own general form (the planar scenario's method, on either)."""
        return self

    to_spatial = to_general  # the old name of to_general, kept for users' scripts: the same method

    def replace(self, **changes: Any) -> GeneralScenario:
        """A copy with ``changes`` (validated again).

        The fields whose default follows the machine (:data:`MACHINE_DEFAULTS`) and were left out
        here are left out again unless ``changes`` gives them: with a new ``model`` they are the new
        machine's defaults, and a copy of any other change still has them left out (so that
        ``replace(duration=...).replace(model=...)`` is ``replace(duration=..., model=...)``).
        """
        for name in getattr(self, "_machine_defaults", ()):
            changes.setdefault(name, None)
        return replace(self, **changes)

    @property
    def base(self) -> str:
        """The machine's base joint: ``free``, ``planar`` or ``fixed``."""
        return self.spec().base.joint

    def noise_preset(self, name: str) -> SensorNoise:
        """The sensor noise ``--noise name`` gives on this scenario's machine (:meth:`SensorNoise.preset`)."""
        spec = self.spec()
        return SensorNoise.preset(name, spec.base.joint, velocity_count(spec))

    def base_rows(self, spec: ModelSpec | None = None) -> tuple[int, ...]:
        """The rows of a vehicle 6-vector that the base's velocity coordinates take (:data:`BASE_ROWS`)."""
        return BASE_ROWS[(self.spec() if spec is None else spec).base.joint]

    def base_disturbance(self, spec: ModelSpec | None = None) -> np.ndarray:
        """The constant disturbance on the base's velocity coordinates (free 6, planar 3, fixed 0)."""
        return np.array([self.disturbance[r] for r in self.base_rows(spec)], dtype=np.float64)

    def to_dict(self) -> dict[str, Any]:
        """Plain-typed form (for a run's metadata)."""
        return _to_dict(self)


REFERENCE_REACH = 0.42
"""The reach [m] the free base's path defaults were made for: the Reach Alpha 5's, its links'
lengths from joint E to the jaw tip (:func:`arm_geometry` on ``alpha5-fixed``: 0.4245 m)."""


def arm_geometry(spec: ModelSpec, posture: np.ndarray, frame: str) -> tuple[np.ndarray, np.ndarray, float]:
    """``(p_ee, p_1, reach)`` of the arm with its base at the earth origin, level, facing north.

    ``p_ee`` is the frame's origin at the joints' ``posture`` [m], ``p_1`` the first joint's origin
    [m], ``reach`` the sum of the lengths from the first joint to the frame: each joint's offset from
    the one before and the frame's offset from its body (the prismatic joints' upper travel added),
    an upper bound on ``|p_ee − p_1|`` at any posture [m].
    """
    from uvms.model.multibody.system import Multibody

    body = Multibody(spec)
    q = body.neutral()
    n = len(spec.bodies) - 1
    q[body.nq - n :] = posture
    p_ee = body.frame_position(q, frame)
    bodies = {b.name: b for b in spec.bodies}
    first = spec.bodies[1]
    assert first.joint is not None
    p_1 = np.array(first.joint.xyz, dtype=np.float64)
    if body.nq - n == 7:  # a free base's position comes first, its attitude level: p_1 is in body axes
        p_1 = p_1 + q[:3]
    f = next(x for x in spec.frames if x.name == frame) if frame not in bodies else None
    name = f.body if f is not None else frame
    reach = float(np.linalg.norm(f.xyz)) if f is not None else 0.0
    while name != first.name and bodies[name].parent is not None:
        b = bodies[name]
        assert b.joint is not None
        reach += float(np.linalg.norm(b.joint.xyz))
        if b.joint.type == "prismatic":
            reach += abs(b.joint.upper or 0.0)
        name = b.parent  # type: ignore[assignment]
    return p_ee, p_1, reach


def machine_path_defaults(kind: str, start: np.ndarray, reach: float, base: str) -> dict[str, float]:
    """The path's parameters on a planar or fixed base, where a parameter is left out.

    The centre puts the path's start at ``start`` (the end-effector's initial position [m]); the
    lengths (a helix's or a circle's ``r`` and the helix's ``rise``, a lemniscate's or a figure
    eight's ``a`` and ``b``) are the kind's defaults times ``reach / REFERENCE_REACH`` (the defaults
    were made for the Alpha's 0.4 m), so that the arm keeps its share of the work; on a planar base
    the helix does not rise (the base moves in x, y only). The paper's path keeps its own numbers
    (the paper's, in metres).
    """
    k = PATH_KINDS[kind]
    d = dict(zip(k.names, k.defaults, strict=True))
    scale = reach / REFERENCE_REACH
    x, y, z = (float(v) for v in start)
    if "r" in d:  # a helix or a circle: centred r behind the start
        r = d["r"] * scale
        out = {"cx": x - r, "cy": y, "cz": z, "r": r}
        if "rise" in d:
            out["rise"] = 0.0 if base == "planar" else d["rise"] * scale
        return out
    if "a" in d:  # a lemniscate or a figure eight: centred at the start
        return {"cx": x, "cy": y, "cz": z, "a": d["a"] * scale, "b": d["b"] * scale}
    return {}


def perturbed_spec(
    spec: ModelSpec, fraction: float, rng: np.random.Generator, model: str = "uniform"
) -> ModelSpec:
    """The controller's model: every body's mass, inertia, added mass and damping scaled.

    Like :meth:`uvms.params.UVMSParams.perturbed`: ``uniform`` scales each of the body's mass,
    inertia (all six entries by one factor, so it stays physical), added mass, linear and quadratic
    damping by its own ``1 + δ``, δ uniform on [−f, f] (bodies in chain order, the fields in that
    order); ``under``/``over`` by ``1 ∓ f``; ``normal`` with δ normal of std f, clipped at 0.2.
    The geometry, the buoyancy and the thrusters stay exact.
    """
    fields_ = ("mass", "inertia", "added_mass", "linear_damping", "quadratic_damping")
    bodies = []
    for b in spec.bodies:
        if model == "uniform":
            k = 1.0 + rng.uniform(-fraction, fraction, size=len(fields_))
        elif model == "normal":
            k = np.maximum(1.0 + rng.normal(0.0, 1.0, size=len(fields_)) * fraction, 0.2)
        else:
            k = np.full(len(fields_), 1.0 - fraction if model == "under" else 1.0 + fraction)
        i = b.inertia
        bodies.append(
            replace(
                b,
                mass=float(b.mass * k[0]),
                inertia=Inertia(
                    *(float(getattr(i, n) * k[1]) for n in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"))
                ),
                added_mass=_scaled(b.added_mass, k[2]),
                linear_damping=_scaled(b.linear_damping, k[3]),
                quadratic_damping=_scaled(b.quadratic_damping, k[4]),
            )
        )
    return replace(spec, bodies=tuple(bodies))


def _scaled(value: Any, k: float) -> Any:
    arr = np.asarray(value, dtype=np.float64) * k
    return tuple(map(tuple, arr.tolist())) if arr.ndim == 2 else tuple(arr.tolist())


def spatial(**changes: Any) -> GeneralScenario:
    """The spatial working condition (any :class:`GeneralScenario` field may be changed).

    ``bluerov2-heavy-alpha`` holds station at about 0.7 m depth while its end-effector tracks a
    helix (radius 0.1 m, 30 s a lap, rising 5 cm a lap) for 60 s, in a 0.3 m/s current towards the
    north-east, with a constant disturbance, the sensor noise of :class:`SensorNoise`, 20 %
    parameter error, and its eight T200 thrusters allocated by the clipped pseudo-inverse with
    their own lag.
    """
    return GeneralScenario(**changes)


SpatialScenario = GeneralScenario
"""The old name of :class:`GeneralScenario` (a thin alias: users' scripts keep working)."""
