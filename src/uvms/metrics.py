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

The closed-loop kernel fills the *accumulators* below (the first :data:`SIZE` slots of its output
row; :mod:`uvms.simulation.layout` places the simulation's own slots after them) and
:meth:`Metrics.from_accumulators` turns them into measures. The metrics own this layout, so that
they depend on nothing above them.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

# --- accumulators (offsets into the kernel's output row) -----------------------------------------
E2 = 0  # 2: ∫ e_i² dt on the true error (trapezoid over integration steps)
EMAX = 2  # 2: max |e_i|
EM2 = 4  # 2: ∫ e_meas,i² dt (control samples)
EMMAX = 6  # 2: max |e_meas,i|
ENERGY = 8  # ∫ ‖τ‖² dt of the applied τ
TV = 9  # 5: Σ |Δτ_i| of the commanded τ
REACH = 14  # 2: first time |s_i| <= Φ_i (−1: never)
SETTLE = 16  # 2: time after which |e_i| <= tol
OBS2 = 18  # 2: ∫ τ̃_dis,i² dt (control samples)
IAE = 20  # 2: ∫ |e_i| dt on the true error (trapezoid over integration steps)
PEAK2 = 22  # max ‖τ‖² of the applied τ (integration steps)
HF2 = 23  # Σ_i ∫ hp(τ_i)² dt of the commanded τ (control samples; uvms.simulation.effort)
TAU2 = 24  # Σ_i ∫ τ_i² dt of the commanded τ (control samples)
T_END = 25  # time reached [s]: the span T of the integrals
SIZE = 26
"""Number of accumulator slots the metrics own."""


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
    def from_accumulators(cls, out: Array, has_observer: bool) -> Metrics:
        """Turn the kernel's accumulators (the offsets above, in ``out``) into measures."""
        T = float(out[T_END])
        inv = 1.0 / T if T > 0 else math.nan
        tv = [float(v) * inv for v in out[TV : TV + 5]]

        def when(value: float) -> float:
            return float(value) if value >= 0 else math.nan

        obs = [math.sqrt(out[OBS2 + i] * inv) if has_observer else math.nan for i in range(2)]
        return cls(
            rms_x=math.sqrt(out[E2] * inv),
            rms_y=math.sqrt(out[E2 + 1] * inv),
            l2_x=math.sqrt(out[E2]),
            l2_y=math.sqrt(out[E2 + 1]),
            max_x=float(out[EMAX]),
            max_y=float(out[EMAX + 1]),
            iae_x=float(out[IAE]),
            iae_y=float(out[IAE + 1]),
            rms_meas_x=math.sqrt(out[EM2] * inv),
            rms_meas_y=math.sqrt(out[EM2 + 1] * inv),
            l2_meas_x=math.sqrt(out[EM2]),
            l2_meas_y=math.sqrt(out[EM2 + 1]),
            max_meas_x=float(out[EMMAX]),
            max_meas_y=float(out[EMMAX + 1]),
            control_energy=float(out[ENERGY]),
            peak_tau=math.sqrt(out[PEAK2]),
            hf_share=float(out[HF2] / out[TAU2]) if out[TAU2] > 0 else math.nan,
            chattering=sum(tv),
            chattering_tau_x=tv[0],
            chattering_tau_y=tv[1],
            chattering_tau_psi=tv[2],
            chattering_tau_1=tv[3],
            chattering_tau_2=tv[4],
            reach_time_x=when(out[REACH]),
            reach_time_y=when(out[REACH + 1]),
            settle_time_x=float(out[SETTLE]),
            settle_time_y=float(out[SETTLE + 1]),
            observer_rms_x=obs[0],
            observer_rms_y=obs[1],
            duration=T,
        )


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
