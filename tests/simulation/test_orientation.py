"""The pose task's orientation error against closed forms and finite differences."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms.model.spatial import axis_rotation, quat_rotation
from uvms.simulation.orientation import (
    orientation_error,
    orientation_error_rate,
    quat_mul,
    rotation_angle,
    rotation_quaternion,
    rpy_quaternion,
)

RNG = np.random.default_rng(7)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _random_quat() -> tuple[float, float, float, float]:
    q = _unit(RNG.normal(size=4))
    return tuple(float(x) for x in q)  # type: ignore[return-value]


def _axis_quat(n: np.ndarray, theta: float) -> tuple[float, float, float, float]:
    s = math.sin(theta / 2)
    return (math.cos(theta / 2), s * n[0], s * n[1], s * n[2])


def _R(q: tuple[float, float, float, float]) -> np.ndarray:
    return np.array(quat_rotation(*q)).reshape(3, 3)


def test_the_error_is_zero_at_the_desired_orientation_whatever_its_sign() -> None:
    for _ in range(20):
        q = _random_quat()
        for sign in (1.0, -1.0):
            e0, e1, e2, eta = orientation_error(*q, *(sign * x for x in q))
            np.testing.assert_allclose([e0, e1, e2], 0.0, atol=1e-15)
            assert eta == pytest.approx(1.0, abs=1e-15)


@pytest.mark.parametrize("theta", [1e-6, 0.3, 1.0, 2.5, math.pi - 1e-9, math.pi])
def test_a_turn_by_theta_about_n_gives_2_sin_half_theta_n(theta: float) -> None:
    """``R_d = Rot(n, θ) R`` (earth frame): ``e_o = 2 sin(θ/2) n``, finite and of norm 2 at θ = π."""
    for _ in range(10):
        n = _unit(RNG.normal(size=3))
        q = _random_quat()
        qd = quat_mul(*_axis_quat(n, theta), *q)
        # built from rotation matrices too, so that the quaternions' signs are arbitrary
        qd_m = rotation_quaternion(np.array(axis_rotation(tuple(n), theta)).reshape(3, 3) @ _R(q))
        q_m = rotation_quaternion(_R(q))
        for a, b in ((qd, q), (qd_m, q_m)):
            e0, e1, e2, eta = orientation_error(*a, *b)
            e = np.array([e0, e1, e2])
            assert np.all(np.isfinite(e))
            if theta < math.pi:
                np.testing.assert_allclose(e, 2 * math.sin(theta / 2) * n, atol=1e-12)
            else:  # a half turn: either way is as short, the error is ±2 n, not zero
                assert abs(abs(float(e @ n)) - 2.0) < 1e-12
            assert eta == pytest.approx(abs(math.cos(theta / 2)), abs=1e-12)
            assert rotation_angle(e0, e1, e2, eta) == pytest.approx(theta, abs=1e-7)


def test_past_a_half_turn_the_error_points_the_short_way() -> None:
    n = np.array([0.0, 0.6, 0.8])
    q = (1.0, 0.0, 0.0, 0.0)
    for theta in (math.pi + 0.2, 1.5 * math.pi, 2 * math.pi - 0.1):
        e0, e1, e2, eta = orientation_error(*_axis_quat(n, theta), *q)
        short = 2 * math.pi - theta
        np.testing.assert_allclose([e0, e1, e2], -2 * math.sin(short / 2) * n, atol=1e-12)
        assert rotation_angle(e0, e1, e2, eta) == pytest.approx(short, abs=1e-12)
    # a full turn is no error (the unsigned vector part would say so only by luck of the sign)
    e0, e1, e2, _ = orientation_error(*_axis_quat(n, 2 * math.pi - 1e-3), *q)
    assert math.hypot(e0, e1, e2) < 1.1e-3


def test_the_error_is_the_rotation_vector_to_first_order() -> None:
    n = _unit(np.array([1.0, -2.0, 0.5]))
    q = _random_quat()
    for theta in (1e-2, 1e-3):
        e = np.array(orientation_error(*quat_mul(*_axis_quat(n, theta), *q), *q)[:3])
        assert np.linalg.norm(e - theta * n) < 0.05 * theta**3


def test_rotation_quaternion_inverts_quat_rotation_and_rpy_is_zyx() -> None:
    for _ in range(200):
        q = np.array(_random_quat())
        if RNG.uniform() < 0.3:  # near half turns, where the trace method fails
            q[0] = 1e-9 * RNG.normal()
            q /= np.linalg.norm(q)
        back = np.array(rotation_quaternion(_R(tuple(q))))
        np.testing.assert_allclose(back * np.sign(back @ q), q, atol=1e-12)
    roll, pitch, yaw = 0.3, -1.1, 2.4
    Rx = np.array(axis_rotation((1.0, 0.0, 0.0), roll)).reshape(3, 3)
    Ry = np.array(axis_rotation((0.0, 1.0, 0.0), pitch)).reshape(3, 3)
    Rz = np.array(axis_rotation((0.0, 0.0, 1.0), yaw)).reshape(3, 3)
    np.testing.assert_allclose(_R(rpy_quaternion(roll, pitch, yaw)), Rz @ Ry @ Rx, atol=1e-14)


def _exp(w: np.ndarray, t: float) -> tuple[float, float, float, float]:
    a = float(np.linalg.norm(w)) * t
    return _axis_quat(w / np.linalg.norm(w), a)


@pytest.mark.parametrize("w_d", [np.zeros(3), np.array([0.4, -0.3, 0.9])])
def test_the_error_rate_against_a_finite_difference_along_a_motion(w_d: np.ndarray) -> None:
    """Q(t) = exp(ω t) ⊗ Q0 and Q_d(t) = exp(ω_d t) ⊗ Q_d0 (earth-frame rates): ė_o by central differences."""
    w = np.array([-0.7, 0.5, 1.3])
    q0 = _random_quat()
    qd0 = quat_mul(*_axis_quat(_unit(np.array([0.2, 1.0, -0.4])), 2.0), *q0)  # 115° apart

    def err(t: float) -> tuple[np.ndarray, float]:
        q = quat_mul(*_exp(w, t), *q0)
        qd = quat_mul(*_exp(w_d, t), *qd0) if np.any(w_d) else qd0
        e0, e1, e2, eta = orientation_error(*qd, *q)
        return np.array([e0, e1, e2]), eta

    for t in (0.0, 0.4, 1.1):
        h = 1e-5
        fd = (err(t + h)[0] - err(t - h)[0]) / (2 * h)
        e, eta = err(t)
        rate = np.array(orientation_error_rate(tuple(e), eta, tuple(w_d), tuple(w)))
        np.testing.assert_allclose(rate, fd, rtol=0, atol=1e-8)
        assert np.linalg.norm(rate - (w_d - w)) > 0.1  # far from zero error it is not ω_d − ω
