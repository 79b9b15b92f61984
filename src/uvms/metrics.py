"""Performance measures of a run, as the paper's Table 1 defines them, and more.

Per task axis i, on the *true* error ``e = μ_d − μ`` (against the real end-effector) and on the
*measured* one (against the end-effector computed from the noisy measured q):

- ``L2 = sqrt(∫₀ᵀ e_i² dt)`` and ``RMS = sqrt((1/T) ∫₀ᵀ e_i² dt) = L2 / sqrt(T)``: in every cell of
  the paper's Table 1, L2 / RMS ≈ √200 (EQUATIONS.md §4). The kernel integrates the true error by
  the trapezoidal rule over the integration steps and the measured one over the control samples.
- ``max |e_i|``;
- integral absolute error ``IAE = ∫₀ᵀ |e_i| dt`` [m s] on the true error, by the same trapezoid;
- control energy ``∫ ‖τ‖² dt`` [N² s] of the applied generalised forces, and their peak
  ``max ‖τ‖`` [N] over the integration steps (‖·‖ over the five components, N and N m alike);
- high-frequency share: ``Σ_i ∫ hp(τ_i)² dt / Σ_i ∫ τ_i² dt`` of the commanded τ [-], with ``hp``
  the 2nd-order Butterworth high-pass at the scenario's ``hf_cutoff`` (5 Hz) run at the control
  rate: an approximation of the share of the power of τ above the cutoff, with the filter's
  roll-off as its edge (:mod:`uvms.simulation.effort` says exactly what it is);
- chattering: the total variation of the commanded τ per second, ``Σ_k |τ_k − τ_(k−1)| / T``, per
  actuator [N/s, N m/s] and summed;
- reaching time: the first control sample with ``|s_i| <= Φ_i`` (NaN if never);
- settling time: the time after which ``|e_i|`` stays within ``settle_tolerance``;
- observer error RMS: ``sqrt((1/T) ∫ (τ_dis,i − τ̂_dis,i)²)`` [N] (NaN without an observer).

The closed-loop kernel fills a record of the error accumulators, :data:`ACCUMULATORS` (owned
here, so that the metrics depend on nothing above them), and one of the effort accumulators (owned
by :mod:`uvms.simulation.effort`: fields ``energy``, ``peak2``, ``tv``, ``hf2``, ``tau2``, read
here by name); :meth:`Metrics.from_accumulators` turns both into measures.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

F8 = np.float64
ACCUMULATORS = np.dtype(
    [
        ("e2", F8, (2,)),  # ∫ e_i² dt on the true error (trapezoid over integration steps)
        ("emax", F8, (2,)),  # max |e_i|
        ("iae", F8, (2,)),  # ∫ |e_i| dt on the true error (trapezoid over integration steps)
        ("em2", F8, (2,)),  # ∫ e_meas,i² dt (control samples)
        ("emmax", F8, (2,)),  # max |e_meas,i|
        ("reach", F8, (2,)),  # first time |s_i| <= Φ_i (−1: never)
        ("settle", F8, (2,)),  # time after which |e_i| <= tol
        ("obs2", F8, (2,)),  # ∫ τ̃_dis,i² dt (control samples)
        ("t_end", F8),  # time reached [s]: the span T of the integrals
    ]
)
"""The error accumulators the kernel fills, per task axis (x, y), one record per run."""


@dataclass(frozen=True)
class Metrics:
    """The measures of one run (units: m, s, N)."""

    rms_x: float
    rms_y: float
    l2_x: float
    l2_y: float
    max_x: float
    max_y: float
    iae_x: float
    iae_y: float
    rms_meas_x: float
    rms_meas_y: float
    l2_meas_x: float
    l2_meas_y: float
    max_meas_x: float
    max_meas_y: float
    control_energy: float
    peak_tau: float
    hf_share: float
    chattering: float
    chattering_tau_x: float
    chattering_tau_y: float
    chattering_tau_psi: float
    chattering_tau_1: float
    chattering_tau_2: float
    reach_time_x: float
    reach_time_y: float
    settle_time_x: float
    settle_time_y: float
    observer_rms_x: float
    observer_rms_y: float
    duration: float

    def to_dict(self) -> dict[str, float]:
        """Plain dict (NaN stays NaN)."""
        return asdict(self)

    @classmethod
    def from_accumulators(cls, errors: np.void, effort: np.void, has_observer: bool) -> Metrics:
        """Turn the kernel's accumulators into measures.

        Parameters
        ----------
        errors
            A record of :data:`ACCUMULATORS`.
        effort
            A record of the effort accumulators (:data:`uvms.simulation.effort.ACCUMULATORS`):
            ``energy`` ∫ ‖τ‖² dt [N² s], ``peak2`` max ‖τ‖² [N²], ``tv`` Σ |Δτ_i| per actuator,
            ``hf2`` Σ_i ∫ hp(τ_i)² dt and ``tau2`` Σ_i ∫ τ_i² dt.
        has_observer
            Whether the run had an observer (else the observer error is NaN).
        """
        T = float(errors["t_end"])
        inv = 1.0 / T if T > 0 else math.nan
        tv = [float(v) * inv for v in effort["tv"]]

        def when(value: float) -> float:
            return float(value) if value >= 0 else math.nan

        e2, em2 = errors["e2"], errors["em2"]
        obs = np.sqrt(errors["obs2"] * inv) if has_observer else (math.nan, math.nan)
        tau2 = float(effort["tau2"])
        return cls(
            **_axes("rms", np.sqrt(e2 * inv)),
            **_axes("l2", np.sqrt(e2)),
            **_axes("max", errors["emax"]),
            **_axes("iae", errors["iae"]),
            **_axes("rms_meas", np.sqrt(em2 * inv)),
            **_axes("l2_meas", np.sqrt(em2)),
            **_axes("max_meas", errors["emmax"]),
            control_energy=float(effort["energy"]),
            peak_tau=math.sqrt(effort["peak2"]),
            hf_share=float(effort["hf2"]) / tau2 if tau2 > 0 else math.nan,
            chattering=sum(tv),
            chattering_tau_x=tv[0],
            chattering_tau_y=tv[1],
            chattering_tau_psi=tv[2],
            chattering_tau_1=tv[3],
            chattering_tau_2=tv[4],
            **_axes("reach_time", [when(r) for r in errors["reach"]]),
            **_axes("settle_time", errors["settle"]),
            **_axes("observer_rms", obs),
            duration=T,
        )


def _axes(name: str, values: Any) -> dict[str, float]:
    """``{name_x: values[0], name_y: values[1]}`` as floats: one measure on both task axes."""
    return {f"{name}_x": float(values[0]), f"{name}_y": float(values[1])}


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
