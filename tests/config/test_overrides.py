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
    """One rule for every machine: ``noise`` names a preset of the scenario's machine."""
    from uvms.scenario import SensorNoise, spatial

    base = spatial(noise=SensorNoise(position=0.05), duration=4.0)
    assert with_options(base, {}) == base
    off = with_options(base, {"noise": "off", "uncertainty": 0.1, "duration": 2.0})
    assert off.noise == SensorNoise.off()
    assert max(off.noise.q_std(10)) == 0.0  # exact sensors on every coordinate
    assert (off.uncertainty, off.duration) == (0.1, 2.0)
    assert with_options(base, {"noise": "zero-mean"}).noise == SensorNoise()  # the documented levels
    with pytest.raises(
        ValueError, match=r"^GeneralScenario\.noise = 'paper': a free base takes zero-mean or off"
    ):
        with_options(base, {"noise": "paper"})
    with pytest.raises(ValueError, match=r"^Scenario\.noise = 'loud': must be one of paper, zero-mean, off"):
        with_options(planar_paper(), {"noise": "loud"})


@pytest.mark.parametrize("name", ["zero-mean", "paper", "off"])
def test_a_planar_base_takes_the_papers_noise_presets_as_its_planar_file_does(name: str) -> None:
    """On ``paper-planar``, ``--noise NAME`` is the planar scenario's preset in its general form.

    The general file of the paper's scenario (``uvms scenario new``) and the built-in scenario
    then run the same noise under every ``--noise``; the paper's thruster variant, on the same
    planar base, takes the same presets.
    """
    from dataclasses import replace

    from uvms.scenario import paper

    base = paper(noise="off", duration=4.0)
    chosen = with_options(base, {"noise": name})
    assert chosen.noise == planar_paper(noise=name).to_general().noise  # every field, to the bit
    assert chosen == paper(noise=name, duration=4.0)
    on_thrusters = replace(base, model="paper-planar-thrusters")
    assert on_thrusters.noise_preset(name) == chosen.noise
    assert chosen.noise.q_mean(5, "planar")[:2].tolist() == ([0.01, 0.01] if name == "paper" else [0.0, 0.0])


def test_a_fixed_base_refuses_the_papers_noise_naming_its_base() -> None:
    from uvms.scenario import spatial

    arm = spatial(model="alpha5-fixed", duration=2.0)
    assert with_options(arm, {"noise": "off"}).noise == arm.noise_preset("off")
    with pytest.raises(ValueError, match=r"noise = 'paper': a fixed base takes zero-mean or off \(paper"):
        with_options(arm, {"noise": "paper"})
