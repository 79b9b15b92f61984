"""The simulated working condition: current, disturbance, sensor noise, model uncertainty, path.

:func:`paper` is the paper's "uncertain working condition" (Section 4, EQUATIONS.md §4) with the
substitute model and path; every number a user might change is a field of :class:`Scenario`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np

from uvms.fields import (
    FINITE,
    NON_NEGATIVE,
    POSITIVE,
    Doc,
    Invalid,
    Number,
    OneOf,
    Optional,
    Problem,
    Vector,
    check,
    refuse,
    show,
)
from uvms.fields import from_dict as _from_dict
from uvms.fields import to_dict as _to_dict
from uvms.model.kinematics import end_effector
from uvms.model.plant import pack
from uvms.params import UNCERTAINTY_MODELS, UVMSParams
from uvms.scenario.trajectories import KINDS, Trajectory

if TYPE_CHECKING:
    from uvms.models import ModelSpec

HF_CUTOFF = 5.0
"""The default cutoff of the high-frequency share of τ [Hz] (``Scenario.hf_cutoff``)."""


def high_frequency_cutoff(hf_cutoff: float | None, control_period: float) -> float:
    """The cutoff of ``hf_share`` [Hz]: ``hf_cutoff``, else 5 Hz; NaN (not measured) if that is too high.

    The default 5 Hz is at or above the Nyquist frequency ``1/(2 control_period)`` at a control
    period of 0.1 s or more. One rule for every scenario (:class:`Scenario`, :class:`GeneralScenario`).
    """
    if hf_cutoff is not None:
        return hf_cutoff
    return HF_CUTOFF if 0.5 / control_period > HF_CUTOFF else math.nan


HfCutoff = Annotated[
    float | None,
    Optional(POSITIVE),
    Doc(
        "Cutoff of the metric hf_share, the share of the power of tau above it (a 2nd-order "
        "Butterworth high-pass at the control rate, docs/metrics.md); below the Nyquist frequency "
        "1/(2 control_period)",
        "Hz",
        f"leave it out for {HF_CUTOFF:g} Hz (not measured, NaN, at a control period of "
        f"{0.5 / HF_CUTOFF:g} s or more)",
        example=HF_CUTOFF,
    ),
]
"""The field ``hf_cutoff`` of every scenario (:class:`Scenario`, :class:`GeneralScenario`)."""

__all__ = [
    "HF_CUTOFF",
    "KINDS",
    "NOISE_PRESETS",
    "NULL_MODES",
    "Actuators",
    "GeneralScenario",
    "Noise",
    "NullSpace",
    "Payload",
    "Scenario",
    "SensorNoise",
    "SpatialScenario",
    "ThrusterLoss",
    "ThrusterSettings",
    "Trajectory",
    "high_frequency_cutoff",
    "paper",
    "planar_paper",
    "spatial",
]

Five = tuple[float, float, float, float, float]
NOISE_PRESETS = ("paper", "zero-mean", "off")
NULL_MODES = ("none", "damping", "damping+posture")
"""The null-space modes, in the order of their kernel index."""

FiveFinite = Annotated[Five, Vector(5, FINITE)]
FiveNonNegative = Annotated[Five, Vector(5, NON_NEGATIVE)]
Pair = Annotated[tuple[float, float], Vector(2, FINITE)]
Seconds = Annotated[float, POSITIVE]
Q_UNITS = "m, m, rad, rad, rad"
"""Units of q = (x, y, ψ, θ1, θ2)."""


@dataclass(frozen=True)
class Noise:
    """Gaussian sensor noise on the measured ``q`` (and optionally ``q̇``), drawn per control sample.

    The measured end-effector position is computed from the measured ``q``. Units: m for x, y and
    rad for the angles (m/s, rad/s for velocities).
    """

    mean: Annotated[
        FiveFinite,
        Doc(
            "Mean of the position noise per coordinate (x, y, psi, theta1, theta2)",
            Q_UNITS,
            "the paper prints 0.01 m on x and y (noise preset `paper`)",
        ),
    ] = (0.0, 0.0, 0.0, 0.0, 0.0)
    std: Annotated[
        FiveNonNegative,
        Doc(
            "Standard deviation per coordinate",
            Q_UNITS,
            "the paper's 0.01 m on position and 0.2° on the vehicle's orientation (the joint encoders "
            "are taken as exact)",
        ),
    ] = (0.01, 0.01, math.radians(0.2), 0.0, 0.0)
    velocity_std: Annotated[
        FiveNonNegative,
        Doc(
            "Standard deviation of the velocity noise per coordinate",
            "m/s, m/s, rad/s, rad/s, rad/s",
            "the paper has none",
        ),
    ] = (0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        check(self)

    @classmethod
    def preset(cls, name: str) -> Noise:
        """``paper`` (as printed: mean 0.01 m on x and y), ``zero-mean`` (same spreads), ``off``."""
        if name == "paper":
            return cls(mean=(0.01, 0.01, 0.0, 0.0, 0.0))
        if name == "zero-mean":
            return cls()
        if name == "off":
            return cls(std=(0.0, 0.0, 0.0, 0.0, 0.0))
        raise ValueError(f"noise = {name!r}: must be one of {', '.join(NOISE_PRESETS)} (a noise preset)")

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

    mode: Annotated[
        str,
        OneOf(NULL_MODES),
        Doc("none (tau_0 = 0), damping, or damping+posture"),
    ] = "damping+posture"
    damping: Annotated[
        FiveNonNegative, Doc("Damping of the null-space command", "N s/m, N s/m, N m s, N m s, N m s")
    ] = (60.0, 60.0, 20.0, 5.0, 5.0)
    stiffness: Annotated[
        FiveNonNegative,
        Doc("Stiffness of the posture term, per rad for the angles", "N/m, N/m, N m, N m, N m"),
    ] = (0.0, 0.0, 20.0, 5.0, 5.0)
    posture: Annotated[
        Five | None,
        Optional(Vector(5, FINITE)),
        Doc(
            "Reference q (x, y, psi, theta1, theta2) of the posture term",
            Q_UNITS,
            "leave it out for the initial state",
            example=(0.0, 0.0, 0.0, math.pi / 4, -math.pi / 4),
        ),
    ] = None

    def __post_init__(self) -> None:
        check(self)


@dataclass(frozen=True)
class Actuators:
    """Optional actuator model (off in the paper preset): saturation and first-order lag."""

    limits: Annotated[
        Five | None,
        Optional(Vector(5, POSITIVE)),
        Doc(
            "Largest |tau_i|",
            "N, N, N m, N m, N m",
            "leave it out for unlimited (the paper). UWSim's thrusters: about 150 N",
            example=(150.0, 150.0, 150.0, 150.0, 150.0),
        ),
    ] = None
    time_constant: Annotated[
        float,
        NON_NEGATIVE,
        Doc("First-order lag of every actuator", "s", "0 = ideal. The ODIN thrusters: 0.2 s"),
    ] = 0.0

    def __post_init__(self) -> None:
        check(self)


@dataclass(frozen=True)
class Scenario:
    """Everything about a run except the controller: the plant, the water, the sensors, the path.

    The defaults are the paper's uncertain working condition, Section 4 (:func:`paper`).
    """

    params: Annotated[
        UVMSParams,
        Doc(
            "The true plant (uvms.params.UVMSParams); defaults: the substitute parameter set that "
            "docs/model.md describes. The controller's model is these, perturbed by scenario.uncertainty"
        ),
    ] = field(default_factory=UVMSParams.default)
    current: Annotated[Pair, Doc("Ocean current in the earth frame", "m/s", "the paper's (0.1, 0.2)")] = (
        0.1,
        0.2,
    )
    disturbance: Annotated[
        FiveFinite,
        Doc("Constant external disturbance τ_ext on (x, y, ψ, θ1, θ2)", "N, N, N m, N m, N m", "the paper's"),
    ] = (8.0, 6.0, 0.6, 0.3, 0.2)
    noise: Annotated[
        Noise,
        Doc(
            "Sensor noise. Default: the paper's spreads with zero mean (preset zero-mean): the printed "
            "0.01 m mean passes straight into the true error and contradicts Table 1 (docs/comparison.md)"
        ),
    ] = field(default_factory=Noise)
    uncertainty: Annotated[
        float,
        Number(ge=0, lt=1),
        Doc("Parameter uncertainty fraction of the controller's model, 0 <= f < 1", "-", "the paper's 20 %"),
    ] = 0.2
    uncertainty_model: Annotated[
        str | None,
        Optional(OneOf(UNCERTAINTY_MODELS)),
        Doc(
            "How the controller's model is drawn: uniform (each parameter independently within ±f), "
            "under (all at 1 − f), over (all at 1 + f) or normal (relative std f)",
            "",
            "leave it out for uniform, the paper preset's reading",
            example="under",
        ),
    ] = None
    uncertainty_weights: Annotated[
        tuple[float, float, float, float] | None,
        Optional(Vector(4, NON_NEGATIVE)),
        Doc(
            "Per-group weights of the uncertainty fraction, in the order vehicle_inertia, added_mass, "
            "damping, links (uvms.params.UncertaintyWeights): a group's fraction is uncertainty × weight",
            "",
            "leave it out for 1 on every group",
            example=(1.0, 1.0, 0.5, 1.0),
        ),
    ] = None
    trajectory: Annotated[Trajectory, Doc("Desired end-effector path")] = field(default_factory=Trajectory)
    initial_posture: Annotated[
        tuple[float, float, float],
        Vector(3, FINITE),
        Doc(
            "Initial (ψ, θ1, θ2)",
            "rad",
            "the vehicle is placed so that the end-effector starts on the path",
        ),
    ] = (0.0, math.pi / 4, -math.pi / 4)
    initial_offset: Annotated[
        Pair, Doc("Initial end-effector offset from μ_d(0)", "m", "a few cm show the reaching phase")
    ] = (0.0, 0.0)
    initial_velocity: Annotated[
        Pair,
        Doc(
            "Initial velocity of the whole system as one rigid translation (so also of the end-effector)",
            "m/s",
            "zero by default: the system starts at rest",
        ),
    ] = (0.0, 0.0)
    duration: Annotated[Seconds, Doc("Simulated time", "s", "the paper's 200")] = 200.0
    dt: Annotated[Seconds, Doc("RK4 integration step", "s")] = 1e-3
    control_period: Annotated[
        Seconds, Doc("Controller and observer sample period", "s", "a whole multiple of dt")
    ] = 1e-3
    log_period: Annotated[
        Seconds, Doc("Logging period", "s", "100 Hz; a whole multiple of control_period")
    ] = 0.01
    null_space: Annotated[NullSpace, Doc("Secondary (null-space) command")] = field(default_factory=NullSpace)
    actuators: Annotated[Actuators, Doc("Actuator saturation and lag (off by default, as in the paper)")] = (
        field(default_factory=Actuators)
    )
    divergence_bound: Annotated[
        float,
        POSITIVE,
        Doc(
            "A run stops as diverged when any |q_i| or |q̇_i| exceeds this (or is not finite)",
            "m, rad, m/s, rad/s",
        ),
    ] = 1e3
    settle_tolerance: Annotated[float, POSITIVE, Doc("|e_i| band for the settling time", "m")] = 0.005
    hf_cutoff: HfCutoff = None

    def __post_init__(self) -> None:
        check(self)
        self.steps_per_control()
        self.controls_per_log()
        nyquist = 0.5 / self.control_period
        if self.hf_cutoff is not None and self.hf_cutoff >= nyquist:
            raise refuse(
                self,
                Problem(
                    ("hf_cutoff",),
                    show(self.hf_cutoff),
                    f"must be below the Nyquist frequency of the control rate, 1/(2 control_period) = "
                    f"{nyquist:g} Hz",
                ),
            )
        if self.duration < self.log_period:
            raise refuse(
                self,
                Problem(
                    ("duration",),
                    show(self.duration),
                    f"must be at least one log period ({self.log_period!r} s)",
                ),
            )

    def high_frequency_cutoff(self) -> float:
        """The cutoff of ``hf_share`` [Hz]: ``hf_cutoff``, else 5 Hz; NaN (not measured) if that is too high.

        The default 5 Hz is at or above the Nyquist frequency at a control period of 0.1 s or more.
        """
        return high_frequency_cutoff(self.hf_cutoff, self.control_period)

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

    def spec(self) -> ModelSpec:
        """The true plant's :class:`~uvms.models.ModelSpec`: ``from_planar_params(params)``.

        The general description of :attr:`params` (``paper-planar`` for the default ones), as
        :meth:`GeneralScenario.spec` is its machine's: the machine's facts (its base, its nv) read
        the same way from either scenario.
        """
        from uvms.models import from_planar_params

        return from_planar_params(self.params)

    def noise_preset(self, name: str) -> Noise:
        """The noise ``--noise name`` gives: :meth:`Noise.preset` (:meth:`GeneralScenario.noise_preset`)."""
        return Noise.preset(name)

    def to_general(self) -> GeneralScenario:
        """The general scenario on ``paper-planar`` of this one (:func:`.from_planar.general_scenario_of`).

        The general kernel runs it bit for bit as the planar kernel runs this one; what has no
        counterpart there is refused with one line.
        """
        from uvms.scenario.from_planar import general_scenario_of

        return general_scenario_of(self)

    to_spatial = to_general  # the old name of to_general, kept for users' scripts: the same method

    def to_dict(self) -> dict[str, Any]:
        """Plain-typed form (for the run's metadata)."""
        return _to_dict(self)

    @classmethod
    def from_dict(cls, d: Any) -> Scenario:
        """Inverse of :meth:`to_dict`; missing fields take their defaults, unknown ones are refused."""
        return _from_dict(cls, d, "scenario")  # type: ignore[no-any-return]


def _ratio(name: str, value: float, base_name: str, base: float) -> int:
    n = round(value / base)
    if n < 1 or abs(n * base - value) > 1e-9 * value:
        rule = f"must be a whole multiple of {base_name} = {base!r} (got {value / base:.6g}x)"
        raise Invalid([Problem((name,), show(value), rule)], "Scenario")
    return n


def planar_paper(noise: str = "zero-mean", uncertainty: float = 0.2, **changes: Any) -> Scenario:
    """The paper's uncertain working condition in its planar form (a planar scenario file's).

    Current (0.1, 0.2) m/s, disturbance [8 N, 6 N, 0.6 N m, 0.3 N m, 0.2 N m], Gaussian noise (the
    ``noise`` preset: ``zero-mean`` by default, ``paper`` as printed, ``off``), ``uncertainty`` (20 %),
    200 s, RK4 at 1 ms with a 1 ms control period, no actuator limits. ``changes`` set any other
    :class:`Scenario` field.
    """
    return Scenario(noise=Noise.preset(noise), uncertainty=uncertainty, **changes)


def paper(noise: str = "zero-mean", uncertainty: float = 0.2, **changes: Any) -> GeneralScenario:
    """The paper's uncertain working condition (Section 4): :func:`planar_paper` in its general form.

    ``changes`` set any planar :class:`Scenario` field (``trajectory``, ``current``, ``params``)
    before the conversion (:meth:`Scenario.to_general`), and any other general scenario field after.
    """
    names = {f.name for f in dataclasses.fields(Scenario)}
    planar = {k: v for k, v in changes.items() if k in names}
    general = {k: v for k, v in changes.items() if k not in names}
    out = planar_paper(noise, uncertainty, **planar).to_general()
    return out.replace(**general) if general else out


from uvms.scenario.events import Payload, ThrusterLoss  # noqa: E402 - the general scenario's events
from uvms.scenario.general import (  # noqa: E402 - the spatial counterpart, after the planar names
    GeneralScenario,
    SensorNoise,
    SpatialScenario,
    ThrusterSettings,
    spatial,
)
