"""The planar run through the general loop: ``Scenario.to_spatial`` and ``spatial_run``, bit for bit.

The planar scenario mapped onto the general one (:func:`uvms.scenario.to_spatial.spatial_of`) and
run by the general kernel on the planar backend gives the planar kernel's run: every logged
number and every shared metric equal, not close (docs/one-loop.md). The cases cover the noise
presets (a bias, zero-mean, off, velocity noise), the three null-space modes (torque units,
wrapped angles), the three planar path kinds and the planar uncertainty draw. The settings that
make this possible are refused where they cannot apply, and the trapezoid end correction of the
general kernel is held against the trapezoid rule of its own log.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from uvms.model.multibody import Multibody
from uvms.models import from_planar_params
from uvms.scenario import Actuators, Noise, NullSpace, Trajectory, paper
from uvms.scenario.spatial_scenario import SensorNoise, SpatialScenario
from uvms.simulation.closed_loop import nominal_params, resolve, run_spec, simulate
from uvms.simulation.log import span
from uvms.simulation.one_loop import spatial_run
from uvms.simulation.spatial import controller_model, run_spatial

LOGGED = {
    "q": ("q", 5),
    "dq": ("v", 5),
    "tau": ("tau_cmd", 5),
    "mu": ("mu", 2),
    "mu_d": ("mu_d", 2),
    "e": ("e", 2),
    "e_meas": ("e_meas", 2),
    "s": ("s", 2),
    "tau_dis_hat": ("tau_hat", 2),
    "tau_dis": ("tau_dis", 2),
}
"""Planar log field → (general log field, its width on this plant)."""
SHARED = ("l2", "max", "iae", "rms_meas", "l2_meas", "max_meas", "reach_time", "settle_time", "observer_rms")
"""The per-axis metrics both results carry under the planar names (``l2_x``, ...)."""

CASES = {
    "paper-noise": ("nftsmc+do", {"noise": Noise.preset("paper")}),
    "velocity-noise": (
        "csmc",
        {
            "noise": Noise(velocity_std=(0.01, 0.01, 0.002, 0.003, 0.003)),
            "null_space": NullSpace(mode="damping"),
            "trajectory": Trajectory(kind="circle"),
        },
    ),
    "off": (
        "ntsmc",
        {
            "noise": Noise.preset("off"),
            "null_space": NullSpace(mode="none"),
            "trajectory": Trajectory(kind="figure8"),
        },
    ),
}


def both(sc: Any, label: str, seed: int) -> tuple[Any, Any]:
    """The run on the planar kernel, and on the general one."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = resolve(sc, label, seed=seed)
        planar = run_spec(run, kernel="planar")
        general = run_spatial(spatial_run(run))
    return planar, general


def nan_equal(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


@pytest.mark.parametrize("case", list(CASES))
def test_the_general_loop_runs_the_planar_run_bit_for_bit(case: str) -> None:
    label, changes = CASES[case]
    planar, general = both(paper(duration=2.0).replace(**changes), label, seed=1)
    assert general.completed
    assert len(general.log) == len(planar.log) == 200
    for name, (field, n) in LOGGED.items():
        np.testing.assert_array_equal(general.log[field][:, :n], planar.log[:, span(name)], err_msg=name)
    np.testing.assert_array_equal(general.log["V"], planar.column("V"))
    np.testing.assert_array_equal(general.q_end, planar.q_end)
    p, g = planar.metrics.to_dict(), general.metrics.to_dict()
    keys = [f"{k}_{a}" for k in SHARED for a in "xy"] + ["control_energy", "peak_tau", "hf_share"]
    differ = {k: (p[k], g[k]) for k in keys if not nan_equal(p[k], g[k])}
    assert not differ
    assert general.metrics.rms_axes == (planar.metrics.rms_x, planar.metrics.rms_y)


def test_the_planar_draw_is_the_planar_scenarios_controller_model() -> None:
    sc = paper(uncertainty=0.3, uncertainty_model="normal")
    general = sc.to_spatial()
    assert general.uncertainty_draw == "planar"
    for seed in (0, 7):
        drawn = controller_model(general, seed)
        assert drawn.bodies == from_planar_params(nominal_params(sc, seed)).bodies
    # the general draw (5 factors per body) is another model
    assert controller_model(replace(general, uncertainty_draw="bodies"), 0).bodies != drawn.bodies


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"initial_posture": (0.1, 0.7, -0.7)}, "initial_posture"),
        ({"initial_offset": (0.02, 0.0)}, "initial_offset"),
        ({"initial_velocity": (0.0, 0.1)}, "initial_velocity"),
        ({"actuators": Actuators(limits=(150.0,) * 5)}, "actuators"),
        ({"actuators": Actuators(time_constant=0.1)}, "actuators"),
        ({"null_space": NullSpace(posture=(0.0, 0.0, 0.0, 0.5, -0.5))}, "null_space.posture"),
        ({"noise": Noise(mean=(0.01, 0.02, 0.0, 0.0, 0.0))}, "noise.mean"),
        ({"noise": Noise(mean=(0.0, 0.0, 0.01, 0.0, 0.0))}, "noise.mean"),
        ({"noise": Noise(std=(0.01, 0.02, 0.0, 0.0, 0.0))}, "noise.std"),
        ({"noise": Noise(velocity_std=(0.0, 0.0, 0.0, 0.1, 0.2))}, "noise.velocity_std"),
    ],
)
def test_what_has_no_general_counterpart_is_refused_with_its_field(
    changes: dict[str, Any], field: str
) -> None:
    with pytest.raises(ValueError, match=rf"^scenario\.{field} = ") as info:
        paper().replace(**changes).to_spatial()
    assert "\n" not in str(info.value)


def test_parameters_off_the_planar_backend_are_refused() -> None:
    """Other parameters map (tests/simulation/test_batch_planar.py), but not a drag rule of another form."""
    sc = paper()
    params = replace(sc.params, water=replace(sc.params.water, drag_points=4))
    with pytest.raises(ValueError, match=r"^scenario\.params = .*drag_points = 4") as info:
        sc.replace(params=params).to_spatial()
    assert "\n" not in str(info.value)


def test_the_settings_refuse_bad_input_by_field() -> None:
    with pytest.raises(ValueError, match=r"uncertainty_draw.*planar machine"):
        SpatialScenario(uncertainty_draw="planar")  # the BlueROV2 Heavy with the Alpha
    with pytest.raises(ValueError, match="uncertainty_draw"):
        SpatialScenario(uncertainty_draw="per-parameter")
    with pytest.raises(ValueError, match="null_weighting"):
        SpatialScenario(null_weighting="mass")
    with pytest.raises(ValueError, match=r"current_velocity.*current_speed"):
        SpatialScenario(current_velocity=(0.1, 0.2, 0.0), current_speed=0.5)
    with pytest.raises(ValueError, match="position_bias"):
        SensorNoise(position_bias=math.inf)
    sc = SpatialScenario(current_velocity=(0.1, 0.2, 0.05))
    np.testing.assert_array_equal(sc.current(), [0.1, 0.2, 0.05])
    assert SensorNoise.off().on is False
    assert replace(SensorNoise.off(), position_bias=-0.01).on is True


def test_the_error_integrals_are_the_trapezoid_rule_of_the_run() -> None:
    """``∫ e² dt`` and ``∫ |e| dt`` of the general kernel: the trapezoid rule over its RK4 steps.

    With the log at every RK4 step, the trapezoid rule of the logged true error plus the error
    at the final state (from ``q_end``) is what the kernel must have summed, to rounding.
    """
    sc = SpatialScenario(
        model="paper-planar",
        dt=1e-3,
        control_period=1e-3,
        log_period=1e-3,
        duration=0.3,
        noise=SensorNoise.off(),
        null_weighting="none",
        null_bias=False,
        joint_servo=False,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = run_spatial(_resolved(sc))
    T = r.t_end
    end = sc.path_spec().evaluate(T)[0, :2] - Multibody(sc.spec()).frame_position(r.q_end, "end_effector")[:2]
    e = np.vstack([r.error, end])
    assert len(e) == 301
    dt = sc.dt
    np.testing.assert_allclose(r.metrics.l2_axes, np.sqrt(np.trapezoid(e * e, dx=dt, axis=0)), rtol=1e-12)
    np.testing.assert_allclose(r.metrics.iae_axes, np.trapezoid(np.abs(e), dx=dt, axis=0), rtol=1e-12)
    # not the left sum: the correction is visible at this length
    left = np.sqrt(np.sum(e[:-1] ** 2, axis=0) * dt)
    assert np.all(np.abs(np.asarray(r.metrics.l2_axes) - left) > 1e-9 * left)


def _resolved(sc: SpatialScenario) -> Any:
    from uvms.simulation.spatial import resolve_spatial

    return resolve_spatial(sc, "csmc", seed=0)


def test_simulate_runs_the_one_loop_and_returns_the_planar_result() -> None:
    """The planar face (:func:`~uvms.simulation.closed_loop.simulate`) goes through the general kernel.

    Its result is the planar kernel's to the bit; a scenario the general one cannot hold (an
    initial offset) still runs, on the planar kernel.
    """
    sc = paper(duration=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        face = simulate(sc, "nftsmc+do", seed=2)
        planar = run_spec(resolve(sc, "nftsmc+do", seed=2), kernel="planar")
        offset = simulate(sc.replace(initial_offset=(0.02, 0.0)), "csmc", seed=0)
    np.testing.assert_array_equal(face.log, planar.log)
    f, p = face.metrics.to_dict(), planar.metrics.to_dict()
    assert f.keys() == p.keys()
    assert all(nan_equal(f[k], p[k]) for k in f)
    np.testing.assert_array_equal(face.q_end, planar.q_end)
    assert offset.completed
    assert abs(offset.error[0, 0] + 0.02) < 1e-12  # it starts 2 cm off, as asked
    with pytest.raises(ValueError, match="kernel = 'c'"):
        run_spec(resolve(sc, "csmc"), kernel="c")
