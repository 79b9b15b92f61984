"""Non-singular fast terminal sliding-mode control (NFTSMC) in task space: the paper's eq. 10-13.

    s   = e + α⁻¹ sig^γ(e) + β⁻¹ sig^(p/q)(ė)                                               (10)
    F_μ = Λ̂ [ μ̈_d + β (q/p) sig^(2−p/q)(ė) ∘ (1 + (γ/α) |e|^(γ−1)) + K sat(s, Φ) ] + N̂_μ     (12)

(Yang & Yang, IJRNC 2011.) The printed factor "γ sig^(γ−1)(e)" of (12) is read ``γ |e|^(γ−1)``, the
derivative of ``sig^γ`` (EQUATIONS.md §3). With it, ``ṡ = β⁻¹ (p/q) |ė|^(p/q−1) (−K sat(s, Φ) −
Λ̂⁻¹ τ_dis)``. The paper's gains: p = 5, q = 3, γ = 1.4, β = 8, α = 5.4.

The paper states γ > p/q and then uses γ = 1.4 < 5/3. Non-singularity needs only γ > 1 and
1 < p/q < 2; γ > p/q is what makes the convergence far from the origin faster than linear. So
γ ≤ 1 is refused and 1 < γ ≤ p/q is accepted with a :class:`~uvms.controllers.base.GainWarning`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Annotated

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.controllers.base import Exponent, GainRow, GainWarning, PerAxisGain, check_gains, pack_rows
from uvms.fields import Doc, Number

KEY = "nftsmc"


@dataclass(frozen=True)
class NFTSMCGains:
    """Gains of :mod:`uvms.controllers.nftsmc`, per task axis (x, y); a number means both axes."""

    K: Annotated[PerAxisGain, Doc("Switching gain", "m/s²", "Not given by the paper")] = (2.0, 2.0)
    Phi: Annotated[PerAxisGain, Doc("Boundary-layer thickness Φ on s", "m", "Not given by the paper")] = (
        0.05,
        0.05,
    )
    alpha: Annotated[PerAxisGain, Doc("α of the fast term α⁻¹ sig^γ(e)", "m^(γ-1)", "the paper's 5.4")] = (
        5.4,
        5.4,
    )
    beta: Annotated[
        PerAxisGain, Doc("β of the terminal term β⁻¹ sig^(p/q)(ė)", "s^(-p/q) m^(p/q - 1)", "the paper's 8")
    ] = (8.0, 8.0)
    gamma: Annotated[float, Number(gt=1), Doc("Exponent γ > 1 of the fast term", "-", "the paper's 1.4")] = (
        1.4
    )
    p: Annotated[Exponent, Doc("Numerator of p/q (positive odd integer)", "-", "the paper's 5")] = 5
    q: Annotated[Exponent, Doc("Denominator of p/q (positive odd integer)", "-", "the paper's 3")] = 3

    def __post_init__(self) -> None:
        check_gains(self)
        g = self.gamma
        if g <= self.p / self.q:
            warnings.warn(
                # one line of a terminal, with ``warning: `` before it: the why is in the docs (the
                # surface stays non-singular; the paper's fast-convergence rule gamma > p/q is broken,
                # by the paper's own gamma = 1.4 too)
                f"NFTSMC gamma = {g} <= p/q = {self.p}/{self.q}: allowed, not fast; docs/controllers.md",
                GainWarning,
                stacklevel=3,
            )

    def pack(self) -> npt.NDArray[np.float64]:
        """Kernel layout: ``[K, Φ, α, β, γ, p/q]`` per axis."""
        return pack_rows(self, ("alpha", "beta"), (float(self.gamma), self.p / self.q))


GAINS = NFTSMCGains
"""The gains type the registry takes from this module."""


@jit
def surface(g: GainRow, e: float, ed: float) -> tuple[float, float, float]:
    """``(s, a, ∂s/∂ė)`` on one axis (eq. 10 and the bracket of eq. 12)."""
    alpha = g[2]
    beta = g[3]
    gamma = g[4]
    r = g[5]
    # Two powers instead of five: sig^γ(e) = e |e|^(γ−1), sig^r(ė) = ė |ė|^(r−1) and
    # sig^(2−r)(ė) = ė / |ė|^(r−1) (0 at ė = 0).
    pe = abs(e) ** (gamma - 1.0)
    pd = abs(ed) ** (r - 1.0)
    s = e + e * pe / alpha + ed * pd / beta
    a = beta / r * (ed / pd if ed != 0.0 else 0.0) * (1.0 + gamma / alpha * pe)
    return s, a, r / beta * pd
