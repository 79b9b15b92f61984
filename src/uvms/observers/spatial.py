"""The disturbance observer of eqs. 17-20 in m task dimensions (m = 2, 3 or 6), compiled.

    τ̂_dis = Υ + Γ μ̇                                                                        (19)
    Υ̇     = −Γ Λ̂⁻¹ [ F_μ + Υ + Γ μ̇ − N̂_μ ] − (∂s/∂ė) ∘ s                                    (20)

The same law as the planar kernel's, on m axes with a diagonal ``Γ`` (kg/s per axis): the per-axis
functions of :mod:`uvms.observers.disturbance` (``upsilon_start``, ``tau_hat_of``,
``upsilon_step``), inlined, so that both loops run one law. ``Λ̂⁻¹ w`` is ``J M̂⁻¹ Jᵀ w``,
evaluated from the ``Y = M̂⁻¹ Jᵀ`` that :func:`~uvms.model.multibody.algorithms.task_space` leaves
behind, so no m × m solve is needed.
``Υ`` is integrated by explicit Euler at the control period, as a digital controller would.

Its parameters and state are NumPy records (:data:`GAINS`, :data:`STATE`) read by field name, so
that the spatial kernel's records are composed from them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.observers.disturbance import tau_hat_of, upsilon_start, upsilon_step

__all__ = ["DIAGONAL", "GAINS", "GAIN_MODES", "MAX_AXES", "RATE", "STATE", "estimate", "init", "step"]

Array = npt.NDArray[np.float64]
Record = Any
"""One record of :data:`GAINS` or :data:`STATE` (read by field name)."""

MAX_AXES = 6
"""The largest task dimension."""

DIAGONAL, RATE = 0, 1
GAIN_MODES = {"diagonal": DIAGONAL, "rate": RATE}
"""The observer gain's forms, by name (``obs_mode``): a constant diagonal Γ [kg/s], or the rate
form ``Γ = diag(γ) Λ̂`` with γ [1/s] per axis."""

GAINS = np.dtype(
    [
        ("obs_on", np.int64),  # 1: the observer runs; 0: τ̂_dis = 0
        ("obs_mode", np.int64),  # DIAGONAL: Γ = diag(obs_gamma); RATE: Γ = diag(obs_gamma) Λ̂
        ("obs_gamma", np.float64, (MAX_AXES,)),  # Γ per task axis [kg/s], or γ per axis [1/s] (RATE)
        ("obs_coupling", np.float64),  # 1 keeps −(∂s/∂ė) ∘ s of eq. 20, 0 drops it
    ]
)
"""The observer's parameters (a component of the spatial kernel's configuration)."""

STATE = np.dtype(
    [
        ("ups", np.float64, (MAX_AXES,)),  # Υ [N; N m]
        ("obs_G", np.float64, (MAX_AXES, MAX_AXES)),  # RATE: the Γ = diag(γ) Λ̂ of the last step
    ]
)
"""The observer's state Υ and, in the rate form, the gain Γ it was formed with (a component of
the spatial kernel's work record)."""


@jit
def init(g: Record, st: Record, mu_dot: Array, m: int, Lam: Array) -> None:
    """``Υ(0) = −Γ μ̇(0)``, so that ``τ̂_dis(0) = 0`` (``Lam``: Λ̂ at the first sample, m × m)."""
    if g["obs_mode"] == RATE:
        _rate_gain(g, st, Lam, m)
        for a in range(m):
            t = 0.0
            for b in range(m):
                t += st["obs_G"][a, b] * mu_dot[b]
            st["ups"][a] = -t
        return
    for a in range(m):
        st["ups"][a] = upsilon_start(g["obs_gamma"][a], mu_dot[a])


@jit
def _rate_gain(g: Record, st: Record, Lam: Array, m: int) -> None:
    """``Γ = diag(γ) Λ̂`` into ``st["obs_G"]`` (the rate form)."""
    for a in range(m):
        ga = g["obs_gamma"][a]
        for b in range(m):
            st["obs_G"][a, b] = ga * Lam[a, b]


@jit
def estimate(g: Record, st: Record, mu_dot: Array, m: int, tau_hat: Array) -> None:
    """``τ̂_dis = Υ + Γ μ̇`` (19) into ``tau_hat`` (zero when the observer is off).

    In the rate form Γ is the one of the last step (:func:`step`), the gain its Υ was formed with.
    """
    on = g["obs_on"] == 1
    if on and g["obs_mode"] == RATE:
        for a in range(m):
            t = st["ups"][a]
            for b in range(m):
                t += st["obs_G"][a, b] * mu_dot[b]
            tau_hat[a] = t
        return
    for a in range(m):
        tau_hat[a] = tau_hat_of(st["ups"][a], g["obs_gamma"][a], mu_dot[a]) if on else 0.0


@jit
def step(
    g: Record,
    st: Record,
    Tc: float,
    F: Array,
    tau_hat: Array,
    N_mu: Array,
    Lam: Array,
    J: Array,
    Y: Array,
    mu_dot: Array,
    s: Array,
    ds: Array,
    m: int,
    nv: int,
    w: Array,
    y: Array,
) -> None:
    """Advance Υ by one control period ``Tc`` [s] (eq. 20, explicit Euler).

    ``F`` is the task force applied (after subtracting ``τ̂_dis``), ``Lam`` (m × m) the model's Λ̂,
    ``J`` (m × nv) the task Jacobian and ``Y = M̂⁻¹ Jᵀ`` (nv × m) of the model, ``mu_dot`` the
    measured task velocity, ``s`` and ``ds`` the sliding variables and ``∂s/∂ė`` per axis. ``w``
    (m) and ``y`` (nv) are work.

    **Diagonal** (``obs_mode`` DIAGONAL): ``Υ ← Υ − T_c (Γ Λ̂⁻¹ w + c (∂s/∂ė) ∘ s)`` with
    ``w = F + τ̂ − N̂_μ`` and ``Λ̂⁻¹ w = J M̂⁻¹ Jᵀ w``.

    **Rate** (RATE): with ``Γ_k = diag(γ) Λ̂_k`` frozen over the period, ``Γ_k Λ̂_k⁻¹ w = diag(γ) w``
    needs no inverse, and ``Υ ← τ̂_k − Γ_k μ̇_k − T_c (diag(γ) w + c (∂s/∂ė) ∘ s)``, ``Γ_k`` kept for
    the next estimate ``τ̂_{k+1} = Υ + Γ_k μ̇_{k+1}``. Then
    ``τ̂_{k+1} = τ̂_k + Γ_k (μ̇_{k+1} − μ̇_k) − T_c diag(γ) w − T_c c (∂s/∂ė) ∘ s``, eq. 20 by Euler
    with the gain of the sample, so that with the model exact and the force held over the period
    the error ``τ̃ = τ_dis − τ̂`` of a constant disturbance obeys ``τ̃_{k+1} = (I − T_c diag(γ)) τ̃_k``
    at any posture (c = 0 or s = 0).
    """
    if g["obs_on"] != 1:
        return
    for a in range(m):
        w[a] = F[a] + tau_hat[a] - N_mu[a]
    c = g["obs_coupling"]
    if g["obs_mode"] == RATE:
        _rate_gain(g, st, Lam, m)
        for a in range(m):
            t = tau_hat[a]
            for b in range(m):
                t -= st["obs_G"][a, b] * mu_dot[b]
            st["ups"][a] = t - Tc * (g["obs_gamma"][a] * w[a] + c * ds[a] * s[a])
        return
    for k in range(nv):  # y = Y w = M̂⁻¹ Jᵀ w
        t = 0.0
        for a in range(m):
            t += Y[k, a] * w[a]
        y[k] = t
    for a in range(m):
        iw = 0.0  # (Λ̂⁻¹ w)_a = (J M̂⁻¹ Jᵀ w)_a
        for k in range(nv):
            iw += J[a, k] * y[k]
        st["ups"][a] = upsilon_step(st["ups"][a], g["obs_gamma"][a], c, iw, ds[a], s[a], Tc)
