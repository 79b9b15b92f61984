"""Non-singular terminal sliding-mode control (NTSMC) in task space (Feng, Yu & Man, Automatica 2002).

    s = e + β⁻¹ sig^(p/q)(ė),     F_μ = Λ̂ [ μ̈_d + β (q/p) sig^(2−p/q)(ė) + K sat(s, Φ) ] + N̂_μ

The paper names it as a comparison and gives no gains; by default it shares NFTSMC's β, p, q.
With it, ``ṡ = β⁻¹ (p/q) |ė|^(p/q−1) (−K sat(s, Φ) − Λ̂⁻¹ τ_dis)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.controllers.base import Exponent, GainRow, PerAxisGain, check_gains, pack_rows
from uvms.fields import Doc

KEY = "ntsmc"


@dataclass(frozen=True)
class NTSMCGains:
    """Gains of :mod:`uvms.controllers.ntsmc`, per task axis (x, y); a number means both axes."""

    K: Annotated[PerAxisGain, Doc("Switching gain", "m/s²")] = (2.0, 2.0)
    Phi: Annotated[PerAxisGain, Doc("Boundary-layer thickness Φ on s", "m")] = (0.05, 0.05)
    beta: Annotated[
        PerAxisGain, Doc("β of the terminal term", "s^(-p/q) m^(p/q - 1)", "the paper's NFTSMC value, 8")
    ] = (8.0, 8.0)
    p: Annotated[
        Exponent, Doc("Numerator of the exponent p/q (positive odd integer)", "-", "the paper's 5")
    ] = 5
    q: Annotated[
        Exponent, Doc("Denominator of the exponent p/q (positive odd integer)", "-", "the paper's 3")
    ] = 3

    def __post_init__(self) -> None:
        check_gains(self)

    def pack(self) -> npt.NDArray[np.float64]:
        """Kernel layout: ``[K, Φ, β, p/q]`` per axis."""
        return pack_rows(self, ("beta",), (self.p / self.q,))


GAINS = NTSMCGains
"""The gains type the registry takes from this module."""


@jit
def surface(g: GainRow, e: float, ed: float) -> tuple[float, float, float]:
    """``(s, a, ∂s/∂ė)`` on one axis (eq. 10 without the γ term)."""
    beta = g[2]
    r = g[3]
    pd = abs(ed) ** (r - 1.0)  # sig^r(ė) = ė |ė|^(r−1), sig^(2−r)(ė) = ė / |ė|^(r−1)
    s = e + ed * pd / beta
    a = beta / r * (ed / pd if ed != 0.0 else 0.0)
    return s, a, r / beta * pd
