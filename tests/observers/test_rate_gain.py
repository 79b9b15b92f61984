"""The observer's gains that move with the posture, on the pose task (m = 6), against closed forms.

With the model exact and the task force held over each control period, the estimation error of a
constant disturbance obeys ``τ̃_{k+1} = (I − T_c Γ_k Λ̂_k⁻¹) τ̃_k``: in the rate form
(``Γ = diag(γ) Λ̂``) exactly ``(I − T_c diag(γ)) τ̃_k`` whatever Λ̂ does; in the scheduled form
(``Γ = diag(γ_a / (Λ̂⁻¹)_aa)``) ``T_c Γ Λ̂⁻¹`` has the diagonal ``γ T_c`` and eigenvalues in
``(0, m max γ T_c]``; in the diagonal form (a constant Γ) explicit Euler stays bounded only while
the eigenvalues of ``T_c Γ Λ̂⁻¹`` stay below 2. On the BlueROV2 Heavy's pose
task they do not: the posture the helix drives the arm to (joint 1 and the wrist wound by about
1 rad) raises the roll row's ``(Λ̂⁻¹)_33`` from 2 to over 100 (kg m²)⁻¹ (docs/spatial.md, "The
observer on the pose task").
"""

from __future__ import annotations

import numpy as np
import pytest

from uvms.model.multibody.system import Multibody
from uvms.observers import do as sob
from uvms.observers.base import OBS_GAIN_SLOTS, OBS_STATE_SLOTS
from uvms.observers.task import MAX_AXES
from uvms.scenario.general import (
    SPATIAL_OBSERVER_GAMMA,
    SPATIAL_OBSERVER_GAMMA_ORIENTATION,
    spatial,
)

TC = 0.01
M = 6
Q0 = np.array([0.402, 0.0, 0.738, 1.0, 0.0, 0.0, 0.0, 0.0, -0.5, -0.5, 0.0])
"""The scenario's initial state: vehicle at its station, level, the arm at its posture."""
D = np.array([3.0, -2.0, 1.5, 0.3, -0.2, 0.004])
"""A constant task-space disturbance [N, N, N, N m, N m, N m]."""


def _postures(n: int) -> list[np.ndarray]:
    """Joint 1 and the wrist wound together from 0 to −1 rad over n samples, as the helix does."""
    out = []
    for k in range(n):
        q = Q0.copy()
        q[7] = q[10] = -min(1.0, 2.0 * k / n)
        out.append(q)
    return out


@pytest.fixture(scope="module")
def pose_task() -> list[tuple[np.ndarray, np.ndarray]]:
    """``(Λ̂, N̂_μ)`` of the pose task along :func:`_postures` (the model exact: Λ = Λ̂)."""
    mb = Multibody(spatial(task_dim=6).spec())
    v = np.zeros(10)
    return [(ts.Lambda, ts.N_mu) for ts in (mb.task_space(q, v, "end_effector", m=M) for q in _postures(200))]


def _records(mode: int, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The observer's settings (``mode``, γ per axis, coupling on) and a zero state, in its slots."""
    g = np.zeros((MAX_AXES, OBS_GAIN_SLOTS))
    g[:, sob.FORM] = mode
    g[:M, sob.GAMMA] = gamma
    g[:, sob.COUPLING] = 1.0
    return g, np.zeros((MAX_AXES, OBS_STATE_SLOTS))


def _run(mode: int, gamma: np.ndarray, task: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """The observer against a plant that is its model plus ``D``: τ̃_k = D − τ̂_k per sample.

    Each period the controller asks for an arbitrary task acceleration ``a_k`` and applies
    ``F = Λ̂ a + N̂ − τ̂`` (17), held over the period; the plant's task velocity moves by
    ``T_c Λ⁻¹ (F + D − N)``. ``s = 0``: the coupling term is idle.
    """
    rng = np.random.default_rng(7)
    g, st = _records(mode, gamma)
    nv = 10
    zeros = np.zeros(M)
    mu_dot = rng.normal(size=M) * 0.1
    tau_hat = np.zeros(M)
    errors = []
    for k, (Lam, N) in enumerate(task):
        J = np.eye(M, nv)  # Λ̂⁻¹ = J M̂⁻¹ Jᵀ with J = [I 0] and M̂⁻¹'s leading block Λ̂⁻¹
        Y = np.vstack([np.linalg.inv(Lam), np.zeros((nv - M, M))])
        if k == 0:
            sob.init(g, st, TC, zeros, mu_dot, M, Lam, J, Y, nv)
        sob.estimate(g, st, zeros, mu_dot, M, Lam, tau_hat)
        errors.append(D - tau_hat)
        a = rng.normal(size=M)
        F = Lam @ a + N - tau_hat
        sob.step(
            g, st, TC, F, tau_hat, N, Lam, J, Y, zeros, mu_dot, zeros, zeros, M, nv, np.zeros(M), np.zeros(nv)
        )
        mu_dot = mu_dot + TC * np.linalg.solve(Lam, F + D - N)
    return np.array(errors)


def test_the_rate_form_recovers_a_constant_disturbance_at_its_designed_rate(pose_task) -> None:
    gamma = np.array([5.0, 5.0, 5.0, 2.0, 8.0, 20.0])  # per axis [1/s]
    err = _run(sob.RATE, gamma, pose_task)
    k = np.arange(len(pose_task))[:, None]
    want = D * (1.0 - gamma * TC) ** k  # τ̃_0 = D: τ̂(0) = 0
    np.testing.assert_allclose(err, want, rtol=0, atol=1e-9 * np.abs(D).max())
    assert np.all(np.abs(err[-1]) < 0.2 * np.abs(D))  # it did converge over the 2 s


def test_the_diagonal_form_breaks_explicit_eulers_bound_on_the_pose_task(pose_task) -> None:
    """The cause of the still-water divergence: the diagonal Γ breaks Euler's bound as the arm winds.

    A constant Γ that suits the initial posture (T_c Γ Λ̂⁻¹ ≈ 0.1 at most) exceeds 2 at the wound
    posture, and the error grows.
    """
    gamma = np.array([*SPATIAL_OBSERVER_GAMMA, *SPATIAL_OBSERVER_GAMMA_ORIENTATION])
    first = np.abs(np.linalg.eigvals(TC * np.diag(gamma) @ np.linalg.inv(pose_task[0][0]))).max()
    last = np.abs(np.linalg.eigvals(TC * np.diag(gamma) @ np.linalg.inv(pose_task[-1][0]))).max()
    assert first < 0.2
    assert last > 2.0
    err = _run(sob.DIAGONAL, gamma, pose_task)
    assert np.linalg.norm(err[-1]) > 1e3 * np.linalg.norm(D)


@pytest.mark.parametrize("mode", [sob.RATE, sob.SCHEDULED])
def test_a_posture_gain_step_is_eq_20_with_the_gain_of_the_sample(mode: int) -> None:
    """One step against NumPy (``Λ̂⁻¹ w`` by a solve), and the first estimate zero.

    ``Υ = τ̂ − Γ μ̇ − T_c (Γ Λ̂⁻¹ w + c (∂s/∂ė) ∘ s)`` with ``Γ = diag(γ) Λ̂`` (rate) or
    ``diag(γ_a / (Λ̂⁻¹)_aa)`` (scheduled); the next estimate is ``Υ + Γ μ̇_next``.
    """
    rng = np.random.default_rng(3)
    A = rng.normal(size=(M, M))
    Lam = A @ A.T + np.eye(M)
    Li = np.linalg.inv(Lam)
    gamma = rng.uniform(1.0, 10.0, M)
    mu0, mu1 = rng.normal(size=M), rng.normal(size=M)
    F, N = rng.normal(size=M) * 5, rng.normal(size=M)
    s, ds = rng.normal(size=M), rng.uniform(0.1, 2.0, M)
    g, st = _records(mode, gamma)
    J, Y = np.eye(M, 10), np.vstack([Li, np.zeros((4, M))])  # J M̂⁻¹ Jᵀ = Λ̂⁻¹
    sob.init(g, st, TC, mu0, mu0, M, Lam, J, Y, 10)
    tau = np.ones(M)
    sob.estimate(g, st, mu0, mu0, M, Lam, tau)
    np.testing.assert_allclose(tau, 0.0, atol=1e-12)
    tau = rng.normal(size=M)  # an estimate from earlier steps
    G = np.diag(gamma) @ Lam if mode == sob.RATE else np.diag(gamma / np.diag(Li))
    sob.step(g, st, TC, F, tau, N, Lam, J, Y, mu0, mu0, s, ds, M, 10, np.zeros(M), np.zeros(10))
    want = tau - G @ mu0 - TC * (G @ np.linalg.solve(Lam, F + tau - N) + ds * s)
    np.testing.assert_allclose(st[:M, sob.UPS], want, rtol=1e-10, atol=1e-10)
    out = np.zeros(M)
    sob.estimate(g, st, mu1, mu1, M, Lam, out)
    np.testing.assert_allclose(out, want + G @ mu1, rtol=1e-10, atol=1e-10)


def test_the_scheduled_form_keeps_eulers_bound_at_every_posture(pose_task) -> None:
    """The scheduled form's ``T_c Γ_k Λ̂_k⁻¹`` stays within Euler's bound along the wound postures.

    Its diagonal is ``γ T_c`` and its eigenvalues lie in ``(0, m γ T_c]`` at each sample; the error
    of a constant disturbance contracts.
    """
    gamma = np.full(M, 5.0)
    for Lam, _ in pose_task:
        Li = np.linalg.inv(Lam)
        A = TC * np.diag(gamma / np.diag(Li)) @ Li
        np.testing.assert_allclose(np.diag(A), gamma * TC, rtol=1e-9)
        ev = np.linalg.eigvals(A)
        assert np.all(ev.real > 0)
        assert np.abs(ev).max() <= M * 5.0 * TC * (1 + 1e-9)
    err = _run(sob.SCHEDULED, gamma, pose_task)
    norms = np.linalg.norm(err, axis=1)
    assert norms[-1] < 0.5 * norms[0]
    assert np.all(norms <= norms[0] * (1 + 1e-9))
