"""Thrust allocation: exact when unsaturated, within the limits when not.

The bounded solver is checked against an outside oracle, SciPy's bounded-variable least squares.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.optimize import lsq_linear

from uvms.model.thrusters import Allocation, box_least_squares, lag_factors, lag_step
from uvms.models import ModelError, preset

SPEC = preset("bluerov2-heavy")


def demands(scale: float, count: int = 100, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(count, 6)) * scale


def reachable(count: int = 100, seed: int = 0) -> np.ndarray:
    """Wrenches of thrusts well inside the limits (±10 N): what the thrusters can surely give."""
    T = np.random.default_rng(seed).uniform(-10.0, 10.0, size=(count, 8))
    return T @ SPEC.allocation_matrix().T


@pytest.mark.parametrize("method", ["pseudo-inverse", "bounded"])
def test_unsaturated_wrench_is_met_exactly(method: str) -> None:
    alloc = Allocation.of(SPEC, method=method)
    for tau in reachable():
        T = alloc.thrusts(tau)
        assert np.all((alloc.lower < T) & (alloc.upper > T))
        assert np.allclose(alloc.wrench(T), tau, rtol=0.0, atol=1e-9)


def test_pseudo_inverse_is_the_least_weighted_norm_solution() -> None:
    w = np.array([1.0, 2.0, 3.0, 4.0, 1.0, 1.0, 5.0, 0.5])
    alloc = Allocation.of(SPEC, weights=w)
    N = null_space(alloc.B)
    rng = np.random.default_rng(3)
    for tau in reachable(20):
        T = alloc.thrusts(tau)
        assert np.allclose(alloc.wrench(T), tau, atol=1e-9)
        cost = T @ (w * T)
        for _ in range(10):
            other = T + N @ rng.normal(size=N.shape[1])
            assert np.allclose(alloc.wrench(other), tau, atol=1e-9)
            assert other @ (w * other) > cost


@pytest.mark.parametrize("method", ["pseudo-inverse", "bounded"])
def test_saturated_thrusts_stay_within_their_limits(method: str) -> None:
    alloc = Allocation.of(SPEC, method=method)
    for tau in demands(300.0):
        T = alloc.thrusts(tau)
        assert np.all(alloc.lower <= T)
        assert np.all(alloc.upper >= T)


def test_bounded_allocation_beats_clipping_and_matches_bvls() -> None:
    clip = Allocation.of(SPEC)
    bounded = Allocation.of(SPEC, method="bounded")
    gains = []
    for tau in demands(60.0, 200, seed=7):
        T_clip, T_box = clip.thrusts(tau), bounded.thrusts(tau)
        r_clip = np.linalg.norm(clip.wrench(T_clip) - tau)
        r_box = np.linalg.norm(bounded.wrench(T_box) - tau)
        oracle = lsq_linear(bounded.B, tau, bounds=(bounded.lower, bounded.upper), method="bvls", tol=1e-14)
        r_oracle = np.linalg.norm(bounded.B @ oracle.x - tau)
        assert r_box <= r_clip + 1e-9
        assert r_box == pytest.approx(r_oracle, rel=1e-6, abs=1e-6)  # ε's trade: < 1e-6 N
        gains.append(r_clip - r_box)
    # Saturated demands: the bounded solution is strictly closer in most of them.
    assert np.mean(np.array(gains) > 1e-6) > 0.5


def test_box_least_squares_meets_the_kkt_conditions() -> None:
    rng = np.random.default_rng(11)
    for n in (1, 3, 8):
        A = rng.normal(size=(n + 2, n))
        H = A.T @ A + 1e-3 * np.eye(n)
        c = rng.normal(size=n) * 5
        lo, hi = -np.ones(n), np.ones(n) * 0.5
        x = np.zeros(n)
        work = np.empty(n), np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros((n, n)), np.empty(n)
        assert box_least_squares(H, c, lo, hi, x, *work, 100) > 0
        g = H @ x - c
        assert np.all(lo <= x)
        assert np.all(x <= hi)
        inside = (x > lo) & (x < hi)
        assert np.allclose(g[inside], 0.0, atol=1e-10)
        assert np.all(g[x <= lo] >= -1e-10)
        assert np.all(g[x >= hi] <= 1e-10)


def test_first_order_lag_follows_the_exponential() -> None:
    tc = np.array([0.0, 0.0287, 0.5])
    dt, steps = 1e-3, 200
    decay = lag_factors(tc, dt)
    T, cmd = np.zeros(3), np.array([10.0, 10.0, -4.0])
    for _ in range(steps):
        lag_step(T, cmd, decay)
    t = dt * steps
    expect = cmd * np.array([1.0, 1.0 - np.exp(-t / 0.0287), 1.0 - np.exp(-t / 0.5)])
    assert np.allclose(T, expect, rtol=1e-12, atol=0.0)


def test_bad_allocation_input() -> None:
    with pytest.raises(ValueError, match=r"allocation method = 'qp': must be one of pseudo-inverse, bounded"):
        Allocation.of(SPEC, method="qp")
    with pytest.raises(ValueError, match=r"thruster weights = \[1.0\]: must be 8 positive numbers"):
        Allocation.of(SPEC, weights=[1.0])
    with pytest.raises(ModelError, match=r"model 'alpha5-fixed': has no thrusters"):
        Allocation.of(preset("alpha5-fixed"))
    with pytest.raises(ValueError, match=r"tau = .*must be 6 finite numbers \(surge, sway"):
        Allocation.of(SPEC).thrusts([1.0, 2.0])
