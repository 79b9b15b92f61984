"""The observer's law (eq. 19-20) as compiled functions, and one law for the planar and spatial loops.

Oracles: eq. 20 by explicit Euler written out with NumPy (``Λ̂⁻¹ w`` by ``np.linalg.solve``), and
the spatial observer (:mod:`uvms.observers.do`, ``Λ̂⁻¹ w = J M̂⁻¹ Jᵀ w``) against the planar
one (:mod:`uvms.observers.disturbance`, the closed-form 2 × 2 inverse) on the same task.
"""

from __future__ import annotations

import numpy as np
import pytest

from uvms.observers import DOGains
from uvms.observers import disturbance as dob
from uvms.observers import do as sob
from uvms.observers.base import OBS_GAIN_SLOTS, OBS_STATE_SLOTS
from uvms.observers.task import MAX_AXES

TC = 0.01


def _case(seed: int, nv: int = 5) -> dict[str, np.ndarray]:
    """A random task: M̂ (nv × nv, SPD), J (2 × nv), and the signals of one control period."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(nv, nv))
    M = A @ A.T + nv * np.eye(nv)
    J = rng.normal(size=(2, nv))
    Y = np.linalg.solve(M, J.T)  # M̂⁻¹ Jᵀ
    Lam = np.linalg.inv(J @ Y)  # Λ̂ = (J M̂⁻¹ Jᵀ)⁻¹
    return {
        "M": M,
        "J": J,
        "Y": Y,
        "Lam": Lam,
        "gamma": rng.uniform(50.0, 400.0, 2),
        "ups": rng.normal(size=2) * 10.0,
        "mu_dot": rng.normal(size=2),
        "F": rng.normal(size=2) * 50.0,
        "N": rng.normal(size=2) * 20.0,
        "s": rng.normal(size=2),
        "ds": rng.uniform(0.1, 3.0, 2),
    }


def _pair(a: np.ndarray) -> tuple[float, float]:
    return (float(a[0]), float(a[1]))


def _planar_step(
    c: dict[str, np.ndarray], g: dob.Gains, tau_hat: tuple[float, float], F: np.ndarray
) -> tuple[float, float]:
    """One step of the planar observer from the case's Υ, under the force ``F``."""
    return dob.step(
        g, _pair(c["ups"]), TC, _pair(F), tau_hat, c["N"], c["Lam"].ravel(), _pair(c["s"]), _pair(c["ds"])
    )


@pytest.mark.parametrize("coupling", [0.0, 1.0])
@pytest.mark.parametrize("seed", range(5))
def test_the_planar_step_is_eq_20_by_explicit_euler(seed: int, coupling: float) -> None:
    c = _case(seed)
    g = (c["gamma"][0], c["gamma"][1], coupling)
    tau_hat = dob.estimate(g, _pair(c["ups"]), _pair(c["mu_dot"]))
    np.testing.assert_array_equal(tau_hat, c["ups"] + c["gamma"] * c["mu_dot"])  # (19)
    got = _planar_step(c, g, tau_hat, c["F"])
    w = c["F"] + np.array(tau_hat) - c["N"]
    want = c["ups"] + TC * (-c["gamma"] * np.linalg.solve(c["Lam"], w) - coupling * c["ds"] * c["s"])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    if coupling == 0.0:  # the coupling term is there only when asked for
        with_it = _planar_step(c, (*g[:2], 1.0), tau_hat, c["F"])
        np.testing.assert_allclose(np.subtract(with_it, got), -TC * c["ds"] * c["s"], rtol=1e-9)


def test_the_first_estimate_is_zero() -> None:
    c = _case(0)
    g = (c["gamma"][0], c["gamma"][1], 1.0)
    ups = dob.init(g, _pair(c["mu_dot"]))
    assert dob.estimate(g, ups, _pair(c["mu_dot"])) == (0.0, 0.0)  # Υ(0) = −Γ μ̇(0), exactly


def test_the_gains_read_from_the_kernel_record_by_name() -> None:
    rec = np.zeros(1, dob.CONFIG)[0]
    DOGains(Gamma=(120.0, 340.0), coupling=False).fill(rec)
    assert rec["on"] == 1
    assert dob.gains_of(rec) == (120.0, 340.0, 0.0)


@pytest.mark.parametrize("seed", range(5))
def test_the_planar_and_spatial_observers_run_one_law(seed: int) -> None:
    """Υ, τ̂ and one step of the spatial observer on a 2-axis task equal the planar observer's."""
    c = _case(seed)
    nv = c["J"].shape[1]
    g_sp = np.zeros((MAX_AXES, OBS_GAIN_SLOTS))
    g_sp[:2, sob.GAMMA] = c["gamma"]
    g_sp[:, sob.COUPLING] = 1.0
    g_sp[:, sob.FORM] = sob.DIAGONAL
    st = np.zeros((MAX_AXES, OBS_STATE_SLOTS))
    g = (c["gamma"][0], c["gamma"][1], 1.0)

    sob.init(g_sp, st, TC, c["mu_dot"], c["mu_dot"], 2, c["Lam"], c["J"], c["Y"], nv)
    np.testing.assert_array_equal(st[:2, sob.UPS], dob.init(g, _pair(c["mu_dot"])))
    st[:2, sob.UPS] = c["ups"]
    tau_sp = np.zeros(2)
    sob.estimate(g_sp, st, c["mu_dot"], c["mu_dot"], 2, c["Lam"], tau_sp)
    tau_pl = dob.estimate(g, _pair(c["ups"]), _pair(c["mu_dot"]))
    np.testing.assert_array_equal(tau_sp, tau_pl)

    F = c["F"] - tau_sp  # (17): the force applied
    sob.step(
        g_sp, st, TC, F, tau_sp, c["N"], c["Lam"], c["J"], c["Y"], c["mu_dot"], c["mu_dot"], c["s"], c["ds"],
        2, nv, np.zeros(2), np.zeros(nv),
    )  # fmt: skip
    planar = _planar_step(c, g, tau_pl, F)
    # The two differ only in how Λ̂⁻¹ w is formed (J M̂⁻¹ Jᵀ w against the 2 × 2 inverse): rounding.
    np.testing.assert_allclose(st[:2, sob.UPS], planar, rtol=1e-11, atol=1e-11)
    assert not np.allclose(planar, c["ups"], rtol=1e-3)  # the step moved Υ: the check has teeth
