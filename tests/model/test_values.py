"""The hot path's value forms: the 5 × 5 Cholesky and solve, and the frames handed around once."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import asymmetric_params, random_states
from uvms import PlanarUVMS
from uvms.model.dynamics import forward_dynamics_of
from uvms.model.kinematics import end_effector_of, frames_of, jacobian_dot_qdot_of, jacobian_of
from uvms.model.linalg import cho_solve5, cholesky5
from uvms.model.plant import plant, vec5
from uvms.simulation.rk4 import rk4_of

UPPER = [(i, j) for i in range(5) for j in range(i, 5)]


def test_cholesky5_factors_and_solves_against_numpy() -> None:
    rng = np.random.default_rng(5)
    for _ in range(20):
        A = rng.normal(size=(5, 5))
        M = A @ A.T + 0.1 * np.eye(5)
        b = rng.normal(size=5)
        ok, R = cholesky5(tuple(M[i, j] for i, j in UPPER))
        assert ok
        Rm = np.zeros((5, 5))
        for (i, j), r in zip(UPPER, R, strict=True):
            Rm[i, j] = 1.0 / r if i == j else r  # the diagonal is stored as reciprocals
        np.testing.assert_allclose(Rm.T @ Rm, M, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(cho_solve5(R, tuple(b)), np.linalg.solve(M, b), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("k", [0, 1, 2, 3, 4])
def test_cholesky5_refuses_a_matrix_that_is_not_positive_definite(k: int) -> None:
    M = np.eye(5)
    M[k, k] = -1.0
    ok, _ = cholesky5(tuple(M[i, j] for i, j in UPPER))
    assert not ok


def test_value_forms_match_the_model_methods() -> None:
    """The functions the kernel calls give what PlanarUVMS gives, from frames computed once."""
    model = PlanarUVMS(asymmetric_params())
    p = plant(model.packed)
    tau = np.array([3.0, -2.0, 1.0, 0.5, 0.2])
    for q, dq in random_states(7, 5):
        f = frames_of(p, vec5(q))
        np.testing.assert_array_equal(end_effector_of(p, vec5(q), f), model.end_effector(q))
        np.testing.assert_array_equal(np.reshape(jacobian_of(p, f), (2, 5)), model.jacobian(q))
        np.testing.assert_array_equal(jacobian_dot_qdot_of(p, f, vec5(dq)), model.jacobian_dot_qdot(q, dq))
        ok, ddq = forward_dynamics_of(p, f, vec5(dq), vec5(tau), 0.1, 0.2, (0.0,) * 5)
        assert ok
        np.testing.assert_array_equal(ddq, model.forward_dynamics(q, dq, tau, current=(0.1, 0.2)))


def test_rk4_of_is_fourth_order_and_returns_the_first_stage() -> None:
    """One step's error is O(dt⁵): one step of dt against two of dt/2 differs 32 times less per halving."""
    model = PlanarUVMS(asymmetric_params().rigid_body_only())
    p = plant(model.packed)
    q0 = np.array([0.0, 0.0, 0.2, 0.9, -1.3])
    dq0 = np.array([0.4, -0.3, 0.6, -1.0, 1.4])
    tau = (3.0, -2.0, 1.0, 0.5, 0.2)
    ext = (0.0, 0.0, 0.0, 0.0, 0.0)

    def advance(dt: float, n: int) -> np.ndarray:
        q, dq = vec5(q0), vec5(dq0)
        for k in range(n):
            ok, q1, dq1, a1 = rk4_of(p, q, dq, frames_of(p, q), tau, 0.0, 0.0, ext, dt)
            assert ok
            if k == 0:
                np.testing.assert_array_equal(a1, model.forward_dynamics(q0, dq0, tau))
            q, dq = q1, dq1
        return np.concatenate([q, dq])

    gaps = [np.abs(advance(dt, 1) - advance(dt / 2, 2)).max() for dt in (0.08, 0.04, 0.02)]
    orders = np.log2(np.array(gaps[:-1]) / np.array(gaps[1:]))
    np.testing.assert_allclose(orders, 5.0, atol=0.3)
