"""Task-space PID (``pid``): its law against closed forms, r̂_μ against the core, and short runs."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms import Multibody
from uvms.cli import app
from uvms.controllers import REGISTRY, law
from uvms.controllers.base import FORCE, ZERO_STATE, axis_view, declared_output
from uvms.controllers.pid import PIDGains
from uvms.model.multibody.tables import compile_spec, work_array
from uvms.models import preset
from uvms.scenario import spatial
from uvms.scenario.general import SensorNoise
from uvms.simulation.general import simulate_general
from uvms.simulation.kernel import task_restoring

PID = REGISTRY["pid"].index
TC = 1e-3
runner = CliRunner()


def _row(gains: PIDGains, axis: int = 0) -> tuple[float, ...]:
    return tuple(float(v) for v in gains.pack()[axis])


def test_the_registry_knows_it_as_a_force_law_that_reads_the_restoring_force() -> None:
    assert (REGISTRY["pid"].output, REGISTRY["pid"].restoring) == (FORCE, True)
    assert all(s.output == 0 and not s.restoring for k, s in REGISTRY.items() if k != "pid")


def test_the_law_is_p_plus_i_plus_d_on_the_measurement_plus_the_restoring_force() -> None:
    """``u = K_p e + K_i I + K_d (c_d μ̇_d − μ̇_m) + r̂``, ``s = ė + (K_p/K_d) e``, ``∂s/∂ė = 1``."""
    gains = PIDGains(Kp=(30.0, 7.0), Ki=(4.0, 2.0), Kd=(12.0, 3.0), I_max=(5.0, 1.0), c_d=0.6)
    rng = np.random.default_rng(7)
    for axis, (kp, ki, kd) in enumerate([(30.0, 4.0, 12.0), (7.0, 2.0, 3.0)]):
        g = _row(gains, axis)
        for e, vd, vm, dd, r, i in rng.normal(scale=0.4, size=(20, 6)):
            x = (i * 0.1, 0.0, 0.0, 0.0)  # inside the clamp on both axes
            s, u, ds, x_next = law(PID, g, x, axis_view(e, vd - vm, dd, TC, mu_dot_d=vd, mu_dot=vm, r=r))
            assert u == pytest.approx(kp * e + ki * x[0] + kd * (0.6 * vd - vm) + r, rel=1e-13, abs=1e-15)
            assert s == pytest.approx((vd - vm) + kp / kd * e, rel=1e-13, abs=1e-15)
            assert ds == 1.0
            assert x_next == pytest.approx((x[0] + TC * e, 0.0, 0.0, 0.0), rel=1e-13, abs=1e-15)
            # μ̈_d is not read: a force law without the model's inertia
            assert law(PID, g, x, axis_view(e, vd - vm, 3.0, TC, mu_dot_d=vd, mu_dot=vm, r=r))[1] == u


def test_the_integral_is_euler_and_clamped_so_that_the_integral_action_stays_within_its_limit() -> None:
    gains = PIDGains(Kp=10.0, Ki=4.0, Kd=2.0, I_max=2.0)
    g = _row(gains)
    e = 0.05  # [m]: T_c e = 5e-5 m s a period; the bound I_max/K_i = 0.5 m s after 10 000 periods
    x = ZERO_STATE
    for n in range(12_000):
        assert x[0] == pytest.approx(min(n * TC * e, 0.5), rel=1e-9)
        x = law(PID, g, x, axis_view(e, 0.0, 0.0, TC))[3]
        assert abs(4.0 * x[0]) <= 2.0  # |K_i I| <= I_max, exactly at the clamp
    assert x[0] == 0.5
    assert law(PID, g, x, axis_view(e, 0.0, 0.0, TC))[1] == pytest.approx(10.0 * e + 2.0)
    # the error reversed leaves the clamp at once (no wound-up excess to unwind), down to −I_max/K_i
    x2 = law(PID, g, x, axis_view(-e, 0.0, 0.0, TC))[3]
    assert x2[0] == pytest.approx(0.5 - TC * e, rel=1e-12)
    x = (-0.5, 0.0, 0.0, 0.0)
    assert law(PID, g, x, axis_view(-e, 0.0, 0.0, TC))[3][0] == -0.5
    # K_i = 0: a PD law, the integral stays 0
    pd = _row(PIDGains(Kp=10.0, Ki=0.0, Kd=2.0))
    assert law(PID, pd, ZERO_STATE, axis_view(e, 0.0, 0.0, TC))[3] == ZERO_STATE


@pytest.mark.parametrize("c_d", [0.0, 1.0])
def test_a_step_of_the_set_point_gives_no_derivative_kick(c_d: float) -> None:
    """μ_d jumps by Δ between two samples at the same rates: only the P term moves, by K_p Δ."""
    g = _row(PIDGains(Kp=50.0, Ki=5.0, Kd=20.0, c_d=c_d))
    before = law(PID, g, ZERO_STATE, axis_view(0.01, -0.02, 0.0, TC, mu_dot_d=0.03, mu_dot=0.05))[1]
    after = law(PID, g, ZERO_STATE, axis_view(0.51, -0.02, 0.0, TC, mu_dot_d=0.03, mu_dot=0.05))[1]
    assert after - before == pytest.approx(50.0 * 0.5, rel=1e-12)
    # c_d = 0 is the derivative on the measurement alone: the desired rate is not read
    if c_d == 0.0:
        other = law(PID, g, ZERO_STATE, axis_view(0.01, -0.02, 0.0, TC, mu_dot_d=9.0, mu_dot=0.05))[1]
        assert other == before


def _mass_on_an_axis(g: tuple[float, ...], f: float, T: float) -> tuple[float, float]:
    """A mass Λ = 2 kg on one axis under the law and a constant force f [N], μ_d = 0, from rest at 0.

    Semi-implicit Euler at T_c; returns the final (e, K_i I).
    """
    mu, v, x = 0.0, 0.0, ZERO_STATE
    for _ in range(round(T / TC)):
        _, u, _, x = law(PID, g, x, axis_view(-mu, -v, 0.0, TC, mu_dot=v))
        v += TC * (u + f) / 2.0
        mu += TC * v
    return -mu, g[4] * x[0]


def test_the_integral_holds_a_constant_force_the_pd_law_gives_way_to_by_f_over_kp() -> None:
    f = 3.0
    e_pd, _ = _mass_on_an_axis(_row(PIDGains(Kp=20.0, Ki=0.0, Kd=12.0)), f, 6.0)
    assert e_pd == pytest.approx(-f / 20.0, rel=1e-3)  # static: K_p e + f = 0
    e, held = _mass_on_an_axis(_row(PIDGains(Kp=20.0, Ki=10.0, Kd=12.0, I_max=10.0)), f, 12.0)
    assert held == pytest.approx(-f, rel=1e-3)
    assert abs(e) < 1e-3 * f / 20.0
    # a limit below the force: the integral stops at it and the P term takes the rest
    e, held = _mass_on_an_axis(_row(PIDGains(Kp=20.0, Ki=10.0, Kd=12.0, I_max=1.0)), f, 12.0)
    assert held == -1.0
    assert e == pytest.approx(-(f - 1.0) / 20.0, rel=1e-3)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: PIDGains(Kp=0.0), r"^PIDGains\.Kp = 0\.0: must be greater than 0"),
        (lambda: PIDGains(Kd=(1.0, -1.0)), r"^PIDGains\.Kd\[1\] = -1\.0: must be greater than 0"),
        (lambda: PIDGains(Ki=-0.5), r"^PIDGains\.Ki = -0\.5: must be greater than or equal to 0"),
        (lambda: PIDGains(I_max=0.0), r"^PIDGains\.I_max = 0\.0: must be greater than 0"),
        (lambda: PIDGains(c_d=1.5), r"^PIDGains\.c_d = 1\.5: must be less than or equal to 1$"),
        (lambda: PIDGains(c_d=-0.1), r"^PIDGains\.c_d = -0\.1: must be greater than or equal to 0"),
    ],
)
def test_gains_outside_their_rules_are_refused_in_one_line(make, match: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match=match) as caught:
        make()
    assert "\n" not in str(caught.value)


def test_a_module_that_declares_an_unknown_output_is_refused() -> None:
    import types

    module = types.ModuleType("mylaw")
    module.OUTPUT = "torque"  # type: ignore[attr-defined]
    with pytest.raises(
        ValueError,
        match=r"^controller mylaw: OUTPUT = 'torque'; a law of VIEW = 'axis' must give one of "
        r"'acceleration', 'force'$",
    ):
        declared_output(module)


def _j_bar(body: Multibody, q: np.ndarray, name: str, m: int) -> np.ndarray:
    """``J̄ = M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹`` by NumPy from the core's M and the frame's Jacobian."""
    J = body.frame_jacobian(q, name)[:m]
    Minv_Jt = np.linalg.solve(body.mass_matrix(q), J.T)
    return np.asarray(Minv_Jt @ np.linalg.inv(J @ Minv_Jt))


def _task_restoring(spec_name: str, q: np.ndarray, J_bar: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    tables = compile_spec(preset(spec_name))
    nv, m = J_bar.shape
    g, out = np.full(nv, np.nan), np.full(m, np.nan)
    work = work_array(tables)
    task_restoring(tables.info, tables.bodies, work, q, np.zeros(nv), np.zeros(3), J_bar, m, g, out)
    return g, out


def test_the_restoring_force_in_task_space_is_jbar_transposed_of_the_bias_at_rest() -> None:
    """On the BlueROV2 with its arm, tilted: ``r̂_μ = J̄ᵀ n(q, 0)`` (n at rest without current is g)."""
    body = Multibody(preset("bluerov2-heavy-alpha"))
    q = np.zeros(body.nq)
    roll, pitch = 0.3, -0.2
    cr, sr, cp, sp = math.cos(roll / 2), math.sin(roll / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    q[2] = 0.7
    q[3:7] = (cr * cp, sr * cp, cr * sp, -sr * sp)  # R_y(pitch) R_x(roll), unit
    q[7:] = np.linspace(0.4, -0.6, body.nq - 7)
    J_bar = _j_bar(body, q, "end_effector", 3)
    g, r = _task_restoring("bluerov2-heavy-alpha", q, J_bar)
    n_rest = body.inverse_dynamics(q, np.zeros(body.nv), np.zeros(body.nv))
    np.testing.assert_allclose(g, n_rest, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(r, J_bar.T @ n_rest, rtol=1e-10, atol=1e-10)
    assert np.abs(r).max() > 1.0  # [N]: weight and buoyancy do not balance on the arm


def test_the_restoring_force_of_the_papers_planar_machine_is_zero() -> None:
    """The paper's machine moves in the horizontal plane: ĝ = 0 and r̂_μ = 0, exactly.

    Weight and buoyancy are vertical: no component along x, y, ψ or the z-axis joints.
    """
    q = np.array([0.4, -1.2, 0.7, 0.5, -0.9])
    g, r = _task_restoring("paper-planar", q, np.ones((5, 2)))
    assert g.tolist() == [0.0] * 5
    assert r.tolist() == [0.0, 0.0]


def test_the_kernel_commands_the_law_force_with_the_restoring_force() -> None:
    """At t = 0 at rest, exact model, no noise, ``c_d = 0``: ``J̄ᵀ τ_cmd = K_p e + J̄ᵀ ĝ(q₀)``.

    ``J̄ᵀ`` takes the task force back out of ``τ = Jᵀ F_μ + P_N τ₀`` (``J̄ᵀ P_N = 0``).
    """
    sc = spatial(noise=SensorNoise.off(), uncertainty=0.0, duration=0.05)
    r = simulate_general(sc, "pid", gains={"c_d": 0.0})
    assert r.completed
    body = Multibody(sc.spec())
    row = r.log[0]
    q0 = row["q"][: body.nq]
    J_bar = _j_bar(body, q0, sc.end_effector, 3)
    F = J_bar.T @ row["tau_cmd"][: body.nv]
    Kp = r.run.gains[:3, 2]
    expected = Kp * row["e_meas"][:3] + J_bar.T @ body.restoring_forces(q0)
    np.testing.assert_allclose(F, expected, rtol=1e-8, atol=1e-9)


def test_it_runs_through_simulate_and_compare_on_the_paper_and_the_spatial_scenario() -> None:
    one = runner.invoke(
        app, ["simulate", "--controller", "pid", "--observer", "none", "--duration", "1", "--json"]
    )
    assert one.exit_code == 0, one.output
    data = json.loads(one.stdout)
    assert data["label"] == "pid"
    assert data["metrics"]["completed"] is True
    assert data["metrics"]["rms_x"] < 0.01  # [m]: it starts on the path
    both = runner.invoke(
        app,
        ["compare", "--scenario", "spatial", "--labels", "pid,pid+do", "--duration", "0.5", "--json", "-q"],
    )
    assert both.exit_code == 0, both.output
    rows = json.loads(both.stdout)["rows"]
    assert [r["label"] for r in rows] == ["pid", "pid+do"]
    for row in rows:
        assert row["completed"] is True
        assert row["rms"] < 0.05  # [m]
    paper = runner.invoke(app, ["compare", "--labels", "pid,csmc", "--duration", "1", "--json"])
    assert paper.exit_code == 0, paper.output
    assert [r["label"] for r in json.loads(paper.stdout)["rows"]] == ["pid", "csmc"]
