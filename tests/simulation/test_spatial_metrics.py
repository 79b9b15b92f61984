"""The planar kernel's measures in the general (spatial) kernel, each against what it measures.

With the control period equal to the RK4 step and a log row every sample, the log holds the true
error at every integration point but the final one, so the kernel's integrals, maxima and times
can be rebuilt exactly from it (and from the final state); the observer's error is held against
the closed form of its decay on a constant disturbance, and the lumped disturbance against its
closed form ``J̄ᵀ τ_ext`` (the model exact, as in ``tests/observers/test_disturbance.py``).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from typing import Any

import numpy as np
import pytest

from uvms import Multibody
from uvms.controllers import GainWarning
from uvms.scenario import GeneralScenario, SensorNoise, ThrusterSettings, spatial
from uvms.simulation.effort import hf_share
from uvms.simulation.general import SpatialResult, resolve_general, run_general

DT = 2e-3


def _run(label: str = "nftsmc+do", **changes: object) -> SpatialResult:
    """A 1.5 s spatial run, controlled and logged at every RK4 step (``dt`` = 2 ms)."""
    settings: dict[str, object] = {"duration": 1.5, "dt": DT, "control_period": DT, "log_period": DT}
    settings.update(changes)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return run_general(resolve_general(spatial(**settings), label))


@pytest.fixture(scope="module")
def noisy() -> SpatialResult:
    """The default scenario's noise, model error and current on the fine clock."""
    return _run()


def _final_error(r: SpatialResult) -> np.ndarray:
    """The true position error at the end, ``μ_d(T) − μ(q_end)``, from the final state."""
    sc = r.run.scenario
    mu = Multibody(r.spec).frame_position(r.q_end, sc.end_effector)
    return np.asarray(sc.path_spec().evaluate(r.t_end)[0, :3] - mu)


def test_the_iae_is_the_trapezoid_of_the_logged_error_with_its_last_interval(noisy: SpatialResult) -> None:
    """``∫ |e| dt`` by the trapezoid over the RK4 steps: the log's trapezoid plus the last step to ``e(T)``.

    The log holds ``e`` at every step but the final one, which comes from the final state.
    """
    e = np.abs(noisy.error)
    end = np.abs(_final_error(noisy))
    want = np.trapezoid(e, dx=DT, axis=0) + 0.5 * DT * (e[-1] + end)
    got = np.array([noisy.metrics.to_dict()[f"iae_{a}"] for a in "xyz"])
    np.testing.assert_allclose(got, want, rtol=1e-12)
    np.testing.assert_allclose(noisy.metrics.iae_axes, want, rtol=1e-12)
    assert noisy.metrics.max_axes == pytest.approx(np.maximum(e.max(axis=0), end), rel=1e-15)


def test_the_l2_is_the_trapezoid_of_the_logged_error_with_its_last_interval(noisy: SpatialResult) -> None:
    """``∫ e² dt`` (``rms_axes``, ``l2_x``) by the trapezoid over the RK4 steps, as the planar kernel's.

    The kernel sums the steps' start points and adds the end correction ``dt/2 (e(T)² − e(0)²)``
    at the end of the run (one rule for every machine, docs/one-loop.md item 7): the log's
    trapezoid plus the last step to ``e(T)``, from the final state.
    """
    e = noisy.error
    end = _final_error(noisy)
    integral = np.trapezoid(e * e, dx=DT, axis=0) + 0.5 * DT * (e[-1] ** 2 + end**2)
    want = np.sqrt(integral)
    np.testing.assert_allclose(noisy.metrics.l2_axes, want, rtol=1e-12)
    np.testing.assert_allclose(noisy.metrics.rms_axes, want / math.sqrt(noisy.t_end), rtol=1e-12)
    left = np.sqrt((e * e).sum(axis=0) * DT)  # the left sum alone is another number
    assert np.all(np.abs(np.asarray(noisy.metrics.l2_axes) - left) > 1e-12 * left)


def test_the_measured_error_s_measures_are_the_logged_samples(noisy: SpatialResult) -> None:
    em = noisy.log["e_meas"][:, :3]
    np.testing.assert_allclose(noisy.metrics.l2_meas_axes, np.sqrt((em * em).sum(axis=0) * DT), rtol=1e-12)
    np.testing.assert_allclose(
        noisy.metrics.rms_meas_axes, np.sqrt((em * em).sum(axis=0) * DT / noisy.t_end), rtol=1e-12
    )
    assert noisy.metrics.max_meas_axes == tuple(np.abs(em).max(axis=0))
    assert np.all(np.abs(em - noisy.error) > 0.0)  # the noise: the two errors differ


def test_the_settling_time_is_the_end_of_the_last_step_outside_the_band() -> None:
    tol = 0.012  # the x error peaks at 17 mm near 0.6 s, back within 12 mm by about 1.3 s
    r = _run(settle_tolerance=tol)
    e = np.abs(r.error)
    for a, got in enumerate(r.metrics.settle_time_axes):
        outside = np.flatnonzero(e[:, a] > tol)
        want = r.t[outside[-1]] + DT if outside.size else 0.0
        assert got == pytest.approx(want, abs=1e-12)
    assert any(0.0 < x < r.t_end for x in r.metrics.settle_time_axes)  # an axis left the band, came back


@pytest.mark.parametrize("label", ["csmc", "ctc"])
def test_the_reaching_time_is_the_first_logged_sample_within_the_boundary_layer(label: str) -> None:
    """The sensor noise puts ``s`` outside a thin layer at the start; ctc's ``s`` is its own (ctc.py)."""
    phi = 2e-3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        run = resolve_general(
            spatial(duration=1.5, dt=DT, control_period=DT, log_period=DT), label, gains={"Phi": phi}
        )
        r = run_general(run)
    s = np.abs(r.log["s"][:, :3])
    for a, got in enumerate(r.metrics.reach_time_axes):
        inside = np.flatnonzero(s[:, a] <= phi)
        if inside.size:
            assert got == r.t[inside[0]]
        else:
            assert math.isnan(got)  # never reached: NaN, as the planar kernel reports it
    assert any(x > 0.0 for x in r.metrics.reach_time_axes)  # an axis reached after the first sample


def test_the_high_frequency_share_is_the_one_of_the_logged_command(noisy: SpatialResult) -> None:
    """The kernel's share is :func:`uvms.simulation.effort.hf_share` of the commanded τ it logged.

    The filter itself is checked against the FFT in ``tests/simulation/test_effort.py``.
    """
    tau = noisy.tau_commanded
    cutoff = noisy.run.scenario.high_frequency_cutoff()
    assert cutoff == 5.0
    want = hf_share(np.ascontiguousarray(tau), DT, cutoff)
    assert noisy.metrics.hf_share == pytest.approx(want, rel=1e-9)
    assert 0.0 < want < 1.0
    r = _run(hf_cutoff=50.0)
    assert r.metrics.hf_share == pytest.approx(
        hf_share(np.ascontiguousarray(r.tau_commanded), DT, 50.0), rel=1e-9
    )
    assert r.metrics.hf_share < noisy.metrics.hf_share  # less of the power lies above 50 Hz than above 5


def test_control_energy_and_peak_are_of_the_applied_force(noisy: SpatialResult) -> None:
    """Control period = RK4 step: the applied force of each step is the logged ``tau_ach``."""
    tau = noisy.tau_achieved
    power = (tau * tau).sum(axis=1)
    assert noisy.metrics.control_energy == pytest.approx(power.sum() * DT, rel=1e-12)
    assert noisy.metrics.peak_tau == pytest.approx(math.sqrt(power.max()), rel=1e-15)


def test_v_is_half_the_squares_of_s_and_of_the_observer_error(noisy: SpatialResult) -> None:
    log = noisy.log
    s = log["s"][:, :3]
    tilde = log["tau_dis"][:, :3] - log["tau_hat"][:, :3]
    np.testing.assert_allclose(
        log["V"], 0.5 * ((s * s).sum(axis=1) + (tilde * tilde).sum(axis=1)), rtol=1e-12
    )
    assert np.all(log["V"] >= 0.0)
    assert np.all(log["tau_dis"][:, 3:] == 0.0)  # the task's 3 axes only
    want = np.sqrt((tilde * tilde).sum(axis=0) * DT / noisy.t_end)
    np.testing.assert_allclose(noisy.metrics.observer_rms_axes, want, rtol=1e-12)


def test_without_an_observer_its_error_is_not_reported_but_v_holds_the_disturbance() -> None:
    r = _run("nftsmc", duration=0.2)
    assert all(math.isnan(x) for x in r.metrics.observer_rms_axes)
    assert np.all(r.log["tau_hat"] == 0.0)
    s = r.log["s"][:, :3]
    d = r.log["tau_dis"][:, :3]
    np.testing.assert_allclose(r.log["V"], 0.5 * ((s * s).sum(axis=1) + (d * d).sum(axis=1)), rtol=1e-12)


DISTURBANCE = (0.0, 0.0, 0.0, 0.3, 0.2, 0.0)
"""A constant moment on the vehicle [N m] (body frame, roll and pitch)."""
GAMMA = 5.0
"""The observer's rate γ [1/s] in the rate form (Γ = diag(γ) Λ̂: Γ Λ̂⁻¹ = γ I)."""


def _disturbed(duration: float, **changes: Any) -> GeneralScenario:
    """The spatial scenario against :data:`DISTURBANCE`: model exact, no noise, still water, ideal thrust."""
    return spatial(
        duration=duration,
        log_period=0.01,
        uncertainty=0.0,
        noise=SensorNoise.off(),
        current_speed=0.0,
        disturbance=DISTURBANCE,
        joint_disturbance=0.0,
        thrusters=ThrusterSettings(time_constant=0.0),
        **changes,
    )


@pytest.fixture(scope="module")
def held() -> SpatialResult:
    """Hold a point against :data:`DISTURBANCE` (:func:`_disturbed`): the helix shrunk to a point.

    (r = 1 µm, no rise.) The observer in the rate form without the coupling term of eq. 20, so that
    its error obeys ``τ̃_{k+1} ≈ (1 − γ T_c) τ̃_k`` while the lumped disturbance holds still.
    """
    sc = _disturbed(4.0, path_params={"r": 1e-6, "rise": 0.0, "period": 1e3})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        run = resolve_general(
            sc, "nftsmc+do", observer_gains={"form": "rate", "Gamma": GAMMA, "coupling": False}
        )
    return run_general(run)


@pytest.fixture(scope="module")
def moving() -> SpatialResult:
    """The helix tracked against :data:`DISTURBANCE` (:func:`_disturbed`), the default observer."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return run_general(resolve_general(_disturbed(2.0), "nftsmc+do"))


@pytest.mark.parametrize("name", ["held", "moving"])
def test_the_lumped_disturbance_is_the_task_image_of_the_constant_force(
    name: str, request: pytest.FixtureRequest
) -> None:
    """With the model exact, ``τ_dis = Λ̂ μ̈ + N̂_μ − F_μ`` is ``J̄ᵀ τ_ext`` at every sample.

    ``μ̈`` is the kernel's (the outward pass at RK4's first-stage ``v̇``), ``J̄`` the core's in
    Python. On the helix the velocity term ``Λ J̇ v`` of ``μ̈`` is far above the tolerance, so a
    ``μ̈`` without it fails.
    """
    r: SpatialResult = request.getfixturevalue(name)
    assert r.metrics.force_gap < 1e-9  # the thrusters give what was commanded
    mb = Multibody(r.spec)
    tau_ext = np.zeros(r.nv)
    tau_ext[:6] = DISTURBANCE
    bias = 0.0
    for i in range(0, len(r.t), 10):
        ts = mb.task_space(r.q[i], r.v[i], "end_effector", m=3)
        np.testing.assert_allclose(r.log["tau_dis"][i, :3], ts.J_bar.T @ tau_ext, rtol=1e-6, atol=1e-9)
        bias = max(
            bias, float(np.abs(ts.Lambda @ mb.frame_jacobian_dot_v(r.q[i], r.v[i], "end_effector")[:3]).max())
        )
    if name == "moving":
        assert bias > 1e-4 * np.abs(r.log["tau_dis"][:, :3]).max()


def test_the_observer_error_decays_at_its_designed_rate_to_zero(held: SpatialResult) -> None:
    """``τ̃_k = (1 − γ T_c)^k τ_dis(0)`` (``τ̂(0) = 0``) over three time constants, to 3 %; then about 0.

    The 3 %: the posture's drift moves ``τ_dis`` (``J̄ᵀ τ_ext`` at the posture) by some 17 % over
    the run, which the observer follows with a lag, and the estimate's step holds the Euler defect
    ``γ Λ̂ (μ̇_(k+1) − μ̇_k − T_c μ̈_k)`` of the period. A τ_dis wrong by its own size (a sign, a
    missing ``J̇ v``) breaks it, and the recovery at the end.
    """
    tilde = held.log["tau_dis"][:, :3] - held.log["tau_hat"][:, :3]
    tc = held.run.scenario.control_period
    k = np.rint(held.t / tc)[:, None]
    early = held.t <= 3.0 / GAMMA
    want = tilde[0] * (1.0 - GAMMA * tc) ** k[early]  # τ̂(0) = 0: τ̃(0) = τ_dis(0)
    scale = np.abs(tilde[0]).max()
    assert scale > 0.1  # [N]: the task-space image of the moment on the vehicle
    np.testing.assert_allclose(tilde[early], want, atol=0.03 * scale)
    assert np.abs(tilde[-1]).max() < 0.01 * scale
    assert max(held.metrics.observer_rms_axes) < 0.2 * scale


def test_the_union_keys_are_table_1s_names_per_axis() -> None:
    from uvms.metrics import PER_AXIS, Metrics, union_keys

    fields = {f.name for f in dataclasses.fields(Metrics)}
    assert set(PER_AXIS) <= fields  # each per-axis key is named from one tuple field
    keys = set(union_keys(2))
    assert {"rms_x", "iae_x", "settle_time_y", "reach_time_x", "observer_rms_y", "hf_share"} <= keys
    assert not any(k.endswith("_z") for k in keys)  # a planar task's two axes only
    assert "l2_z" in union_keys(3)


def test_a_cutoff_at_or_above_the_nyquist_frequency_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match=r"hf_cutoff.*60.*Nyquist.*50 Hz"):
        spatial(hf_cutoff=60.0)  # control every 10 ms: Nyquist 50 Hz
    with pytest.raises(ValueError, match=r"settle_tolerance"):
        spatial(settle_tolerance=0.0)
    assert math.isnan(spatial(control_period=0.1, log_period=0.1).high_frequency_cutoff())  # 5 Hz = Nyquist
