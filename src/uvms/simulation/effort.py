"""The effort accumulators of a run, and the high-pass of the high-frequency share of τ.

The kernel accumulates per run (its ``OUT`` record, :data:`uvms.simulation.kernel.OUT`) the
control energy ``∫ ‖τ‖² dt`` and the peak ``max ‖τ‖²`` of the applied τ (integration steps), the
total variation ``Σ |Δτ_i|`` of the commanded τ per component, and the two sums of the
high-frequency share below (control samples); :func:`uvms.simulation.general.run_result` turns
them into the run's :class:`uvms.metrics.Metrics`. The share comes from a
2nd-order Butterworth high-pass run inside the compiled loop.

Sweeps store no traces, so the share of the power of τ above a cutoff ``f_c`` (the scenario's
``hf_cutoff``, default 5 Hz) cannot come from a spectrum of the whole signal. The kernel runs
instead, at the control rate ``1/T_c`` on each commanded component ``τ_i,k``, the digital
Butterworth high-pass of order 2 that the bilinear transform gives, prewarped so that its -3 dB
point is exactly at ``f_c``:

``K = tan(π f_c T_c)``, ``D = 1 + √2 K + K²``,
``b0 = 1/D, b1 = −2/D, b2 = 1/D``, ``a1 = 2 (K² − 1)/D``, ``a2 = (1 − √2 K + K²)/D``,
``y_k = b0 x_k + b1 x_(k−1) + b2 x_(k−2) − a1 y_(k−1) − a2 y_(k−2)``

(transposed direct form II: two state values per component). Its power gain is
``|H(f)|² = 1 / (1 + (tan(π f_c T_c) / tan(π f T_c))⁴)``: 1/2 at ``f_c``, ``≈ (f/f_c)⁴`` well below
(−24 dB at ``f_c/2``), ``≈ 1`` well above, 0 at DC. The measure is

``hf_share = Σ_i Σ_k y_i,k² / Σ_i Σ_k τ_i,k²``

(both sums times ``T_c``: ``Σ_i ∫ hp(τ_i)² dt / Σ_i ∫ τ_i² dt``), an approximation of the spectral
share ``Σ_{f > f_c} |τ̂(f)|² / Σ_f |τ̂(f)|²`` whose edge is this filter's roll-off instead of a brick
wall: a tone at the cutoff counts one half, one at ``f_c/2`` about 6 %, one at ``2 f_c`` about 94 %.
Each filter starts in the steady state of the first command (as if τ had been held at ``τ(0)``
before the run), so the run's start is not counted as a step. A NaN cutoff (the default 5 Hz at a
control period too coarse for it, :meth:`uvms.scenario.Scenario.high_frequency_cutoff`) makes the
share NaN: not measured.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from uvms._jit import jit, jit_inline
from uvms.scenario import HF_CUTOFF

__all__ = [
    "HF_CUTOFF",
    "hf_share",
    "highpass_coefficients",
    "highpass_start",
    "highpass_step",
    "power_gain",
]


@jit_inline
def highpass_coefficients(cutoff: float, period: float) -> tuple[float, float, float, float, float]:
    """``(b0, b1, b2, a1, a2)`` of the prewarped 2nd-order Butterworth high-pass.

    Parameters
    ----------
    cutoff
        The -3 dB frequency ``f_c`` [Hz], ``0 < f_c < 1/(2 period)``.
    period
        The sample period ``T_c`` [s].
    """
    k = math.tan(math.pi * cutoff * period)
    r = math.sqrt(2.0) * k
    d = 1.0 + r + k * k
    b0 = 1.0 / d
    return b0, -2.0 * b0, b0, 2.0 * (k * k - 1.0) / d, (1.0 - r + k * k) / d


@jit_inline
def highpass_start(c: tuple[float, float, float, float, float], x: float) -> tuple[float, float]:
    """The state ``(z1, z2)`` in which a constant input ``x`` gives the output 0."""
    return -c[0] * x, c[2] * x


@jit_inline
def highpass_step(
    c: tuple[float, float, float, float, float], x: float, z1: float, z2: float
) -> tuple[float, float, float]:
    """One sample of the high-pass (transposed direct form II): ``(y, z1, z2)`` after input ``x``."""
    y = c[0] * x + z1
    return y, c[1] * x - c[3] * y + z2, c[2] * x - c[4] * y


@jit
def hf_share(u: npt.NDArray[np.float64], period: float, cutoff: float) -> float:
    """The high-frequency share of sampled signals, as the kernel computes it for τ.

    ``u`` is samples × components, spaced ``period`` [s]; the result is
    ``Σ_i Σ_k hp(u_i)_k² / Σ_i Σ_k u_i,k²`` with the high-pass of this module at ``cutoff`` [Hz]
    (NaN for a signal that is zero throughout).
    """
    c = highpass_coefficients(cutoff, period)
    high = 0.0
    total = 0.0
    for i in range(u.shape[1]):
        z1, z2 = highpass_start(c, u[0, i])
        for k in range(u.shape[0]):
            x = u[k, i]
            y, z1, z2 = highpass_step(c, x, z1, z2)
            high += y * y
            total += x * x
    return high / total if total > 0.0 else np.nan


def power_gain(frequency: float, cutoff: float, period: float) -> float:
    """``|H(f)|²`` of the high-pass at ``frequency`` [Hz]: ``1 / (1 + (tan(π f_c T) / tan(π f T))⁴)``."""
    if frequency == 0.0:
        return 0.0
    ratio = math.tan(math.pi * cutoff * period) / math.tan(math.pi * frequency * period)
    return 1.0 / (1.0 + ratio**4)
