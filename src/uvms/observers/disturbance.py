"""The nonlinear disturbance observer of the paper (eq. 17-20), for any sliding-mode controller.

    τ̂_dis = Υ + Γ μ̇                                                                        (19)
    Υ̇     = −Γ Λ̂⁻¹ [ F_μ + Υ + Γ μ̇ − N̂_μ ] − (∂s/∂ė) ∘ s                                    (20)

so that ``dτ̂_dis/dt = Γ Λ̂⁻¹ (τ_dis − τ̂_dis) − (∂s/∂ė) ∘ s`` (eq. 23), and the controller subtracts
τ̂_dis from its task force (17). For NFTSMC ``∂s/∂ė = β⁻¹ (p/q) |ė|^(p/q−1)``, the paper's term;
for another controller its own ``∂s/∂ė`` (``1`` for CSMC). ``Υ(0) = −Γ μ̇(0)``, so τ̂_dis(0) = 0.

Γ is diagonal and positive (18). It multiplies an acceleration error by a mass: its unit is kg/s
and the observer's bandwidth on axis i is about ``Γ_i / Λ_ii``. The state Υ is integrated by
explicit Euler at the control period, as a digital controller would; keep ``Γ_i T_c / Λ_ii ≪ 1``.

**One law, two loops.** The law per task axis is three scalar functions (:func:`upsilon_start`,
:func:`tau_hat_of`, :func:`upsilon_step`), compiled and inlined into their callers. The planar
kernel calls them through :func:`init`, :func:`estimate` and :func:`step` here (m = 2, with
``Λ̂⁻¹ w`` by the closed-form inverse of the 2 × 2 ``Λ̂``); the spatial kernel through
:mod:`uvms.observers.do` (m = 2, 3 or 6, with ``Λ̂⁻¹ w = J M̂⁻¹ Jᵀ w``). Only how ``Λ̂⁻¹ w``
is formed differs, and it stays so: the planar arithmetic is the one that produced the paper's
Table 1, bit for bit.

**Records.** The observer's parameters are :data:`CONFIG`, a component of the planar kernel's
configuration read by field name (:func:`gains_of`). Its state, Υ per axis [N], is a pair of
values (:data:`State`) that the planar kernel keeps in registers across the time loop (see
STYLE.md, "values rather than arrays between hot functions"); the spatial observer keeps it in
its work record (:data:`uvms.observers.do.STATE`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_inline
from uvms.fields import POSITIVE, Doc, Flag, OneOf, PerAxis, check
from uvms.observers.base import OBS_GAIN_SLOTS

__all__ = [
    "CONFIG",
    "DIAGONAL",
    "GAIN_MODES",
    "RATE",
    "SCHEDULED",
    "DOGains",
    "Gains",
    "State",
    "estimate",
    "gains_of",
    "init",
    "step",
    "tau_hat_of",
    "upsilon_start",
    "upsilon_step",
]

Pair = tuple[float, float]
"""A value per planar task axis (x, y)."""
Gains = tuple[float, float, float]
"""The observer's gains as values: ``(Γ_x, Γ_y, coupling)`` [kg/s, kg/s, 1] (:func:`gains_of`)."""
State = Pair
"""The observer's state as values: ``(Υ_x, Υ_y)`` [N]."""

CONFIG = np.dtype([("on", np.int64), ("Gamma", np.float64, (2,)), ("coupling", np.float64)])
"""The observer's record in the kernel's configuration: ``on`` 1 if the run has the observer, then
Γ per task axis [kg/s] and ``coupling`` 1 to keep the −(∂s/∂ė) ∘ s term (:meth:`DOGains.fill`)."""


DIAGONAL, RATE, SCHEDULED = 0, 1, 2
GAIN_MODES = {"diagonal": DIAGONAL, "rate": RATE, "scheduled": SCHEDULED}
"""The observer gain's forms, by name (:attr:`DOGains.form`; :mod:`uvms.observers.do`): a constant
diagonal Γ [kg/s]; ``Γ = diag(γ_a / (Λ̂⁻¹)_aa)`` or ``Γ = diag(γ) Λ̂`` at each sample, with γ [1/s]
per axis."""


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
    form: Annotated[
        str,
        OneOf(tuple(GAIN_MODES)),
        Doc(
            "Form of the gain (uvms.observers.do): diagonal (a constant Γ = diag(Gamma), the paper's), "
            "scheduled (Γ = diag(γ_a / (Λ̂⁻¹)_aa) at each sample) or rate (Γ = diag(γ) Λ̂); the last "
            "two read Gamma as γ [1/s]"
        ),
    ] = "diagonal"

    def __post_init__(self) -> None:
        check(self)

    def pack(self) -> npt.NDArray[np.float64]:
        """The kernel's rows, one per axis (x, y): ``[Γ_a, coupling, form]`` (:mod:`uvms.observers.do`)."""
        out = np.zeros((2, OBS_GAIN_SLOTS))
        for axis in range(2):
            out[axis, :3] = (self.Gamma[axis], 1.0 if self.coupling else 0.0, GAIN_MODES[self.form])
        return out

    def fill(self, rec: Any) -> None:
        """Write these gains into a :data:`CONFIG` record and switch the observer on."""
        rec["on"] = 1
        rec["Gamma"] = self.Gamma
        rec["coupling"] = 1.0 if self.coupling else 0.0


# --- the law, per task axis (shared with uvms.observers.do) -----------------------------------


@jit_inline
def upsilon_start(gamma: float, mu_dot: float) -> float:
    """``Υ(0) = −Γ μ̇(0)`` [N] on one axis, so that ``τ̂_dis(0) = 0``."""
    return -gamma * mu_dot


@jit_inline
def tau_hat_of(ups: float, gamma: float, mu_dot: float) -> float:
    """``τ̂_dis = Υ + Γ μ̇`` (19) [N] on one axis; ``gamma`` in kg/s, ``mu_dot`` in m/s."""
    return ups + gamma * mu_dot


@jit_inline
def upsilon_step(
    ups: float, gamma: float, coupling: float, lam_inv_w: float, ds: float, s: float, Tc: float
) -> float:
    """Υ after one control period ``Tc`` [s] on one axis: eq. 20 by explicit Euler.

    ``lam_inv_w`` is this axis of ``Λ̂⁻¹ [F_μ + Υ + Γ μ̇ − N̂_μ]`` [m/s²], ``s`` the sliding
    variable and ``ds`` its ``∂s/∂ė``; ``coupling`` 1 keeps the ``−(∂s/∂ė) ∘ s`` term, 0 drops it.
    """
    return ups + Tc * (-gamma * lam_inv_w - coupling * ds * s)


# --- the planar observer (m = 2), on values ------------------------------------------------------


@jit_inline
def gains_of(rec: Any) -> Gains:
    """The gains of a :data:`CONFIG` record as values, read by field name."""
    return (rec["Gamma"][0], rec["Gamma"][1], rec["coupling"])


@jit_inline
def init(g: Gains, mu_dot: Pair) -> State:
    """The state at the first sample: ``Υ(0) = −Γ μ̇(0)`` per axis (``mu_dot`` in m/s)."""
    return (upsilon_start(g[0], mu_dot[0]), upsilon_start(g[1], mu_dot[1]))


@jit_inline
def estimate(g: Gains, ups: State, mu_dot: Pair) -> Pair:
    """The estimate ``τ̂_dis = Υ + Γ μ̇`` (19) [N] per axis."""
    return (tau_hat_of(ups[0], g[0], mu_dot[0]), tau_hat_of(ups[1], g[1], mu_dot[1]))


@jit_inline
def step(
    g: Gains, ups: State, Tc: float, F: Pair, tau_hat: Pair, N_mu: Any, Lam: Any, s: Pair, ds: Pair
) -> State:
    """The state after one control period ``Tc`` [s] (eq. 20, explicit Euler).

    ``F`` is the task force applied (after subtracting ``tau_hat``) [N], ``N_mu`` (2) and ``Lam``
    (2 × 2, row-major, 4 values) the nominal ``N̂_μ`` [N] and ``Λ̂`` [kg] at the sample, ``s`` and
    ``ds`` the sliding variables and their ``∂s/∂ė`` per axis. ``Λ̂⁻¹ w`` is the closed-form
    inverse of the 2 × 2 matrix, as the kernel had it inline.
    """
    det = Lam[0] * Lam[3] - Lam[1] * Lam[2]
    w0 = F[0] + tau_hat[0] - N_mu[0]
    w1 = F[1] + tau_hat[1] - N_mu[1]
    iw0 = (Lam[3] * w0 - Lam[1] * w1) / det
    iw1 = (-Lam[2] * w0 + Lam[0] * w1) / det
    return (
        upsilon_step(ups[0], g[0], g[2], iw0, ds[0], s[0], Tc),
        upsilon_step(ups[1], g[1], g[2], iw1, ds[1], s[1], Tc),
    )
