"""The simulated working condition: current, disturbance, sensor noise, model uncertainty, path.

:func:`paper` is the paper's "uncertain working condition" (Section 4, EQUATIONS.md §4) with the
substitute model and path; every number a user might change is a field of :class:`Scenario`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal

import numpy as np

from uvms.model.kinematics import end_effector
from uvms.model.layout import pack
from uvms.params import UVMSParams
from uvms.scenario.trajectories import KINDS, Trajectory

__all__ = ["KINDS", "Actuators", "Noise", "NullSpace", "Scenario", "Trajectory", "paper"]

Five = tuple[float, float, float, float, float]
NOISE_PRESETS = ("paper", "zero-mean", "off")
NULL_MODES = ("none", "damping", "damping+posture")


def _five(owner: str, name: str, value: Any, *, non_negative: bool = False) -> Five:
    try:
        values = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{name} = {value!r}: must be 5 numbers (x, y, ψ, θ1, θ2)") from None
    if len(values) != 5 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{owner}.{name} = {value!r}: must be 5 finite numbers (x, y, ψ, θ1, θ2)")
    if non_negative and min(values) < 0:
        raise ValueError(f"{owner}.{name} = {value!r}: every entry must be >= 0")
    return values


def _positive(owner: str, name: str, value: Any) -> float:
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not (math.isfinite(value) and value > 0)
    ):
        raise ValueError(f"{owner}.{name} = {value!r}: must be a finite number > 0")
    return float(value)


@dataclass(frozen=True)
class Noise:
    """Gaussian sensor noise on the measured ``q`` (and optionally ``q̇``), drawn per control sample.

    The measured end-effector position is computed from the measured ``q``. Units: m for x, y and
    rad for the angles (m/s, rad/s for velocities).
    """

    mean: Five = (0.0, 0.0, 0.0, 0.0, 0.0)
    """Mean of the position noise per coordinate."""
    std: Five = (0.01, 0.01, math.radians(0.2), 0.0, 0.0)
    """Standard deviation per coordinate: the paper's 0.01 m on position and 0.2° on the vehicle's
    orientation (the joint encoders are taken as exact)."""
    velocity_std: Five = (0.0, 0.0, 0.0, 0.0, 0.0)
    """Standard deviation of the velocity noise per coordinate (the paper has none)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "mean", _five("Noise", "mean", self.mean))
        object.__setattr__(self, "std", _five("Noise", "std", self.std, non_negative=True))
        object.__setattr__(
            self, "velocity_std", _five("Noise", "velocity_std", self.velocity_std, non_negative=True)
        )

    @classmethod
    def preset(cls, name: str) -> Noise:
        """``paper`` (as printed: mean 0.01 m on x and y), ``zero-mean`` (same spreads), ``off``."""
        if name == "paper":
            return cls(mean=(0.01, 0.01, 0.0, 0.0, 0.0))
        if name == "zero-mean":
            return cls()
        if name == "off":
            return cls(std=(0.0, 0.0, 0.0, 0.0, 0.0))
        raise ValueError(f"unknown noise preset {name!r}; known: {', '.join(NOISE_PRESETS)}")

    @property
    def velocity_noise(self) -> bool:
        """Whether any velocity noise is drawn."""
        return max(self.velocity_std) > 0.0


@dataclass(frozen=True)
class NullSpace:
    """The secondary command τ₀ in ``τ = Jᵀ F_μ + (I − Jᵀ J̄ᵀ) τ₀`` (EQUATIONS.md §2).

    ``τ₀ = −damping ∘ q̇ − stiffness ∘ (q − posture)`` (angles wrapped to (−π, π]); ``mode`` picks
    ``none`` (τ₀ = 0), ``damping`` or ``damping+posture``. The paper gives none; with damping alone
    the self-motion drifts (a prototype saw the yaw drift by over 2 rad), so the default is
    ``damping+posture`` with a weak pull towards the initial posture of ψ, θ1, θ2.
    """

    mode: Literal["none", "damping", "damping+posture"] = "damping+posture"
    damping: Five = (60.0, 60.0, 20.0, 5.0, 5.0)
    """[N s/m, N s/m, N m s, N m s, N m s]."""
    stiffness: Five = (0.0, 0.0, 20.0, 5.0, 5.0)
    """[N/m, N/m, N m, N m, N m] per rad for the angles."""
    posture: Five | None = None
    """Reference q for the posture term; ``None`` means the initial state."""

    def __post_init__(self) -> None:
        if self.mode not in NULL_MODES:
            raise ValueError(f"NullSpace.mode = {self.mode!r}: known modes are {', '.join(NULL_MODES)}")
        object.__setattr__(self, "damping", _five("NullSpace", "damping", self.damping, non_negative=True))
        object.__setattr__(
            self, "stiffness", _five("NullSpace", "stiffness", self.stiffness, non_negative=True)
        )
        if self.posture is not None:
            object.__setattr__(self, "posture", _five("NullSpace", "posture", self.posture))


@dataclass(frozen=True)
class Actuators:
    """Optional actuator model (off in the paper preset): saturation and first-order lag."""

    limits: Five | None = None
    """Largest |τ_i| [N, N, N m, N m, N m]; ``None`` = unlimited. UWSim's thrusters: about 150 N."""
    time_constant: float = 0.0
    """First-order lag of every actuator [s]; 0 = ideal. The ODIN thrusters: 0.2 s."""

    def __post_init__(self) -> None:
        if self.limits is not None:
            limits = _five("Actuators", "limits", self.limits)
            if min(limits) <= 0:
                raise ValueError(f"Actuators.limits = {self.limits!r}: every limit must be > 0")
            object.__setattr__(self, "limits", limits)
        tc = self.time_constant
        if isinstance(tc, bool) or not isinstance(tc, int | float) or not (math.isfinite(tc) and tc >= 0):
            raise ValueError(f"Actuators.time_constant = {tc!r}: must be a finite number >= 0")


@dataclass(frozen=True)
class Scenario:
    """Everything about a run except the controller: the plant, the water, the sensors, the path."""

    params: UVMSParams = field(default_factory=UVMSParams.default)
    """The true plant. The controller's nominal model is ``params.perturbed(uncertainty)``."""
    current: tuple[float, float] = (0.1, 0.2)
    """Ocean current in the earth frame [m/s]; the paper's (0.1, 0.2)."""
    disturbance: Five = (8.0, 6.0, 0.6, 0.3, 0.2)
    """Constant external disturbance τ_ext on (x, y, ψ, θ1, θ2) [N, N, N m, N m, N m]; the paper's."""
    noise: Noise = field(default_factory=Noise)
    """Sensor noise. Default: the paper's spreads with zero mean (preset ``zero-mean``): the printed
    0.01 m mean passes straight into the true error and contradicts Table 1 (EQUATIONS.md §4)."""
    uncertainty: float = 0.2
    """Parameter uncertainty fraction of the controller's model, 0 <= f < 1; the paper's 20 %."""
    trajectory: Trajectory = field(default_factory=Trajectory)
    """Desired end-effector path."""
    initial_posture: tuple[float, float, float] = (0.0, math.pi / 4, -math.pi / 4)
    """Initial (ψ, θ1, θ2) [rad]; the vehicle is placed so that the end-effector starts on the path."""
    initial_offset: tuple[float, float] = (0.0, 0.0)
    """Initial end-effector offset from μ_d(0) [m] (a few cm show the reaching phase)."""
    initial_velocity: tuple[float, float] = (0.0, 0.0)
    """Initial velocity [m/s] of the whole system as one rigid translation (so also of the
    end-effector); zero by default: the system starts at rest."""
    duration: float = 200.0
    """Simulated time [s]; the paper's 200."""
    dt: float = 1e-3
    """RK4 integration step [s]."""
    control_period: float = 1e-3
    """Controller and observer sample period [s]; a whole multiple of ``dt``."""
    log_period: float = 0.01
    """Logging period [s] (100 Hz); a whole multiple of ``control_period``."""
    null_space: NullSpace = field(default_factory=NullSpace)
    """Secondary (null-space) command."""
    actuators: Actuators = field(default_factory=Actuators)
    """Actuator saturation and lag (off by default, as in the paper)."""
    divergence_bound: float = 1e3
    """A run stops as diverged when any |q_i| or |q̇_i| exceeds this (or is not finite)."""
    settle_tolerance: float = 0.005
    """|e_i| band [m] for the settling time."""

    def __post_init__(self) -> None:
        if not isinstance(self.params, UVMSParams):
            raise ValueError(f"Scenario.params = {self.params!r}: must be a UVMSParams")
        for name, kind in (
            ("noise", Noise),
            ("trajectory", Trajectory),
            ("null_space", NullSpace),
            ("actuators", Actuators),
        ):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f"Scenario.{name} = {getattr(self, name)!r}: must be a {kind.__name__}")
        sizes = (
            ("current", 2),
            ("initial_posture", 3),
            ("initial_offset", 2),
            ("initial_velocity", 2),
            ("disturbance", 5),
        )
        for name, size in sizes:
            value = getattr(self, name)
            try:
                values = tuple(float(v) for v in value)
            except (TypeError, ValueError):
                raise ValueError(f"Scenario.{name} = {value!r}: must be {size} numbers") from None
            if len(values) != size or not all(math.isfinite(v) for v in values):
                raise ValueError(f"Scenario.{name} = {value!r}: must be {size} finite numbers")
            object.__setattr__(self, name, values)
        u = self.uncertainty
        if isinstance(u, bool) or not isinstance(u, int | float) or not (0.0 <= u < 1.0):
            raise ValueError(f"Scenario.uncertainty = {u!r}: must be a number with 0 <= uncertainty < 1")
        for name in (
            "duration",
            "dt",
            "control_period",
            "log_period",
            "divergence_bound",
            "settle_tolerance",
        ):
            object.__setattr__(self, name, _positive("Scenario", name, getattr(self, name)))
        self.steps_per_control()
        self.controls_per_log()
        if self.duration < self.log_period:
            raise ValueError(
                f"Scenario.duration = {self.duration!r}: "
                f"must be at least one log period ({self.log_period!r} s)"
            )

    def steps_per_control(self) -> int:
        """Integration steps per control period (``control_period / dt``, a whole number)."""
        return _ratio("control_period", self.control_period, "dt", self.dt)

    def controls_per_log(self) -> int:
        """Control periods per log period (a whole number)."""
        return _ratio("log_period", self.log_period, "control_period", self.control_period)

    def control_samples(self) -> int:
        """Number of control periods in the run (the duration rounded down to a whole period)."""
        return math.floor(self.duration / self.control_period + 1e-9)

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """``(q0, q̇0)``: the posture, the end-effector at μ_d(0) + offset, the initial velocity."""
        psi, th1, th2 = self.initial_posture
        rel = end_effector(pack(self.params), np.array([0.0, 0.0, psi, th1, th2]))
        mu0 = self.trajectory.evaluate(0.0)[0, :2] + np.array(self.initial_offset)
        q0 = np.array([mu0[0] - rel[0], mu0[1] - rel[1], psi, th1, th2])
        vx, vy = self.initial_velocity
        return q0, np.array([vx, vy, 0.0, 0.0, 0.0])

    def replace(self, **changes: Any) -> Scenario:
        """A copy with ``changes`` (validated again)."""
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Plain-typed form (for the run's metadata)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, UVMSParams | Trajectory):
                out[f.name] = value.to_dict()
            elif isinstance(value, Noise | NullSpace | Actuators):
                out[f.name] = {
                    g.name: list(v) if isinstance(v := getattr(value, g.name), tuple) else v
                    for g in fields(value)
                }
            else:
                out[f.name] = list(value) if isinstance(value, tuple) else value
        return out


def _ratio(name: str, value: float, base_name: str, base: float) -> int:
    n = round(value / base)
    if n < 1 or abs(n * base - value) > 1e-9 * value:
        raise ValueError(
            f"Scenario.{name} = {value!r}: must be a whole multiple of {base_name} = {base!r} "
            f"(got {value / base:.6g}x)"
        )
    return n


def paper(noise: str = "zero-mean", uncertainty: float = 0.2, **changes: Any) -> Scenario:
    """The paper's uncertain working condition (Section 4) on the substitute model and path.

    Current (0.1, 0.2) m/s, disturbance [8 N, 6 N, 0.6 N m, 0.3 N m, 0.2 N m], Gaussian noise (the
    ``noise`` preset: ``zero-mean`` by default, ``paper`` as printed, ``off``), ``uncertainty`` (20 %),
    200 s, RK4 at 1 ms with a 1 ms control period, no actuator limits. ``changes`` set any other
    :class:`Scenario` field.
    """
    return Scenario(noise=Noise.preset(noise), uncertainty=uncertainty, **changes)
