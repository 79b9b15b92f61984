"""The disturbance observer (eq. 19-20) recovers a constant lumped disturbance."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.linalg import expm

from uvms import PlanarUVMS
from uvms.controllers import GainWarning
from uvms.observers import DOGains, observer_gains_type
from uvms.scenario import NullSpace, Trajectory, planar_paper
from uvms.simulation.closed_loop import simulate

DISTURBANCE = (8.0, 6.0, 0.0, 0.0, 0.0)


def _hold_still(label: str, gamma: float = 200.0, coupling: bool = True):  # type: ignore[no-untyped-def]
    """Hold a fixed point against a constant force, exact model, no noise.

    A stiff null-space posture term keeps the self-motion from drifting, so that the configuration,
    and with it the lumped task-space disturbance J̄ᵀ τ_ext, settles to a constant.
    """
    scenario = planar_paper(
        noise="off",
        uncertainty=0.0,
        current=(0.0, 0.0),
        disturbance=DISTURBANCE,
        trajectory=Trajectory("paper", {"A": 0.0, "B": 0.0}),
        duration=10.0,
        log_period=0.001,
        null_space=NullSpace(
            stiffness=(400.0, 400.0, 50.0, 20.0, 20.0), damping=(300.0, 300.0, 50.0, 10.0, 10.0)
        ),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        obs = DOGains(Gamma=gamma, coupling=coupling) if label.endswith("+do") else None
        return scenario, simulate(scenario, label, observer_gains=obs)


def _columns(result, *names):  # type: ignore[no-untyped-def]
    return np.column_stack([result.column(n) for n in names])


def test_observer_recovers_a_constant_disturbance() -> None:
    scenario, result = _hold_still("nftsmc+do")
    tau_hat = _columns(result, "tau_dis_hat_x", "tau_dis_hat_y")
    tau_dis = _columns(result, "tau_dis_x", "tau_dis_y")
    last_second = result.t >= result.t[-1] - 1.0
    assert np.ptp(tau_dis[last_second], axis=0).max() < 1e-3 * np.abs(tau_dis[-1]).max()  # constant by now
    # The lumped disturbance is the task-space image of the constant force: J̄ᵀ τ_ext (exact model).
    ts = PlanarUVMS(scenario.params).task_space(result.q[-1], np.zeros(5))
    np.testing.assert_allclose(tau_dis[-1], ts.J_bar.T @ np.array(DISTURBANCE), rtol=1e-3)
    np.testing.assert_allclose(tau_hat[-1], tau_dis[-1], rtol=1e-3)
    assert tau_hat[0].tolist() == [0.0, 0.0]  # Υ(0) = −Γ μ̇(0)
    assert np.abs(result.error[-1]).max() < 1e-5


def test_observer_converges_at_its_designed_rate() -> None:
    """Without the coupling term, dτ̂/dt = Γ Λ⁻¹ (τ_dis − τ̂): τ̂(t) = (I − exp(−Γ Λ⁻¹ t)) τ_dis."""
    gamma = 200.0
    scenario, result = _hold_still("nftsmc+do", gamma=gamma, coupling=False)
    tau_hat = _columns(result, "tau_dis_hat_x", "tau_dis_hat_y")
    tau_dis0 = _columns(result, "tau_dis_x", "tau_dis_y")[0]
    lam = PlanarUVMS(scenario.params).task_space(result.q[0], np.zeros(5)).Lambda
    rate = gamma * np.linalg.inv(lam)
    slowest = 1.0 / np.linalg.eigvals(rate).real.min()
    for t in (0.2 * slowest, 0.5 * slowest, slowest, 2.0 * slowest):
        i = round(t / 1e-3)
        predicted = (np.eye(2) - expm(-rate * result.t[i])) @ tau_dis0
        np.testing.assert_allclose(tau_hat[i], predicted, atol=0.02 * np.abs(tau_dis0).max())


def test_without_observer_the_error_stays() -> None:
    _, with_do = _hold_still("nftsmc+do")
    _, without = _hold_still("nftsmc")
    assert np.abs(without.error[-1]).max() > 100 * np.abs(with_do.error[-1]).max()


def test_unknown_observer_lists_the_known_ones() -> None:
    with pytest.raises(ValueError, match="unknown observer 'kalman'; known: none, do, eso"):
        observer_gains_type("kalman")
    with pytest.raises(ValueError, match=r"DOGains\.Gamma = -1"):
        DOGains(Gamma=-1.0)
