"""The nonlinear disturbance observer of the paper (eq. 17-20), for any sliding-mode controller.

    τ̂_dis = Υ + Γ μ̇                                                                        (19)
    Υ̇     = −Γ Λ̂⁻¹ [ F_μ + Υ + Γ μ̇ − N̂_μ ] − (∂s/∂ė) ∘ s                                    (20)

so that ``dτ̂_dis/dt = Γ Λ̂⁻¹ (τ_dis − τ̂_dis) − (∂s/∂ė) ∘ s`` (eq. 23), and the controller subtracts
τ̂_dis from its task force (17). For NFTSMC ``∂s/∂ė = β⁻¹ (p/q) |ė|^(p/q−1)``, the paper's term;
for another controller its own ``∂s/∂ė`` (``1`` for CSMC). ``Υ(0) = −Γ μ̇(0)``, so τ̂_dis(0) = 0.

Γ is diagonal and positive (18). It multiplies an acceleration error by a mass: its unit is kg/s
and the observer's bandwidth on axis i is about ``Γ_i / Λ_ii``. The state Υ is integrated by
explicit Euler at the control period, as a digital controller would; keep ``Γ_i T_c / Λ_ii ≪ 1``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

import numpy as np
import numpy.typing as npt

from uvms.fields import POSITIVE, Doc, Flag, PerAxis, check

CONFIG = np.dtype([("on", np.int64), ("Gamma", np.float64, (2,)), ("coupling", np.float64)])
"""The observer's record in the kernel's configuration: ``on`` 1 if the run has the observer, then
Γ per task axis [kg/s] and ``coupling`` 1 to keep the −(∂s/∂ė) ∘ s term (:meth:`DOGains.pack`)."""


@dataclass(frozen=True)
class DOGains:
    """Gains of the disturbance observer, per task axis (x, y); a number means both axes."""

    Gamma: Annotated[
        tuple[float, float],
        PerAxis(POSITIVE),
        Doc("Γ", "kg/s", "With Λ of 5-25 kg the bandwidth is 8-40 rad/s. Not given by the paper"),
    ] = (200.0, 200.0)
    coupling: Annotated[
        bool, Flag(), Doc("Keep the −(∂s/∂ė) ∘ s term of eq. 20 (the paper's); false drops it")
    ] = True

    def __post_init__(self) -> None:
        check(self)

    def pack(self) -> npt.NDArray[np.float64]:
        """Kernel layout: ``[Γ_x, Γ_y, coupling]``."""
        return np.array([self.Gamma[0], self.Gamma[1], 1.0 if self.coupling else 0.0])
