"""Structure of the model: symmetry, skew-symmetry, finite-difference Jacobians, task space."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import random_states
from uvms import PlanarUVMS


def fd_directional(f, q, v, eps=1e-6):  # type: ignore[no-untyped-def]
    """Central finite difference of ``f`` at ``q`` along ``v``."""
    return (f(q + eps * v) - f(q - eps * v)) / (2 * eps)


def test_mass_matrix_symmetric_positive_definite(model: PlanarUVMS) -> None:
    for q, _ in random_states(1, 20):
        M = model.mass_matrix(q)
        np.testing.assert_array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0.0


def test_mass_matrix_independent_of_vehicle_position(model: PlanarUVMS) -> None:
    q, _ = random_states(2, 1)[0]
    shifted = q + np.array([3.0, -7.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(model.mass_matrix(shifted), model.mass_matrix(q), rtol=1e-13, atol=1e-12)


def test_mdot_minus_2c_is_skew(model: PlanarUVMS) -> None:
    for q, dq in random_states(3):
        Mdot = fd_directional(model.mass_matrix, q, dq)
        S = Mdot - 2.0 * model.coriolis_matrix(q, dq)
        scale = np.abs(Mdot).max()
        np.testing.assert_allclose(S + S.T, 0.0, atol=1e-7 * scale)
        x = np.random.default_rng(0).normal(size=5)
        assert abs(x @ S @ x) < 1e-7 * scale * (x @ x)


def test_coriolis_matrix_is_christoffel(model: PlanarUVMS) -> None:
    """Christoffel symbols are symmetric in the velocity indices: C(q, a) b = C(q, b) a."""
    for (q, a), (_, b) in zip(random_states(4), random_states(5), strict=True):
        lhs = model.coriolis_matrix(q, a) @ b
        rhs = model.coriolis_matrix(q, b) @ a
        np.testing.assert_allclose(lhs, rhs, rtol=1e-12, atol=1e-12 * np.abs(lhs).max())


def test_coriolis_matrix_from_mass_matrix_derivatives(model: PlanarUVMS) -> None:
    """C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q̇_k with ∂M by finite differences."""
    for q, dq in random_states(6, 4):
        dM = np.array([fd_directional(model.mass_matrix, q, e) for e in np.eye(5)])  # dM[k] = ∂M/∂q_k
        C = 0.5 * (
            np.einsum("kij,k->ij", dM, dq) + np.einsum("jik,k->ij", dM, dq) - np.einsum("ijk,k->ij", dM, dq)
        )
        np.testing.assert_allclose(model.coriolis_matrix(q, dq), C, atol=1e-7 * np.abs(C).max())


def test_bias_is_coriolis_plus_damping_in_still_water(model: PlanarUVMS) -> None:
    for q, dq in random_states(7):
        n = model.bias_forces(q, dq)
        expected = model.coriolis_matrix(q, dq) @ dq + model.damping_forces(q, dq) + model.restoring_forces(q)
        np.testing.assert_allclose(n, expected, rtol=1e-12, atol=1e-12 * np.abs(n).max())


def test_damping_dissipates_in_still_water(model: PlanarUVMS) -> None:
    for q, dq in random_states(8, 30):
        assert dq @ model.damping_forces(q, dq) > 0.0


def test_damping_vanishes_when_moving_with_the_water(model: PlanarUVMS) -> None:
    current = np.array([0.3, -0.2])
    q, _ = random_states(9, 1)[0]
    dq = np.array([current[0], current[1], 0.0, 0.0, 0.0])
    np.testing.assert_allclose(model.damping_forces(q, dq, current), 0.0, atol=1e-15)
    assert np.abs(model.damping_forces(q, np.zeros(5), current)).max() > 1.0


def test_restoring_forces_are_zero_in_the_horizontal_plane(model: PlanarUVMS) -> None:
    for q, _ in random_states(10, 3):
        np.testing.assert_array_equal(model.restoring_forces(q), np.zeros(5))


def test_jacobian_against_finite_differences(model: PlanarUVMS) -> None:
    for q, _ in random_states(11):
        J_fd = np.column_stack([fd_directional(model.end_effector, q, e) for e in np.eye(5)])
        np.testing.assert_allclose(model.jacobian(q), J_fd, atol=1e-8)


def test_jacobian_dot_qdot_against_finite_differences(model: PlanarUVMS) -> None:
    for q, dq in random_states(12):
        expected = fd_directional(model.jacobian, q, dq) @ dq
        np.testing.assert_allclose(model.jacobian_dot_qdot(q, dq), expected, atol=1e-7)


def test_kinetic_energy_is_half_qdot_m_qdot(model: PlanarUVMS) -> None:
    for q, dq in random_states(13, 5):
        expected = 0.5 * dq @ model.mass_matrix(q) @ dq
        assert model.kinetic_energy(q, dq) == pytest.approx(expected, rel=1e-13)


def test_task_space_inertia_inverts_j_minv_jt(model: PlanarUVMS) -> None:
    for q, dq in random_states(14):
        ts = model.task_space(q, dq)
        Minv = np.linalg.inv(model.mass_matrix(q))
        np.testing.assert_allclose(ts.Lambda @ (ts.J @ Minv @ ts.J.T), np.eye(2), atol=1e-10)
        np.testing.assert_allclose(ts.Lambda, ts.Lambda.T, rtol=1e-14)
        np.testing.assert_allclose(ts.J, model.jacobian(q), rtol=1e-15)
        np.testing.assert_allclose(ts.J_bar, Minv @ ts.J.T @ ts.Lambda, rtol=1e-9, atol=1e-12)


def test_null_space_projector_leaves_the_task_untouched(model: PlanarUVMS) -> None:
    rng = np.random.default_rng(15)
    for q, dq in random_states(15):
        ts = model.task_space(q, dq)
        Minv = np.linalg.inv(model.mass_matrix(q))
        tau0 = rng.normal(scale=50.0, size=5)
        np.testing.assert_allclose(ts.J @ Minv @ ts.null_projector @ tau0, 0.0, atol=1e-10)
        np.testing.assert_allclose(ts.null_projector @ ts.null_projector, ts.null_projector, atol=1e-10)


@pytest.mark.parametrize("current", [(0.0, 0.0), (0.1, 0.2)])
def test_task_space_dynamics_are_exact(model: PlanarUVMS, current: tuple[float, float]) -> None:
    """With τ = Jᵀ F + P_N τ₀ the end-effector obeys Λ μ̈ + N_μ = F, whatever τ₀ (eq. 8)."""
    rng = np.random.default_rng(16)
    for q, dq in random_states(16):
        ts = model.task_space(q, dq, current)
        F = rng.normal(scale=20.0, size=2)
        tau = ts.J.T @ F + ts.null_projector @ rng.normal(scale=20.0, size=5)
        ddq = model.forward_dynamics(q, dq, tau, current)
        mu_ddot = ts.J @ ddq + model.jacobian_dot_qdot(q, dq)
        np.testing.assert_allclose(ts.Lambda @ mu_ddot + ts.N_mu, F, atol=1e-9 * (1 + np.abs(F).max()))


def test_forward_dynamics_solves_the_equation_of_motion(model: PlanarUVMS) -> None:
    rng = np.random.default_rng(17)
    current = (0.1, -0.3)
    for q, dq in random_states(17):
        tau = rng.normal(scale=30.0, size=5)
        ext = rng.normal(scale=5.0, size=5)
        ddq = model.forward_dynamics(q, dq, tau, current, ext)
        residual = model.mass_matrix(q) @ ddq + model.bias_forces(q, dq, current) - tau - ext
        np.testing.assert_allclose(residual, 0.0, atol=1e-10 * (1 + np.abs(tau).max()))


def test_forces_depend_on_the_velocity_relative_to_the_water(model: PlanarUVMS) -> None:
    """Galilean invariance: n(q, q̇; V_c) = n(q, q̇ − V_c; 0), added mass and drag included."""
    for q, dq in random_states(18):
        vc = np.array([0.4, -0.25])
        rel = dq - np.array([vc[0], vc[1], 0.0, 0.0, 0.0])
        n = model.bias_forces(q, dq, vc)
        np.testing.assert_allclose(n, model.bias_forces(q, rel), rtol=1e-12, atol=1e-12 * np.abs(n).max())
        assert np.abs(n - model.bias_forces(q, dq)).max() > 1e-3
