"""Physics of the model: energy, power balance, the current, frame invariance."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from tests.conftest import asymmetric_params, random_states
from uvms import PlanarUVMS, UVMSParams
from uvms.simulation import release

Q0 = np.array([-3.507, -0.707, 0.0, np.pi / 4, -np.pi / 4])
DQ0 = np.array([0.3, -0.2, 0.5, -0.8, 1.1])
PARAM_SETS = {"default": UVMSParams.default(), "asymmetric": asymmetric_params()}


@pytest.mark.parametrize("name", PARAM_SETS)
def test_kinetic_energy_conserved_without_water_or_input(name: str) -> None:
    params = PARAM_SETS[name].rigid_body_only()
    run = release(params, q0=Q0, dq0=DQ0, current=(0.0, 0.0), duration=2.0, dt=1e-3, log_dt=1e-3)
    T = run.kinetic_energy
    drift = np.abs(T - T[0]).max() / T[0]
    assert drift < 1e-9
    # ... while the motion is not trivial: the arm swings and the vehicle turns.
    assert np.ptp(run.q[:, 2]) > 0.1
    assert np.ptp(run.q[:, 4]) > 0.1


@pytest.mark.parametrize("name", PARAM_SETS)
def test_kinetic_energy_never_rises_in_still_water(name: str) -> None:
    run = release(PARAM_SETS[name], q0=Q0, dq0=DQ0, current=(0.0, 0.0), duration=5.0, dt=1e-3, log_dt=1e-3)
    assert np.all(np.diff(run.kinetic_energy) <= 0.0)
    assert run.kinetic_energy[-1] < 0.5 * run.kinetic_energy[0]


@pytest.mark.parametrize("name", PARAM_SETS)
def test_power_balance(name: str) -> None:
    """T(t) − T(0) = ∫ q̇ᵀ (τ − D q̇) dt under a constant input, in still water."""
    params = PARAM_SETS[name]
    model = PlanarUVMS(params)
    tau = np.array([20.0, -15.0, 4.0, 3.0, -2.0])
    dt = 2e-4
    run = release(params, q0=Q0, dq0=DQ0, current=(0.0, 0.0), duration=1.0, dt=dt, log_dt=dt, tau=tau)
    power = np.array([dq @ (tau - model.damping_forces(q, dq)) for q, dq in zip(run.q, run.dq, strict=True)])
    work = cumulative_simpson(power, dx=dt, initial=0.0)
    gained = run.kinetic_energy - run.kinetic_energy[0]
    scale = np.abs(gained).max()
    assert scale > 1.0
    # Simpson's rule on the logged power is fourth order; the fast start (yaw damping, joint
    # friction, drag on light links) keeps its error near 1e-8 of the work here.
    np.testing.assert_allclose(gained, work, atol=1e-7 * scale)


def test_vehicle_at_rest_in_a_current_is_pushed_along_it() -> None:
    current = np.array([0.1, 0.2])
    run = release(q0=Q0, dq0=np.zeros(5), current=current, duration=150.0, dt=2e-3, log_dt=0.1)
    v0 = run.dq[10, :2]  # after 1 s
    assert v0 @ current > 0.0
    cos = v0 @ current / (np.linalg.norm(v0) * np.linalg.norm(current))
    assert cos > 0.95
    # The system approaches the water's velocity (slowly: the quadratic drag fades as the
    # relative velocity does) and stops turning.
    lag = np.linalg.norm(run.dq[:, :2] - current, axis=1)
    assert np.all(np.diff(lag[10:]) < 0.0)
    assert lag[-1] < 0.1 * np.linalg.norm(current)
    np.testing.assert_allclose(run.dq[-1, 2:], 0.0, atol=1e-3)


@pytest.mark.parametrize("name", PARAM_SETS)
def test_galilean_invariance(name: str) -> None:
    """A run in a current equals the still-water run seen from a frame moving with the water."""
    params = PARAM_SETS[name]
    vc = np.array([0.15, -0.25])
    shift = np.array([vc[0], vc[1], 0.0, 0.0, 0.0])
    tau = np.array([5.0, 3.0, 1.0, 0.5, -0.5])
    kw = {"q0": Q0, "duration": 3.0, "dt": 1e-3, "log_dt": 0.01, "tau": tau}
    moving = release(params, dq0=DQ0 + shift, current=vc, **kw)  # type: ignore[arg-type]
    still = release(params, dq0=DQ0, current=(0.0, 0.0), **kw)  # type: ignore[arg-type]
    np.testing.assert_allclose(moving.q - np.outer(moving.t, shift), still.q, atol=1e-10)
    np.testing.assert_allclose(moving.dq - shift, still.dq, atol=1e-10)


def _rotate_state(q: np.ndarray, dq: np.ndarray, beta: float) -> tuple[np.ndarray, np.ndarray]:
    c, s = np.cos(beta), np.sin(beta)
    R = np.array([[c, -s], [s, c]])
    qr = q.copy()
    dqr = dq.copy()
    qr[:2] = R @ q[:2]
    qr[2] += beta
    dqr[:2] = R @ dq[:2]
    return qr, dqr


@pytest.mark.parametrize("name", PARAM_SETS)
def test_rotated_earth_frame(name: str) -> None:
    """Turning the earth frame by β turns the forces, accelerations and end-effector by β."""
    model = PlanarUVMS(PARAM_SETS[name])
    rng = np.random.default_rng(21)
    beta = 0.83
    c, s = np.cos(beta), np.sin(beta)
    R = np.array([[c, -s], [s, c]])
    for q, dq in random_states(21):
        tau = rng.normal(scale=20.0, size=5)
        vc = rng.normal(scale=0.3, size=2)
        ddq = model.forward_dynamics(q, dq, tau, vc)
        qr, dqr = _rotate_state(q, dq, beta)
        taur = tau.copy()
        taur[:2] = R @ tau[:2]
        ddqr = model.forward_dynamics(qr, dqr, taur, R @ vc)
        expected = ddq.copy()
        expected[:2] = R @ ddq[:2]
        np.testing.assert_allclose(ddqr, expected, atol=1e-10 * (1 + np.abs(ddq).max()))
        np.testing.assert_allclose(model.end_effector(qr), R @ model.end_effector(q), atol=1e-12)


def test_translated_earth_frame() -> None:
    model = PlanarUVMS(asymmetric_params())
    q, dq = random_states(22, 1)[0]
    tau = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    moved = q + np.array([10.0, -4.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(
        model.forward_dynamics(moved, dq, tau, (0.2, 0.1)), model.forward_dynamics(q, dq, tau, (0.2, 0.1))
    )
    np.testing.assert_allclose(model.end_effector(moved) - model.end_effector(q), [10.0, -4.0], atol=1e-12)


@pytest.mark.parametrize(
    "dq",
    [
        np.array([0.4, 0.3, 0.05, 0.1, 0.1]),  # the normal velocity keeps its sign along both links
        np.array([0.1, -0.2, 0.9, -0.6, 1.2]),  # it changes sign along the links
    ],
)
def test_drag_midpoint_rule_converges_to_the_exact_integral(dq: np.ndarray) -> None:
    """The closed-form drag (default) against the midpoint rule: second order, same limit."""
    base = asymmetric_params()
    q = np.array([0.0, 0.0, 0.3, 0.4, -0.6])

    def drag(points: int) -> np.ndarray:
        model = PlanarUVMS(replace(base, water=replace(base.water, drag_points=points)))
        return model.damping_forces(q, dq, (0.05, -0.1))

    exact = drag(0)
    errors = np.array([np.abs(drag(n) - exact).max() for n in (8, 16, 32, 64)])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders > 1.7), orders
    np.testing.assert_allclose(drag(20000), exact, rtol=1e-7, atol=1e-9)
