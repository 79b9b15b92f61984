"""Super-twisting sliding-mode control (STSMC) in task space: a second-order sliding mode on CSMC's surface.

    s = ė + λ e
    v = μ̈_d + λ ė + k₁ sig^(1/2)(s) + z,     ż = k₂ sign(s),     z(0) = 0
    F_μ = Λ̂ v + N̂_μ − τ̂_dis

The super-twisting algorithm (Levant, "Sliding order and sliding accuracy in sliding mode
control", IJC 58(6), 1993) on the linear surface of :mod:`uvms.controllers.csmc`, per task axis.
``e`` [m] is the task error ``μ_d − μ`` (rad on a pose task's orientation rows), ``s`` [m/s],
``v`` the commanded task acceleration [m/s²], ``z`` [m/s²] the integral of the sign, the one
number of state per axis. With it, and ``d = Λ̂⁻¹ τ_dis`` the disturbance per unit of task
inertia [m/s²] that the observer (if any) leaves, the sliding variable obeys the super-twisting
form with ``x₁ = s`` and ``x₂ = −z − d``:

    ṡ  = −k₁ sig^(1/2)(s) + x₂,     ẋ₂ = −k₂ sign(s) − ḋ

so ``z`` converges to ``−d`` and ``s = ṡ = 0`` in finite time, with a command that is continuous
in time (only ``ż`` switches): no boundary layer is needed.

**Gains and their conditions.** The gains are set from ``L`` [m/s³], the bound on the rate of the
perturbation they are made for (``|ḋ| <= L``), as ``k₁ = c₁ √L`` [m^(1/2)/s^(3/2)] and ``k₂ = c₂ L``
[m/s³] (Levant's own parametrisation: "Higher-order sliding modes, differentiation and
output-feedback control", IJC 76(9-10), 2003, recommends c₁ = 1.5, c₂ = 1.1). Without a
perturbation every k₁, k₂ > 0 converges in finite time: Moreno and Osorio ("Strict Lyapunov
functions for the super-twisting algorithm", IEEE TAC 57(4), 2012) prove it with the quadratic
strict Lyapunov function ``V = ζᵀ P ζ``, ``ζ = (sig^(1/2)(s), x₂)``, which also bounds the
convergence time. With ``|ḋ| <= L`` this module checks Levant's (1993) sufficient conditions, with
the input gain taken as 1 (the controller's Λ̂ for the true Λ):

    k₂ > L,     k₁² >= 4 L (k₂ + L) / (k₂ − L),     that is     c₂ > 1,     c₁² >= 4 (c₂ + 1) / (c₂ − 1)

``c₂ <= 1`` is refused: the integral could not outrun the perturbation's rate, and no second-order
sliding mode is kept. ``c₁`` below its bound is accepted with a
:class:`~uvms.controllers.base.GainWarning`: the condition is sufficient, not necessary (Levant's
recommended 1.5, 1.1 breaks it). Being dimensionless, the two conditions hold on every axis and
at every ``L``, so that a tuning study may scale ``L`` per axis without meeting a refused gain.

Discrete time: ``z`` is integrated by explicit Euler at the control period ``T_c`` (as the
disturbance observer's Υ), after ``v`` is formed: ``z_{k+1} = z_k + T_c k₂ sign(s_k)``.

Default gains: λ = 1 s⁻¹ and Φ = 0.05 m/s, CSMC's (the same surface and reached band, so the two
compare on one ``s``); ``L = 0.5 m/s³``, ``c₂ = 2`` and ``c₁ = 3.5``, the smallest round ``c₁``
of Levant's condition at that ``c₂`` (``√12 = 3.46``): ``k₁ = 2.47 m^(1/2)/s^(3/2)``,
``k₂ = 1 m/s³``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Annotated

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.controllers import csmc
from uvms.controllers.base import GAIN_SLOTS, AxisView, GainRow, GainWarning, PerAxisGain, State, check_gains
from uvms.fields import Doc, Number

KEY = "stsmc"


@dataclass(frozen=True)
class STSMCGains:
    """Gains of :mod:`uvms.controllers.stsmc`, per task axis (x, y); a number means both axes."""

    L: Annotated[
        PerAxisGain,
        Doc(
            "Bound L on the rate of the disturbance per unit of task inertia, |ḋ| <= L", "m/s³", "Levant 1993"
        ),
    ] = (0.5, 0.5)
    c1: Annotated[float, Number(gt=0), Doc("Factor c₁ of k₁ = c₁ √L (the term k₁ sig^(1/2)(s))", "-")] = 3.5
    c2: Annotated[
        float, Number(gt=1), Doc("Factor c₂ > 1 of k₂ = c₂ L (the integral ż = k₂ sign(s))", "-")
    ] = 2.0
    lam: Annotated[PerAxisGain, Doc("Slope λ of the linear surface s = ė + λ e", "1/s")] = (1.0, 1.0)
    Phi: Annotated[
        PerAxisGain,
        Doc("Band Φ on s that counts as reached (reaching-time metric; no boundary layer)", "m/s"),
    ] = (0.05, 0.05)

    def __post_init__(self) -> None:
        check_gains(self)
        bound = 4.0 * (self.c2 + 1.0) / (self.c2 - 1.0)
        if self.c1 * self.c1 < bound:
            warnings.warn(
                # one line of a terminal: Levant's sufficient condition, not a necessary one
                f"STSMC c1 = {self.c1} < sqrt(4 (c2 + 1)/(c2 - 1)) = {math.sqrt(bound):.4g} "
                f"at c2 = {self.c2}: allowed, convergence not guaranteed; docs/controllers.md",
                GainWarning,
                stacklevel=3,
            )

    def pack(self) -> npt.NDArray[np.float64]:
        """Kernel layout: ``[K = 0, Φ, λ, k₁ = c₁ √L, k₂ = c₂ L]`` per axis (λ, CSMC's slot)."""
        out = np.zeros((2, GAIN_SLOTS))
        for axis in range(2):
            L = self.L[axis]
            out[axis, :5] = (0.0, self.Phi[axis], self.lam[axis], self.c1 * math.sqrt(L), self.c2 * L)
        return out


GAINS = STSMCGains
"""The gains type the registry takes from this module."""

surface = csmc.surface
"""``(s, a, ∂s/∂ė)`` on one axis: CSMC's linear surface ``s = ė + λ e``, ``a = λ ė``, ``∂s/∂ė = 1``."""


@jit
def step(g: GainRow, x: State, a: AxisView) -> tuple[float, float, float, State]:
    """``(s, v, ∂s/∂ė, x')`` on one axis: ``v = μ̈_d + λ ė + k₁ sig^(1/2)(s) + z`` [m/s²].

    ``x = (z, 0, 0, 0)``, ``z`` [m/s²] the integral of the sign, returned advanced by one explicit
    Euler step ``z + T_c k₂ sign(s)``; it reads ``e``, ``ė``, ``μ̈_d`` and ``T_c`` of the view ``a``.
    """
    s, acc, ds = csmc.surface(g, a.e, a.ed)
    dd = a.dd
    z = x[0]
    root = math.sqrt(abs(s))
    if s > 0.0:
        return s, dd + acc + g[3] * root + z, ds, (z + a.Tc * g[4], x[1], x[2], x[3])
    if s < 0.0:
        return s, dd + acc - g[3] * root + z, ds, (z - a.Tc * g[4], x[1], x[2], x[3])
    return s, dd + acc + z, ds, x
