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

__all__ = ["GAINS", "MAX_AXES", "STATE", "estimate", "init", "step"]

Array = npt.NDArray[np.float64]
Record = Any
"""One record of :data:`GAINS` or :data:`STATE` (read by field name)."""

MAX_AXES = 6
"""The largest task dimension."""

GAINS = np.dtype(
    [
        ("obs_on", np.int64),  # 1: the observer runs; 0: τ̂_dis = 0
        ("obs_gamma", np.float64, (MAX_AXES,)),  # Γ per task axis [kg/s]
        ("obs_coupling", np.float64),  # 1 keeps −(∂s/∂ė) ∘ s of eq. 20, 0 drops it
    ]
)
"""The observer's parameters (a component of the spatial kernel's configuration)."""

STATE = np.dtype([("ups", np.float64, (MAX_AXES,))])
"""The observer's state Υ (a component of the spatial kernel's work record)."""


@jit
def init(g: Record, st: Record, mu_dot: Array, m: int) -> None:
    """``Υ(0) = −Γ μ̇(0)``, so that ``τ̂_dis(0) = 0``."""
    for a in range(m):
        st["ups"][a] = upsilon_start(g["obs_gamma"][a], mu_dot[a])


@jit
def estimate(g: Record, st: Record, mu_dot: Array, m: int, tau_hat: Array) -> None:
    """``τ̂_dis = Υ + Γ μ̇`` (19) into ``tau_hat`` (zero when the observer is off)."""
    on = g["obs_on"] == 1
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
    J: Array,
    Y: Array,
    s: Array,
    ds: Array,
    m: int,
    nv: int,
    w: Array,
    y: Array,
) -> None:
    """Advance Υ by one control period ``Tc`` [s] (eq. 20, explicit Euler).

    ``F`` is the task force applied (after subtracting ``τ̂_dis``), ``J`` (m × nv) the task
    Jacobian and ``Y = M̂⁻¹ Jᵀ`` (nv × m) of the model, ``s`` and ``ds`` the sliding variables and
    ``∂s/∂ė`` per axis. ``w`` (m) and ``y`` (nv) are work.
    """
    if g["obs_on"] != 1:
        return
    for a in range(m):
        w[a] = F[a] + tau_hat[a] - N_mu[a]
    for k in range(nv):  # y = Y w = M̂⁻¹ Jᵀ w
        t = 0.0
        for a in range(m):
            t += Y[k, a] * w[a]
        y[k] = t
    c = g["obs_coupling"]
    for a in range(m):
        iw = 0.0  # (Λ̂⁻¹ w)_a = (J M̂⁻¹ Jᵀ w)_a
        for k in range(nv):
            iw += J[a, k] * y[k]
        st["ups"][a] = upsilon_step(st["ups"][a], g["obs_gamma"][a], c, iw, ds[a], s[a], Tc)
