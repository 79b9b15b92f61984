"""Options given explicitly beat the file: :func:`uvms.config.overrides.with_options`."""

from __future__ import annotations

import pytest

from uvms.config.overrides import RUN_OPTIONS, with_options
from uvms.scenario import Noise, planar_paper


def test_nothing_given_keeps_the_base() -> None:
    base = planar_paper(noise="off", uncertainty=0.4, duration=30.0, control_period=2e-3, log_period=0.02)
    assert with_options(base, {}) == base


def test_each_given_option_replaces_only_its_field() -> None:
    base = planar_paper(duration=30.0)
    changed = with_options(base, {"noise": "paper", "uncertainty": 0.5, "duration": 7.0})
    assert changed.noise == Noise.preset("paper")
    assert (changed.uncertainty, changed.duration) == (0.5, 7.0)
    assert changed.replace(noise=base.noise, uncertainty=base.uncertainty, duration=base.duration) == base


def test_a_coarser_step_slows_the_controller_and_keeps_the_log_a_whole_multiple() -> None:
    base = planar_paper(dt=1e-3, control_period=1e-3, log_period=0.01)
    changed = with_options(base, {"dt": 3e-3})
    assert changed.dt == 3e-3
    assert changed.control_period == 3e-3  # max(base period, dt)
    assert changed.log_period == pytest.approx(0.009)  # 3 control periods, the nearest to 0.01 s
    assert changed.controls_per_log() == 3


def test_a_given_control_period_wins_over_the_step() -> None:
    changed = with_options(planar_paper(), {"dt": 1e-3, "control_period": 5e-3})
    assert (changed.dt, changed.control_period, changed.log_period) == (1e-3, 5e-3, 0.01)


def test_unknown_option_and_bad_value_are_refused_naming_them() -> None:
    with pytest.raises(ValueError, match=r"unknown run option\(s\) \['bogus'\]"):
        with_options(planar_paper(), {"bogus": 1})
    with pytest.raises(ValueError, match=r"Scenario\.duration = -1"):
        with_options(planar_paper(), {"duration": -1.0})
    assert set(RUN_OPTIONS) <= {
        "noise",
        "uncertainty",
        "uncertainty_model",
        "duration",
        "dt",
        "control_period",
    }


def test_the_uncertainty_model_is_a_run_option() -> None:
    assert with_options(planar_paper(), {"uncertainty_model": "under"}).uncertainty_model == "under"
    with pytest.raises(ValueError, match='uncertainty_model = "sideways": must be one of'):
        with_options(planar_paper(), {"uncertainty_model": "sideways"})


def test_the_general_scenario_takes_the_same_options_by_its_own_noise_presets() -> None:
    """One rule for every machine: ``noise`` names a preset of the scenario's own noise type."""
    from uvms.scenario import SensorNoise, spatial

    base = spatial(noise=SensorNoise(position=0.05), duration=4.0)
    assert with_options(base, {}) == base
    off = with_options(base, {"noise": "off", "uncertainty": 0.1, "duration": 2.0})
    assert off.noise == SensorNoise.off()
    assert max(off.noise.q_std(10)) == 0.0  # exact sensors on every coordinate
    assert (off.uncertainty, off.duration) == (0.1, 2.0)
    assert with_options(base, {"noise": "zero-mean"}).noise == SensorNoise()  # the documented levels
    with pytest.raises(
        ValueError, match=r"^GeneralScenario\.noise = 'paper': the spatial scenario takes zero-mean"
    ):
        with_options(base, {"noise": "paper"})
    with pytest.raises(ValueError, match=r"^Scenario\.noise = 'loud': must be one of paper, zero-mean, off"):
        with_options(planar_paper(), {"noise": "loud"})
