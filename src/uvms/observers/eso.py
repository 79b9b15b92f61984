"""``eso``: a linear extended-state observer (ESO) per task axis, with Gao's bandwidth parametrisation.

**The plant it sees.** With the task force ``F_μ`` the controller applies, each task axis ``a`` is
taken as a double integrator with one unknown input (Han's "total disturbance", ADRC):

    μ̈_a = u_a + f_a,        u = Λ̂⁻¹ (F_μ − N̂_μ)  [m/s²; rad/s²]

where ``f = Λ̂⁻¹ τ_dis`` [m/s²; rad/s² on a pose task's orientation rows] lumps the external
disturbance, the current, the model's error and the actuators' limits: the log's
``τ_dis = Λ̂ μ̈ + N̂_μ − F_μ`` per unit of task inertia. Extended with ``f`` as a third state,
``x = (μ_a, μ̇_a, f_a)`` obeys ``ẋ = A x + B u_a + E ḟ_a`` with

    A = [[0, 1, 0], [0, 0, 1], [0, 0, 0]],   B = (0, 1, 0),   E = (0, 0, 1),   y_a = μ_a = C x, C = (1, 0, 0)

(J. Han, "From PID to active disturbance rejection control", IEEE TIE 56(3), 2009). The observer
estimates ``x`` from the measured ``μ`` alone, and hands the law ``τ̂_dis = Λ̂ f̂`` where the
disturbance observer's estimate goes (eq. 17: ``F_μ = Λ̂ v + N̂_μ − τ̂_dis``), so that the loop
sees ``μ̈ = v + (f − f̂)``.

**Continuous form and gains** (Z. Gao, "Scaling and bandwidth-parameterization based controller
tuning", ACC 2003): ``dx̂/dt = A x̂ + B u + L (y − x̂₁)`` with ``L = (3 ω_o, 3 ω_o², ω_o³)``, which
puts the three poles of the error ``x − x̂`` at ``s = −ω_o``: ``(s + ω_o)³``. ``ω_o`` [rad/s] is the
observer's bandwidth, one number per task axis.

**Discrete form: exact zero-order hold, poles mapped.** The controller holds ``F_μ`` over each
control period ``T_c``, so, with ``f`` constant over a period, the extended plant is sampled
exactly by

    x_{k+1} = Φ x_k + Γ u_k,    Φ = e^{A T_c} = [[1, T_c, T_c²/2], [0, 1, T_c], [0, 0, 1]],
                                 Γ = (T_c²/2, T_c, 0)

and the observer (predictor form) is

    x̂_{k+1} = Φ x̂_k + Γ u_k + l (y_k − x̂₁,k)

so that the error ``ε = x − x̂`` obeys ``ε_{k+1} = (Φ − l C) ε_k`` exactly (a constant ``f``, the
model's Λ̂ and N̂ exact). The gains ``l`` put the three poles of ``Φ − l C`` at ``z = β = e^{−ω_o T_c}``,
the image of Gao's ``s = −ω_o`` under sampling. ``det(zI − Φ + l C) = (z − β)³`` gives, by equating
the coefficients of ``z²``, ``z`` and ``1``:

    l₁ = 3 (1 − β),     l₂ = (1 − β)² (5 + β) / (2 T_c) [1/s],     l₃ = (1 − β)³ / T_c² [1/s²]

(to first order in ``ω_o T_c``: ``T_c (3 ω_o, 3 ω_o², ω_o³)``, Gao's gains by explicit Euler). Why
not explicit Euler of the continuous observer: its poles are at ``1 − ω_o T_c`` (triple), and the
plant's Euler image is not the plant, so the error of a constant ``f`` is not the closed form above;
Euler is stable only while ``ω_o T_c < 2``, below the Nyquist bound. The mapped poles are the
exact discrete image at every ``ω_o``, and cost the same per step (one ``exp`` per axis at the first
sample). The discrete ESO with poles at ``e^{−ω_o T}`` is the one of R. Miklosovic, A. Radke and
Z. Gao, "Discrete implementation and generalization of the extended state observer", ACC 2006;
the gains above are this predictor form's, derived here.

**Conditions.** ``ω_o > 0`` per axis, and below the control rate's Nyquist frequency
``π / T_c`` [rad/s]: a bandwidth the samples cannot carry is refused before the run
(:func:`check_bandwidth`, called where ``T_c`` is known). Within it, a larger ``ω_o`` tracks ``f``
faster and passes more of the sensors' position noise into ``f̂`` (its gain ``l₃`` grows as
``ω_o³``).

**On a pose task's orientation rows** ``μ_a`` is taken as ``−e_o``, the measured orientation
error's negative (``ω_d = 0``), whose rate is the measured ``ω`` to first order in the error.

**Slots** (:mod:`uvms.observers.base`): its settings ``ω_o`` per axis (:data:`OMEGA`); its state the
estimate ``(μ̂, μ̂̇, f̂)`` per axis (:data:`X_HAT`) and the discrete gains ``l`` (:data:`L`) set at the
first sample from ``ω_o`` and ``T_c``.

Default: ``ω_o = 20 rad/s`` on every axis (:class:`ESOGains`): the estimate settles in about
``6/ω_o = 0.3 s``; far below the Nyquist bound of the paper's (3,142 rad/s) and the spatial
scenario's (314 rad/s) control periods. On seed 0 over 20 s, ``csmc+eso`` at 10, 20 and 40 rad/s
tracks with an RMS of 0.50, 0.55 and 1.32 mm on the paper's scenario (``csmc`` alone 3.8 mm), and of
2.6, 2.1 and 3.5 mm on the spatial one (``csmc`` 13.7 mm, ``csmc+do`` 3.9 mm): above about
20 rad/s the position noise the estimate passes outweighs its speed.

A sweep varies ω_o as the field ``omega`` (:mod:`uvms.sweeps.fields`, from :class:`ESOGains`'s
description) and a tuning study as ``observer.omega``, over :func:`tune_ranges` by default.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_inline
from uvms.fields import POSITIVE, Doc, PerAxis, check
from uvms.observers.base import OBS_GAIN_SLOTS
from uvms.observers.task import solve_task

__all__ = [
    "GAINS",
    "KEY",
    "OMEGA",
    "TUNE_LOW",
    "X_HAT",
    "ESOGains",
    "L",
    "check_bandwidth",
    "check_settings",
    "discrete_gains",
    "estimate",
    "init",
    "step",
    "tune_ranges",
]

Array = npt.NDArray[np.float64]

KEY = "eso"


@dataclass(frozen=True)
class ESOGains:
    """Gains of the extended-state observer, per task axis (x, y); a number means both axes."""

    omega: Annotated[
        tuple[float, float],
        PerAxis(POSITIVE),
        Doc(
            "Bandwidth ω_o: the error's three poles at s = −ω_o (Gao 2003), z = exp(−ω_o T_c); "
            "below π/control_period",
            "rad/s",
        ),
    ] = (20.0, 20.0)

    def __post_init__(self) -> None:
        check(self)

    def pack(self) -> npt.NDArray[np.float64]:
        """The kernel's rows, one per axis (x, y): ``[ω_a]`` (:data:`OMEGA`)."""
        out = np.zeros((2, OBS_GAIN_SLOTS))
        out[:, OMEGA] = self.omega
        return out


GAINS = ESOGains
"""The gains type the registry takes from this module."""

OMEGA = 0
"""Its slot of a task axis' row of ``p`` (:data:`~uvms.observers.base.OBS_GAIN_SLOTS`): ω_o [rad/s]."""

X_HAT, L = 0, 3
"""Its slots of a task axis' row of ``x`` (:data:`~uvms.observers.base.OBS_STATE_SLOTS`): the
estimate ``(μ̂ [m; rad], μ̂̇ [m/s; rad/s], f̂ [m/s²; rad/s²])`` from ``X_HAT``, then the discrete
gains ``(l₁ [1], l₂ [1/s], l₃ [1/s²])`` from ``L``."""


def check_settings(
    values: Mapping[str, Any], m: int, control_period: float, where: str = "observer_gains.eso"
) -> None:
    """Refuse an ω_o (``values["omega"]``, m numbers) at or above ``π/T_c``: :func:`check_bandwidth`.

    ``where`` names the settings in the message (``where.omega[a]``).
    """
    check_bandwidth(values.get("omega", ESOGains().omega[0]), control_period, f"{where}.omega")


TUNE_LOW = 2.0
"""The lowest ω_o [rad/s] a tuning study searches by default: the estimate then settles in about
``6/ω_o = 3 s``; a slower one spends a large part of a run of tens of seconds settling."""


def tune_ranges(m: int, control_period: float) -> dict[str, tuple[float, float]]:
    """The default search range of ω_o [rad/s] in a tuning study (:mod:`uvms.tune.space`), log-uniform.

    From :data:`TUNE_LOW` to half the Nyquist frequency, ``π / (2 T_c)``: every bandwidth the
    samples carry with a margin (``ω_o T_c ≤ π/2``, poles at ``e^{−ω_o T_c} ≥ e^{−π/2} ≈ 0.21``), so
    that the search weighs the estimate's speed against the sensor noise it passes (``l₃ ∝ ω_o³``)
    over the whole band and never asks a value :func:`check_bandwidth` refuses: 2 to 1,571 rad/s on
    the paper's 1 ms control period, 2 to 157 rad/s on the spatial scenario's 10 ms. A decade
    around the default 20 rad/s (:data:`uvms.tune.space.FACTOR`) would stop at 200 rad/s, above
    Nyquist on a control period over 15.7 ms.
    """
    return {"omega": (TUNE_LOW, math.pi / (2.0 * control_period))}


def check_bandwidth(omega: Any, control_period: float, name: str = "observer_bandwidth") -> None:
    """Refuse, in one line, a bandwidth ``ω_o`` [rad/s] at or above the Nyquist frequency ``π/T_c``."""
    nyquist = math.pi / control_period
    for a, w in enumerate(np.atleast_1d(np.asarray(omega, dtype=float))):
        if not w < nyquist:
            raise ValueError(
                f"{name}[{a}] = {w:g} rad/s: must be below the control rate's Nyquist frequency "
                f"pi/control_period = {nyquist:.6g} rad/s (control_period = {control_period:g} s)"
            )


@jit_inline
def discrete_gains(omega: float, Tc: float) -> tuple[float, float, float]:
    """``(l₁, l₂, l₃)`` [1, 1/s, 1/s²] that put the three poles of ``Φ − l C`` at ``e^{−ω_o T_c}``."""
    d = 1.0 - math.exp(-omega * Tc)  # 1 − β
    return 3.0 * d, d * d * (6.0 - d) / (2.0 * Tc), d * d * d / (Tc * Tc)


@jit_inline
def init(
    p: Array,
    x: Array,
    Tc: float,
    mu: Array,
    mu_dot: Array,
    m: int,
    Lam: Array,
    J: Array,
    Y: Array,
    nv: int,
) -> None:
    """``x̂(0) = (μ(0), μ̇(0), 0)`` from the first measurement, so that ``τ̂_dis(0) = 0``; the gains ``l``."""
    for a in range(m):
        x[a, X_HAT] = mu[a]
        x[a, X_HAT + 1] = mu_dot[a]
        x[a, X_HAT + 2] = 0.0
        x[a, L], x[a, L + 1], x[a, L + 2] = discrete_gains(p[a, OMEGA], Tc)


@jit_inline
def estimate(p: Array, x: Array, mu: Array, mu_dot: Array, m: int, Lam: Array, tau_hat: Array) -> None:
    """``τ̂_dis = Λ̂ f̂`` [N; N m] into ``tau_hat``, with the sample's Λ̂."""
    for a in range(m):
        t = 0.0
        for b in range(m):
            t += Lam[a, b] * x[b, X_HAT + 2]
        tau_hat[a] = t


@jit_inline
def step(
    p: Array,
    x: Array,
    Tc: float,
    F: Array,
    tau_hat: Array,
    N_mu: Array,
    Lam: Array,
    J: Array,
    Y: Array,
    mu: Array,
    mu_dot: Array,
    s: Array,
    ds: Array,
    m: int,
    nv: int,
    w: Array,
    y: Array,
) -> None:
    """``x̂ ← Φ x̂ + Γ u + l (μ − μ̂)`` per axis over one control period ``Tc`` [s] (the module's docstring).

    ``F`` is the task force applied (after subtracting ``tau_hat = Λ̂ f̂``), so ``u + f̂ =
    Λ̂⁻¹ (F + τ̂_dis − N̂_μ)``: the acceleration ``Φ`` and ``Γ`` integrate, formed as ``J M̂⁻¹ Jᵀ w``
    (``w`` (m) and ``y`` (nv) are work). ``mu`` is the measured task coordinate per axis.
    """
    for a in range(m):
        w[a] = F[a] + tau_hat[a] - N_mu[a]
    solve_task(J, Y, w, m, nv, y)  # w ← u + f̂ [m/s²]
    h = 0.5 * Tc * Tc
    for a in range(m):
        r = mu[a] - x[a, X_HAT]  # the innovation y_k − x̂₁ [m; rad]
        x0 = x[a, X_HAT] + Tc * x[a, X_HAT + 1] + h * w[a] + x[a, L] * r
        x1 = x[a, X_HAT + 1] + Tc * w[a] + x[a, L + 1] * r
        x[a, X_HAT + 2] = x[a, X_HAT + 2] + x[a, L + 2] * r
        x[a, X_HAT] = x0
        x[a, X_HAT + 1] = x1
