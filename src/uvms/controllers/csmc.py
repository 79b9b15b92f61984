"""Conventional sliding-mode control (CSMC) in task space: a linear sliding surface.

    s = ė + λ e,     F_μ = Λ̂ [ μ̈_d + λ ė + K sat(s, Φ) ] + N̂_μ

The paper names it but gives no law or gains (EQUATIONS.md §3); this is the textbook form
(Slotine & Li, *Applied Nonlinear Control*, §7.1). With it, ``ṡ = −K sat(s, Φ) − Λ̂⁻¹ τ_dis``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.controllers.base import GainRow, PerAxisGain, check_gains, pack_rows
from uvms.fields import Doc

KEY = "csmc"


@dataclass(frozen=True)
class CSMCGains:
    """Gains of :mod:`uvms.controllers.csmc`, per task axis (x, y); a number means both axes."""

    K: Annotated[
        PerAxisGain, Doc("Switching gain", "m/s²", "it multiplies an acceleration inside Λ̂ [...]")
    ] = (2.0, 2.0)
    Phi: Annotated[PerAxisGain, Doc("Boundary-layer thickness Φ on s", "m/s")] = (0.05, 0.05)
    lam: Annotated[PerAxisGain, Doc("Slope λ of the linear surface", "1/s")] = (1.0, 1.0)

    def __post_init__(self) -> None:
        check_gains(self)

    def pack(self) -> npt.NDArray[np.float64]:
        """Kernel layout: ``[K, Φ, λ]`` per axis."""
        return pack_rows(self, ("lam",))


GAINS = CSMCGains
"""The gains type the registry takes from this module."""


@jit
def surface(g: GainRow, e: float, ed: float) -> tuple[float, float, float]:
    """``(s, a, ∂s/∂ė)`` on one axis: ``s = ė + λ e``, ``a = λ ė``, ``∂s/∂ė = 1``."""
    lam = g[2]
    return ed + lam * e, lam * ed, 1.0
