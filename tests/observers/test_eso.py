"""The extended-state observer (:mod:`uvms.observers.eso`) against its closed forms.

With the task force held over each control period and the disturbance per unit of task inertia
``f`` constant, the extended plant ``(μ, μ̇, f)`` is sampled exactly by ``Φ = e^{A T_c}``, and the
observer's error obeys ``ε_{k+1} = (Φ − l C) ε_k`` exactly: its three poles at ``e^{−ω_o T_c}``
(Gao 2003's ``s = −ω_o`` mapped by sampling; module docstring).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms.observers import eso
from uvms.observers.base import OBS_GAIN_SLOTS, OBS_STATE_SLOTS
from uvms.observers.task import MAX_AXES

TC = 0.01
M = 3


def _phi(Tc: float) -> np.ndarray:
    return np.array([[1.0, Tc, 0.5 * Tc * Tc], [0.0, 1.0, Tc], [0.0, 0.0, 1.0]])


def _error_matrix(omega: float, Tc: float) -> np.ndarray:
    l1, l2, l3 = eso.discrete_gains(omega, Tc)
    return _phi(Tc) - np.outer([l1, l2, l3], [1.0, 0.0, 0.0])


@pytest.mark.parametrize(("omega", "Tc"), [(20.0, 1e-3), (20.0, 1e-2), (150.0, 1e-2), (3.0, 0.1)])
def test_the_discrete_gains_put_the_three_poles_at_exp_minus_omega_tc(omega: float, Tc: float) -> None:
    beta = math.exp(-omega * Tc)
    np.testing.assert_allclose(np.poly(_error_matrix(omega, Tc)), np.poly([beta] * 3), rtol=0, atol=1e-12)
    # To first order in ω_o T_c they are Gao's continuous gains (3ω, 3ω², ω³) by Euler.
    small = 1e-4 / omega
    l1, l2, l3 = eso.discrete_gains(omega, small)
    np.testing.assert_allclose((l1, l2, l3), small * np.array([3 * omega, 3 * omega**2, omega**3]), rtol=1e-3)


def _run(omega: np.ndarray, f: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The observer on an exact plant ``μ̈ = Λ̂⁻¹ (F − N̂) + f``, ``F = Λ̂ a + N̂ − τ̂`` held over each period.

    Returns the error ``(μ − μ̂, μ̇ − μ̂̇, f − f̂)`` per sample (n × M × 3), ``Λ̂`` and the last ``τ̂``.
    """
    rng = np.random.default_rng(5)
    A = rng.normal(size=(M, M))
    Lam = A @ A.T + np.eye(M)  # Λ̂ [kg], SPD
    nv = 5
    J = np.eye(M, nv)
    Y = np.vstack([np.linalg.inv(Lam), np.zeros((nv - M, M))])  # J M̂⁻¹ Jᵀ = Λ̂⁻¹
    N = rng.normal(size=M)
    c = np.zeros((MAX_AXES, OBS_GAIN_SLOTS))
    c[:M, eso.OMEGA] = omega
    st = np.zeros((MAX_AXES, OBS_STATE_SLOTS))
    mu, mu_dot = rng.normal(size=M), rng.normal(size=M)
    tau_hat = np.zeros(M)
    zeros = np.zeros(M)
    errors = []
    for k in range(n):
        if k == 0:
            eso.init(c, st, TC, mu, mu_dot, M, Lam, J, Y, nv)
        eso.estimate(c, st, mu, mu_dot, M, Lam, tau_hat)
        x = st[:M, eso.X_HAT :]
        errors.append(np.stack([mu - x[:, 0], mu_dot - x[:, 1], f - x[:, 2]], axis=1))
        F = Lam @ rng.normal(size=M) + N - tau_hat  # (17), an arbitrary commanded acceleration
        eso.step(
            c, st, TC, F, tau_hat, N, Lam, J, Y, mu, mu_dot, zeros, zeros, M, nv, np.zeros(M), np.zeros(nv)
        )
        acc = np.linalg.solve(Lam, F - N) + f
        mu = mu + TC * mu_dot + 0.5 * TC * TC * acc
        mu_dot = mu_dot + TC * acc
    return np.array(errors), Lam, tau_hat


def test_the_error_of_a_constant_disturbance_is_the_closed_form_and_decays_at_its_poles() -> None:
    omega = np.array([5.0, 20.0, 60.0])  # per axis [rad/s]
    f = np.array([0.3, -0.8, 0.05])  # [m/s²]
    n = 300
    err, Lam, tau_hat = _run(omega, f, n)
    for a in range(M):
        P = _error_matrix(omega[a], TC)
        want = np.array([np.linalg.matrix_power(P, k) @ np.array([0.0, 0.0, f[a]]) for k in range(n)])
        np.testing.assert_allclose(err[:, a], want, rtol=0, atol=1e-9)
        # A triple pole at β: ε_k = (polynomial of degree 2 in k) β^k, so ε_k / β^k fits a parabola.
        beta = math.exp(-omega[a] * TC)
        k = np.arange(int(8.0 / (omega[a] * TC)))  # while β^k > 3e-4: no rounding blown up by 1/β^k
        scaled = err[k, a, 2] / beta**k
        fit = np.polynomial.polynomial.polyfit(k, scaled, 2)
        np.testing.assert_allclose(np.polynomial.polynomial.polyval(k, fit), scaled, rtol=1e-6, atol=1e-9)
    assert np.all(np.abs(err[-1, :, 2]) < 1e-3 * np.abs(f))  # f̂ → f
    np.testing.assert_allclose(tau_hat, Lam @ f, rtol=1e-3)  # τ̂_dis = Λ̂ f̂ → Λ̂ f


def test_explicit_euler_would_not_be_the_closed_form() -> None:
    """The oracle has teeth: Euler's poles ``1 − ω_o T_c`` differ from ``e^{−ω_o T_c}`` at ω_o T_c = 0.6."""
    omega = np.full(M, 60.0)
    err, _, _ = _run(omega, np.array([0.3, -0.8, 0.05]), 40)
    euler = np.eye(3) + TC * np.array([[-3 * 60.0, 1, 0], [-3 * 60.0**2, 0, 1], [-(60.0**3), 0, 0]])
    want = np.array([np.linalg.matrix_power(euler, k) @ np.array([0.0, 0.0, 0.3]) for k in range(40)])
    assert np.abs(err[:, 0] - want).max() > 1e-3


def test_a_bandwidth_at_or_above_nyquist_is_refused_in_one_line() -> None:
    eso.check_bandwidth([10.0, 314.0], 0.01)
    with pytest.raises(ValueError, match=r"^observer_bandwidth\[1\] = 314\.159 rad/s: must be below") as e:
        eso.check_bandwidth([10.0, math.pi / 0.01], 0.01)
    assert "\n" not in str(e.value)
    assert "pi/control_period = 314.159 rad/s" in str(e.value)
