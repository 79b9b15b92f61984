"""``do``: the disturbance observer of eqs. 17-20 in m task dimensions (m = 2, 3 or 6), compiled.

    τ̂_dis = Υ + Γ μ̇                                                                        (19)
    Υ̇     = −Γ Λ̂⁻¹ [ F_μ + Υ + Γ μ̇ − N̂_μ ] − (∂s/∂ė) ∘ s                                    (20)

``Υ`` is integrated by explicit Euler at the control period, as a digital controller would. With
the model exact the error of a constant disturbance then obeys ``τ̃_{k+1} = (I − T_c Γ Λ̂_k⁻¹) τ̃_k``,
bounded only while the eigenvalues of ``T_c Γ Λ̂⁻¹`` stay in (0, 2). The gain Γ takes one of three
forms (its ``FORM`` slot, by name :data:`GAIN_MODES`):

- **diagonal** (the paper's, m = 2 and 3 by default): a constant ``Γ = diag(Γ_a)`` [kg/s]. The same
  law as the planar kernel's: the per-axis functions of :mod:`uvms.observers.disturbance`
  (``upsilon_start``, ``tau_hat_of``, ``upsilon_step``), inlined, so that both loops run one law.
  ``Λ̂⁻¹ w`` is ``J M̂⁻¹ Jᵀ w``, from the ``Y = M̂⁻¹ Jᵀ`` that
  :func:`~uvms.model.multibody.algorithms.task_space` leaves behind (no m × m solve); for m = 2
  the closed-form inverse of the 2 × 2 Λ̂, as the planar kernel has it (its Table 1 bit for bit).
- **scheduled** (the pose task's default): ``Γ_k = diag(γ_a / (Λ̂_k⁻¹)_aa)``, diagonal, rescheduled
  with the posture each sample (γ [1/s] per axis). ``T_c Γ Λ̂⁻¹`` then has the diagonal ``γ T_c``
  and, being similar to a symmetric matrix with that diagonal, its eigenvalues in
  ``(0, m max(γ) T_c]``: within Euler's bound at every posture while ``γ T_c < 2/m``.
- **rate**: ``Γ_k = diag(γ) Λ̂_k``, so ``Γ Λ̂⁻¹ = diag(γ)``: the error decays at ``γ_a`` on each axis
  at any posture, ``τ̃_{k+1} = (I − T_c diag(γ)) τ̃_k``; ``Γ Λ̂⁻¹ w = diag(γ) w`` needs no inverse.

A gain that moves with the posture is frozen over each period: Euler's step is taken with the
sample's ``Γ_k``, ``Υ ← τ̂_k − Γ_k μ̇_k − T_c (Γ_k Λ̂_k⁻¹ w + c (∂s/∂ė) ∘ s)``, and ``Γ_k`` kept
(its state's ``G_ROW`` slots) for the next estimate ``τ̂_{k+1} = Υ + Γ_k μ̇_{k+1}``, so that
``τ̂_{k+1} = τ̂_k + Γ_k (μ̇_{k+1} − μ̇_k) − T_c (Γ_k Λ̂_k⁻¹ w + c (∂s/∂ė) ∘ s)``: eq. 20 by Euler with
the gain of the sample (at a constant Γ, the diagonal form's step).

Its settings and state live in the observers' fixed slots (:mod:`uvms.observers.base`), laid out
per task axis by :data:`GAMMA`, :data:`COUPLING`, :data:`FORM` and :data:`UPS`, :data:`G_ROW`; its
gains are :class:`~uvms.observers.disturbance.DOGains` (:data:`GAINS`), and the kernel reaches
:func:`init`, :func:`estimate` and :func:`step` through the observers' dispatch (:mod:`uvms.observers`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_borrowed, jit_inline
from uvms.observers.disturbance import (
    DIAGONAL,
    GAIN_MODES,
    RATE,
    SCHEDULED,
    DOGains,
    tau_hat_of,
    upsilon_start,
    upsilon_step,
)
from uvms.observers.task import MAX_AXES, solve_task
from uvms.scenario.general import SPATIAL_OBSERVER_RATE, SPATIAL_OBSERVER_SCHEDULED

__all__ = [
    "COUPLING",
    "DIAGONAL",
    "FORM",
    "GAINS",
    "GAIN_MODES",
    "GAMMA",
    "G_ROW",
    "KEY",
    "MAX_AXES",
    "RATE",
    "SCHEDULED",
    "UPS",
    "default_form",
    "default_gamma",
    "defaults",
    "estimate",
    "init",
    "machine_diagonal",
    "machine_form",
    "step",
]

KEY = "do"

Array = npt.NDArray[np.float64]

GAINS = DOGains
"""The gains type the registry takes from this module."""


GAMMA, COUPLING, FORM = 0, 1, 2
"""Its slots of a task axis' row of ``p`` (:data:`~uvms.observers.base.OBS_GAIN_SLOTS`): Γ_a [kg/s]
(γ_a [1/s] in the scheduled and rate forms), the coupling (1 keeps −(∂s/∂ė) ∘ s of eq. 20, 0 drops
it) and the form (:data:`GAIN_MODES`), the last two alike on every axis."""

UPS, G_ROW = 0, 1
"""Its slots of a task axis' row of ``x`` (:data:`~uvms.observers.base.OBS_STATE_SLOTS`): Υ_a
[N; N m], then row a of the Γ_k of the last step (MAX_AXES numbers; scheduled and rate forms)."""


def default_form(m: int) -> str:
    """The gain's form an ``m``-axis task takes when none is named.

    ``"scheduled"`` on a pose task (m = 6: the diagonal form's defaults diverge there,
    docs/spatial.md), ``"diagonal"`` (the paper's constant Γ) otherwise.
    """
    return "scheduled" if m == 6 else "diagonal"


def machine_form(machine: Any, m: int) -> str:
    """The form a run of an ``m``-axis task on ``machine`` takes unnamed: the machine's, else the task's.

    ``machine`` as :func:`defaults` reads it (``observer_gain``: the machine family's form, or None).
    """
    return machine.observer_gain or default_form(m)


def default_gamma(form: str, m: int, diagonal: Sequence[float]) -> tuple[float, ...]:
    """The default gain per task axis of the form ``form`` on an ``m``-axis task.

    ``"diagonal"``: Γ [kg/s; kg m²/s on a pose task's orientation rows], the first m of the machine's
    ``diagonal``; ``"scheduled"``: γ [1/s] the first m of
    :data:`~uvms.scenario.general.SPATIAL_OBSERVER_SCHEDULED`; ``"rate"``: γ [1/s]
    :data:`~uvms.scenario.general.SPATIAL_OBSERVER_RATE` on every axis.
    """
    if form == "rate":
        return (SPATIAL_OBSERVER_RATE,) * m
    if form == "scheduled":
        return tuple(SPATIAL_OBSERVER_SCHEDULED[:m])
    if form == "diagonal":
        return tuple(diagonal[:m])
    raise ValueError(f"observer_gain = {form!r}: must be one of {', '.join(map(repr, GAIN_MODES))}")


def defaults(given: Mapping[str, Any], m: int, machine: Any) -> dict[str, Any]:
    """The settings a run of an ``m``-axis task takes where ``given`` (the names asked) leaves them out.

    ``machine`` holds the machine family's defaults as plain values, read by name
    (:class:`uvms.simulation.defaults.MachineDefaults`): ``observer_gain`` the form (None: the
    task's, :func:`default_form`), ``observer_gamma`` the diagonal Γ per position axis [kg/s],
    ``observer_gamma_orientation`` on a pose task's orientation rows [kg m²/s], ``coupling``.
    Γ's default is its form's (:func:`default_gamma`). A pose task (m = 6) given ``Gamma``
    without ``form`` is refused in one line: the forms read Γ in different units (kg/s or 1/s).
    """
    if m == 6 and "Gamma" in given and "form" not in given:
        raise ValueError(
            f"observer_gains.do.Gamma = {given['Gamma']!r} on a pose task (task_dim = 6) needs "
            "observer_gains.do.form: 'scheduled' or 'rate' read it as γ [1/s] per axis, 'diagonal' as "
            "Γ [kg/s; kg m²/s]"
        )
    form = given.get("form") or machine_form(machine, m)
    out: dict[str, Any] = {"form": form, "coupling": machine.coupling}
    if form in GAIN_MODES:  # else the gains type refuses the form, by name
        out["Gamma"] = default_gamma(form, m, machine_diagonal(machine, m))
    return out


def machine_diagonal(machine: Any, m: int) -> tuple[float, ...]:
    """The diagonal form's Γ of a ``machine`` (:func:`defaults`) on an ``m``-axis task, per axis.

    Its ``observer_gamma`` [kg/s] on the position rows; on a pose task (m = 6) its
    ``observer_gamma_orientation`` [kg m²/s] on the orientation rows.
    """
    if m == 6:
        return (*machine.observer_gamma[:3], *machine.observer_gamma_orientation)
    return tuple(machine.observer_gamma)


@jit_borrowed
def _schedule(p: Array, x: Array, Lam: Array, J: Array, Y: Array, m: int, nv: int) -> None:
    """Γ_k of the sample into ``x[a, G_ROW + b]``: ``diag(γ_a / (Λ̂⁻¹)_aa)`` or ``diag(γ) Λ̂``."""
    for a in range(m):
        ga = p[a, GAMMA]
        if p[a, FORM] == RATE:
            for b in range(m):
                x[a, G_ROW + b] = ga * Lam[a, b]
        else:
            li = 0.0  # (Λ̂⁻¹)_aa = (J M̂⁻¹ Jᵀ)_aa
            for k in range(nv):
                li += J[a, k] * Y[k, a]
            for b in range(m):
                x[a, G_ROW + b] = 0.0
            x[a, G_ROW + a] = ga / li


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
    """``Υ(0) = −Γ μ̇(0)``, so that ``τ̂_dis(0) = 0`` (``Lam, J, Y``: Λ̂, J, M̂⁻¹ Jᵀ at the first sample)."""
    if p[0, FORM] == DIAGONAL:
        for a in range(m):
            x[a, UPS] = upsilon_start(p[a, GAMMA], mu_dot[a])
        return
    _schedule(p, x, Lam, J, Y, m, nv)
    for a in range(m):
        t = 0.0
        for b in range(m):
            t += x[a, G_ROW + b] * mu_dot[b]
        x[a, UPS] = -t


@jit_inline
def estimate(p: Array, x: Array, mu: Array, mu_dot: Array, m: int, Lam: Array, tau_hat: Array) -> None:
    """``τ̂_dis = Υ + Γ μ̇`` (19) into ``tau_hat``.

    When Γ moves with the posture it is the ``Γ_k`` of the last step, the one its Υ was formed with.
    """
    if p[0, FORM] != DIAGONAL:
        for a in range(m):
            t = x[a, UPS]
            for b in range(m):
                t += x[a, G_ROW + b] * mu_dot[b]
            tau_hat[a] = t
        return
    for a in range(m):
        tau_hat[a] = tau_hat_of(x[a, UPS], p[a, GAMMA], mu_dot[a])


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
    """Advance Υ by one control period ``Tc`` [s] (eq. 20, explicit Euler).

    ``F`` is the task force applied (after subtracting ``τ̂_dis``), ``Lam`` (m × m) the model's Λ̂,
    ``J`` (m × nv) the task Jacobian and ``Y = M̂⁻¹ Jᵀ`` (nv × m) of the model, ``mu_dot`` the
    measured task velocity, ``s`` and ``ds`` the sliding variables and ``∂s/∂ė`` per axis. ``w``
    (m) and ``y`` (nv) are work. With ``w = F + τ̂ − N̂_μ``: diagonal
    ``Υ ← Υ − T_c (Γ Λ̂⁻¹ w + c (∂s/∂ė) ∘ s)``; scheduled and rate
    ``Υ ← τ̂ − Γ_k μ̇ − T_c (Γ_k Λ̂⁻¹ w + c (∂s/∂ė) ∘ s)`` with the sample's ``Γ_k`` (the module's
    docstring), ``Γ_k Λ̂⁻¹ w = diag(γ) w`` in the rate form. ``mu`` (the measured task
    coordinates) is the observers' common interface's; this law does not read it.
    """
    for a in range(m):
        w[a] = F[a] + tau_hat[a] - N_mu[a]
    c = p[0, COUPLING]
    mode = p[0, FORM]
    if mode != DIAGONAL:
        _schedule(p, x, Lam, J, Y, m, nv)
    if mode == RATE:
        for a in range(m):
            t = tau_hat[a]
            for b in range(m):
                t -= x[a, G_ROW + b] * mu_dot[b]
            x[a, UPS] = upsilon_step(t, p[a, GAMMA], c, w[a], ds[a], s[a], Tc)  # Γ_k Λ̂⁻¹ w = γ w
        return
    if mode == DIAGONAL and m == 2:  # Λ̂⁻¹ w by the planar kernel's closed-form inverse: its Table 1
        det = Lam[0, 0] * Lam[1, 1] - Lam[0, 1] * Lam[1, 0]
        iw0 = (Lam[1, 1] * w[0] - Lam[0, 1] * w[1]) / det
        iw1 = (-Lam[1, 0] * w[0] + Lam[0, 0] * w[1]) / det
        x[0, UPS] = upsilon_step(x[0, UPS], p[0, GAMMA], c, iw0, ds[0], s[0], Tc)
        x[1, UPS] = upsilon_step(x[1, UPS], p[1, GAMMA], c, iw1, ds[1], s[1], Tc)
        return
    solve_task(J, Y, w, m, nv, y)  # w ← Λ̂⁻¹ w = J M̂⁻¹ Jᵀ w
    for a in range(m):
        iw = w[a]
        if mode == SCHEDULED:
            ga = x[a, G_ROW + a]
            x[a, UPS] = upsilon_step(tau_hat[a] - ga * mu_dot[a], ga, c, iw, ds[a], s[a], Tc)
        else:
            x[a, UPS] = upsilon_step(x[a, UPS], p[a, GAMMA], c, iw, ds[a], s[a], Tc)
