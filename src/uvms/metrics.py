"""Performance measures of a run, as the paper's Table 1 defines them, and the union of the rest.

One :class:`Metrics` per run, on every machine (docs/metrics.md has the table): per task axis a,
on the *true* error ``e = μ_d − μ`` (against the real end-effector) and on the *measured* one
(against the end-effector computed from the noisy measured q):

- ``L2 = sqrt(∫₀ᵀ e_a² dt)`` and ``RMS = sqrt((1/T) ∫₀ᵀ e_a² dt) = L2 / sqrt(T)``: in every cell of
  the paper's Table 1, L2 / RMS ≈ √200 (EQUATIONS.md §4). The kernel integrates the true error by
  the trapezoidal rule over the integration steps and the measured one over the control samples;
- ``rms``, the RMS of the norm of the position error, ``sqrt(Σ_a ∫ e_a² dt / T)`` over the task's
  position axes [m];
- ``max |e_a|``; the integral absolute error ``IAE = ∫₀ᵀ |e_a| dt`` [m s];
- control energy ``∫ ‖τ‖² dt`` [N² s] of the applied generalized forces, and their peak
  ``max ‖τ‖`` over the integration steps (‖·‖ over every coordinate, N and N m alike);
- high-frequency share ``Σ_i ∫ hp(τ_i)² dt / Σ_i ∫ τ_i² dt`` of the commanded τ [-]
  (:mod:`uvms.simulation.effort` says exactly what it is);
- chattering, the total variation of the commanded τ **per second**,
  ``Σ_k Σ_i |τ_i,k − τ_i,k−1| / T`` [N/s, N m/s], and per coordinate (``chattering_axes``);
- reaching time (the first control sample with ``|s_a| <= Φ_a``, NaN if never) and settling
  time (after which ``|e_a|`` stays within ``settle_tolerance``);
- the observer's error RMS ``sqrt((1/T) ∫ (τ_dis,a − τ̂_dis,a)² dt)`` [N] (NaN without one);
- where the machine has the quantity: thrust energy and saturation, roll and pitch, posture
  deviation, joint speed against ratings, a pose task's orientation error.

The closed loop (:func:`uvms.simulation.general.run_result`) reads its kernel's accumulators
into a :class:`Metrics`; the module-level helpers compute the same measures from sampled arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "AXIS_KEYS",
    "FREE_BASE_MEASURES",
    "PAPER_METRICS",
    "PER_AXIS",
    "POSE_METRICS",
    "RATING_METRICS",
    "THRUSTER_MEASURES",
    "UNION_METRICS",
    "Metrics",
    "absent_measures",
    "integral_absolute_error",
    "l2_norm",
    "peak_norm",
    "rms",
    "total_variation_rate",
    "union_keys",
]

Array = npt.NDArray[np.float64]

POSE_METRICS = ("rms_orientation_deg", "max_orientation_deg")
"""The metrics only a pose task (m = 6) has."""
RATING_METRICS = ("max_joint_speed_ratio", "overspeed_share", "fastest_joint")
"""The metrics only a model with a joint's rated speed (``Joint.velocity``) has."""
AXIS_KEYS = ("x", "y", "z", "rx", "ry", "rz")
"""The suffix of a per-axis metric's key on each task row (``iae_x``; ``rx``-``rz``: a pose task's
orientation rows), as Table 1 names its two axes (``rms_x``, ``l2_y``)."""
PER_AXIS = {
    "rms_axes": "rms",
    "l2_axes": "l2",
    "max_axes": "max",
    "iae_axes": "iae",
    "rms_meas_axes": "rms_meas",
    "l2_meas_axes": "l2_meas",
    "max_meas_axes": "max_meas",
    "reach_time_axes": "reach_time",
    "settle_time_axes": "settle_time",
    "observer_rms_axes": "observer_rms",
}
"""The per-axis metrics that :meth:`Metrics.to_dict` gives one key per task axis (``rms_x``,
``iae_y``, ...): field → the key's name before the axis."""
_FIELD_OF = {name: field for field, name in PER_AXIS.items()}
"""The tuple field of each per-axis key's name (``rms`` → ``rms_axes``)."""
UNION_METRICS = ("control_energy", "peak_tau", "hf_share")
"""The scalar effort metrics every run has, on every machine."""


def union_keys(m: int) -> tuple[str, ...]:
    """The per-axis and effort keys of :meth:`Metrics.to_dict` on an ``m``-axis task.

    :data:`UNION_METRICS` and one key per axis of each of :data:`PER_AXIS` (``iae_x``, ...).
    """
    return (*UNION_METRICS, *(f"{name}_{a}" for name in PER_AXIS.values() for a in AXIS_KEYS[:m]))


PAPER_METRICS = ("rms", *union_keys(2), "chattering")
"""Table 1's measures on the paper's planar scenario: the RMS of the norm, the per-axis ones on x and
y, and the effort. A paper run's rows hold them and every other measure its machine has."""

THRUSTER_MEASURES = ("thrust_energy", "saturation_share", "saturated")
"""The measures of a machine with thrusters (a run without them measures 0: no measure of its)."""
FREE_BASE_MEASURES = ("max_roll_pitch_deg",)
"""The measures of a free base (a planar or fixed one does not roll or pitch)."""


def absent_measures(scenario: Any) -> tuple[str, ...]:
    """The measures ``scenario``'s machine has not (a general scenario: its runs measure 0 there).

    :data:`THRUSTER_MEASURES` without thrusters, :data:`FREE_BASE_MEASURES` off a free base: no
    run's measures (:meth:`uvms.simulation.result.Result.measures`), row or column holds them.
    """
    lacks = () if scenario.actuation == "thrusters" else THRUSTER_MEASURES
    return lacks + (() if scenario.base == "free" else FREE_BASE_MEASURES)


@dataclass(frozen=True)
class Metrics:
    """What a run measured (the true state at every RK4 step; the measured one at every sample).

    One type for every machine: the paper's planar system and every machine of the general core.
    A per-axis metric is one tuple over the task's m axes (``rms_axes``), named per axis in
    :meth:`to_dict` and as attributes (``rms_x``, ``iae_y`` ...: Table 1's names).
    """

    rms: float
    """RMS of the norm of the task's position error, ``sqrt(∫ ‖e_p‖² dt / T)`` [m]."""
    rms_axes: tuple[float, ...]
    """RMS of each task axis' error [m; rad on a pose task's orientation rows, of ``e_o``]."""
    e_max: float
    """Largest ‖e_p‖ of the position error [m]."""
    thrust_energy: float
    """``∫ Σ T_i² dt`` [N² s] over the thrusters."""
    saturation_share: float
    """Share of the time with any thruster at its limit (direct actuation: any base force at its limit)."""
    effort_saturation_share: float
    """Share of the time with any joint torque at its limit."""
    chattering: float
    """Total variation of the commanded τ per second, ``Σ_k Σ_i |τ_i,k − τ_i,k−1| / T`` [N/s, N m/s]
    (over the control samples; T the time reached, ``t_end``)."""
    tau_rms: float
    """RMS of ‖τ_cmd‖ [N, N m]."""
    max_roll_pitch_deg: float
    """Largest |roll| or |pitch| of the vehicle [deg] (0 off a free base: a planar or fixed one has none)."""
    force_gap: float
    """Largest ‖τ_achieved − τ_cmd‖ at a control sample (lag and saturation) [N, N m]."""
    max_posture_deviation_deg: float
    """Largest ``|q_j − posture_j|`` over the joints, at every RK4 step and the final state [deg],
    unwrapped (a joint that winds 20 turns shows 7200°); it does not depend on the log's period."""
    completed: bool
    saturated: bool
    """Whether ``saturation_share`` exceeds the scenario's ``thrusters.saturation_warning``."""
    l2_axes: tuple[float, ...]
    """``sqrt(∫ e_a² dt)`` per task axis, true error [m √s; rad √s] (``l2_x``)."""
    max_axes: tuple[float, ...]
    """``max |e_a|`` per task axis over the RK4 steps and the final state [m; rad] (``max_x``)."""
    iae_axes: tuple[float, ...]
    """``∫ |e_a| dt`` per task axis, true error, by the trapezoid over the RK4 steps [m s; rad s]
    (``iae_x``)."""
    rms_meas_axes: tuple[float, ...]
    """RMS of the measured error (what the controller saw) per axis, over the control samples
    (``rms_meas_x``)."""
    l2_meas_axes: tuple[float, ...]
    """``sqrt(∫ e_m,a² dt)`` of the measured error (``l2_meas_x``)."""
    max_meas_axes: tuple[float, ...]
    """``max |e_m,a|`` of the measured error (``max_meas_x``)."""
    reach_time_axes: tuple[float, ...]
    """The first control sample with ``|s_a| <= Φ_a`` [s], NaN if never (``reach_time_x``)."""
    settle_time_axes: tuple[float, ...]
    """The time after which ``|e_a|`` stays within the scenario's ``settle_tolerance`` [s]
    (``settle_time_x``)."""
    observer_rms_axes: tuple[float, ...]
    """``sqrt((1/T) ∫ τ̃_a² dt)``, ``τ̃ = τ_dis − τ̂_dis`` the observer's error [N; N m], NaN
    without an observer (``observer_rms_x``)."""
    control_energy: float
    """``∫ ‖τ_applied‖² dt`` over the RK4 steps [N² s], τ_applied the generalized force the plant
    got (``B T`` of the lagged thrusts and the clipped joint torques; N and N m alike)."""
    peak_tau: float
    """``max ‖τ_applied‖`` over the RK4 steps [N, N m]."""
    hf_share: float
    """High-frequency share of the commanded τ, ``Σ_i ∫ hp(τ_i)² dt / Σ_i ∫ τ_i² dt`` [-]
    (:mod:`uvms.simulation.effort`, at the scenario's ``hf_cutoff``); NaN if not measured."""
    chattering_axes: tuple[float, ...]
    """:attr:`chattering` per coordinate of the velocity ν (its i-th term, ``Σ_k |τ_i,k − τ_i,k−1| / T``)
    [N/s on a force, N m/s on a moment]; they sum to :attr:`chattering` up to rounding."""
    rms_orientation_deg: float | None = None
    """Pose task (m = 6): RMS of the angle θ between the end-effector's and the desired orientation,
    ``sqrt(∫ θ² dt / T)`` [deg] (:func:`~uvms.simulation.orientation.rotation_angle`); else None."""
    max_orientation_deg: float | None = None
    """Pose task: the largest θ [deg]; else None."""
    max_joint_speed_ratio: float | None = None
    """Largest ``|q̇_j| / q̇_rated,j`` over the joints with a rated speed (``Joint.velocity``), at
    every RK4 step [-]: above 1, the arm moved faster than its actuators can (the plant does not
    limit the speed); None when no joint is rated."""
    overspeed_share: float | None = None
    """Share of the time with any rated joint above its rated speed; None when no joint is rated."""
    fastest_joint: str | None = None
    """The body whose joint has :attr:`max_joint_speed_ratio`; None when no joint is rated."""

    def __getattr__(self, name: str) -> float:
        """A per-axis measure by its key (``rms_x``, ``iae_y``, ``l2_z``: :meth:`to_dict`'s, Table 1's names).

        Only called for a name that is no field: ``metrics.rms_x`` is ``metrics.rms_axes[0]``.
        """
        stem, _, axis = name.rpartition("_")
        field = _FIELD_OF.get(stem)
        values = self.__dict__.get(field or "", ())
        if name.startswith("_") or axis not in AXIS_KEYS or AXIS_KEYS.index(axis) >= len(values):
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        return float(values[AXIS_KEYS.index(axis)])

    @property
    def overspeed(self) -> bool:
        """Whether a joint exceeded its rated speed at any RK4 step."""
        return self.overspeed_share is not None and self.overspeed_share > 0.0

    def to_dict(self) -> dict[str, Any]:
        """Plain-typed form; the pose task's and the ratings' fields only where they apply.

        So a position task's form, and a model's without rated joints, are unchanged. The metrics
        of :data:`PER_AXIS` take one key per task axis, by the metric's name and the axis
        (``rms_x``, ``iae_y``, ``iae_z``; ``_rx``-``_rz`` on a pose task's orientation rows);
        ``chattering_axes`` is a list, one number per coordinate of ν.
        """
        out: dict[str, Any] = {}
        for k, v in self.__dict__.items():
            if k in PER_AXIS:
                out.update({f"{PER_AXIS[k]}_{a}": x for a, x in zip(AXIS_KEYS, v, strict=False)})
            elif not (v is None and k in POSE_METRICS + RATING_METRICS):
                out[k] = list(v) if isinstance(v, tuple) else v
        return out


def l2_norm(e: Any, dt: float) -> float:
    """``sqrt(∫ e² dt)`` of samples ``e`` spaced ``dt`` apart (trapezoidal rule)."""
    arr = np.asarray(e, dtype=np.float64)
    return math.sqrt(float(np.trapezoid(arr * arr, dx=dt)))


def rms(e: Any, dt: float) -> float:
    """``sqrt((1/T) ∫ e² dt)`` over the span ``T = (n − 1) dt`` of the samples (trapezoidal rule)."""
    arr = np.asarray(e, dtype=np.float64)
    span = (arr.size - 1) * dt
    return l2_norm(arr, dt) / math.sqrt(span)


def total_variation_rate(u: Any, duration: float) -> float:
    """``Σ |u_k − u_(k−1)| / duration``: chattering of a sampled signal."""
    return float(np.abs(np.diff(np.asarray(u, dtype=np.float64))).sum() / duration)


def integral_absolute_error(e: Any, dt: float) -> float:
    """``∫ |e| dt`` of samples ``e`` spaced ``dt`` apart (trapezoidal rule): the IAE."""
    return float(np.trapezoid(np.abs(np.asarray(e, dtype=np.float64)), dx=dt))


def peak_norm(u: Any) -> float:
    """``max_k ‖u_k‖`` over the rows ``u_k`` of samples × components: the peak of ``‖τ‖``."""
    arr = np.asarray(u, dtype=np.float64)
    return float(np.sqrt((arr * arr).sum(axis=1)).max())
