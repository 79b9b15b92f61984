"""Computed-torque control (CTC) in task space: the model-based PD baseline of every UVMS paper.

    F_μ = Λ̂ [ μ̈_d + k_d ė + k_p e ] + N̂_μ

The feedback linearisation of the task (Khatib 1987; Siciliano et al., *Robotics*, §9.3 and
§8.5.2) with a PD law on each axis and no switching term. It is the baseline a robust controller
has to beat: with an exact model it gives ``ë + k_d ė + k_p e = 0``, and every model error or
disturbance acts on the error directly (``ë + k_d ė + k_p e = −Λ̂⁻¹ τ_dis``).

In the law's common shape (:mod:`uvms.controllers.base`) it is ``K = 0`` (no switching),
``s = ė + (k_p/k_d) e`` and ``a = k_d s``. The sliding variable only serves the reaching-time
metric (the first time ``|s| <= Φ``) and the observer's coupling term (eq. 20, ``∂s/∂ė = 1``).

Default gains: ``k_p = 1 s⁻²``, ``k_d = 2 s⁻¹``, a critically damped error at 1 rad/s, the
bandwidth of CSMC's default surface (λ = 1 s⁻¹).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.controllers.base import GAIN_SLOTS, GainRow, PerAxisGain, check_gains
from uvms.fields import Doc

KEY = "ctc"


@dataclass(frozen=True)
class CTCGains:
    """Gains of :mod:`uvms.controllers.ctc`, per task axis (x, y); a number means both axes."""

    kp: Annotated[PerAxisGain, Doc("Proportional gain k_p on the task error", "1/s²")] = (1.0, 1.0)
    kd: Annotated[PerAxisGain, Doc("Derivative gain k_d on the task error rate", "1/s")] = (2.0, 2.0)
    Phi: Annotated[
        PerAxisGain, Doc("Band Φ on s = ė + (k_p/k_d) e that counts as reached (reaching-time metric)", "m/s")
    ] = (0.05, 0.05)

    def __post_init__(self) -> None:
        check_gains(self)

    def pack(self) -> npt.NDArray[np.float64]:
        """Kernel layout: ``[K = 0, Φ, k_p, k_d]`` per axis."""
        out = np.zeros((2, GAIN_SLOTS))
        for axis in range(2):
            out[axis, :4] = (0.0, self.Phi[axis], self.kp[axis], self.kd[axis])
        return out


GAINS = CTCGains
"""The gains type the registry takes from this module."""


@jit
def surface(g: GainRow, e: float, ed: float) -> tuple[float, float, float]:
    """``(s, a, ∂s/∂ė)`` on one axis: ``s = ė + (k_p/k_d) e``, ``a = k_d ė + k_p e``, ``∂s/∂ė = 1``."""
    kp = g[2]
    kd = g[3]
    return ed + kp / kd * e, kd * ed + kp * e, 1.0
