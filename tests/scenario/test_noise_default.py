"""A general scenario's sensor noise left out is its machine's ``zero-mean`` preset.

The oracle on a planar base is the planar scenario itself: the paper's ``zero-mean`` noise
(:meth:`uvms.scenario.Noise.preset`) as the converter carries it into the general form
(``paper(noise="zero-mean").to_general()``), the noise a planar file's run draws; on a free or
fixed base it is :class:`SensorNoise`'s documented levels, as before (those runs are unchanged).
Nothing here runs the loop.
"""

from __future__ import annotations

import json

import pytest

from uvms import fields
from uvms.config.overrides import with_options
from uvms.fields import Invalid
from uvms.models import preset
from uvms.scenario import GeneralScenario, SensorNoise, spatial
from uvms.scenario import paper as planar_paper
from uvms.scenario.general import MACHINE_DEFAULTS, velocity_count

PLANAR = ("paper-planar", "paper-planar-thrusters")
OTHERS = ("bluerov2-heavy-alpha", "alpha5-fixed")


def _planar_zero_mean() -> SensorNoise:
    """The paper's ``zero-mean`` sensors in the general form, by the planar scenario's own conversion."""
    return planar_paper(noise="zero-mean").to_general().noise


@pytest.mark.parametrize("model", PLANAR)
def test_a_planar_base_left_without_noise_takes_the_papers_zero_mean_preset(model: str) -> None:
    sc = GeneralScenario(model=model)
    nv = velocity_count(preset(model))
    assert sc.noise == SensorNoise.preset("zero-mean", "planar", nv)
    assert sc.noise == _planar_zero_mean()  # the planar file's draw, per coordinate
    assert sc.noise != SensorNoise()  # not the BlueROV2's levels (yaw 0.5°, the encoders, rates)
    assert sc.noise.q_std(nv, "planar")[2] == pytest.approx(0.2 * 3.141592653589793 / 180)  # ψ: 0.2°
    assert max(sc.noise.v_std(nv, "planar")) == 0.0  # no rate noise
    assert with_options(sc, {"noise": "zero-mean"}) == sc  # --noise zero-mean changes nothing
    assert "noise" in MACHINE_DEFAULTS


@pytest.mark.parametrize("model", OTHERS)
def test_a_free_or_fixed_base_left_without_noise_keeps_the_documented_levels(model: str) -> None:
    sc = spatial(model=model)
    assert sc.noise == SensorNoise()  # as before: these runs are unchanged
    assert with_options(sc, {"noise": "zero-mean"}) == sc


def test_a_new_model_by_replace_takes_its_own_noise_unless_given() -> None:
    planar = spatial(model="paper-planar")
    assert planar.replace(model="bluerov2-heavy-alpha").noise == SensorNoise()
    assert spatial().replace(model="paper-planar").noise == _planar_zero_mean()
    assert planar.replace(model="paper-planar-thrusters").noise == _planar_zero_mean()
    given = SensorNoise(yaw=0.3)
    assert spatial(model="paper-planar", noise=given).replace(model="paper-planar-thrusters").noise == given
    assert spatial(noise=given).replace(model="paper-planar").noise == given
    assert spatial(noise=given).replace(duration=5.0).replace(model="alpha5-fixed").noise == given
    per_coordinate = _planar_zero_mean()  # given, five coordinates: refused on a ten-coordinate machine
    with pytest.raises(Invalid, match=r"noise\.coordinate_std = \[0\.01, .*\]: must be one number or 10"):
        spatial(model="paper-planar", noise=per_coordinate).replace(model="bluerov2-heavy-alpha")


def test_a_copy_by_another_change_keeps_the_machine_defaults_left_out() -> None:
    """``replace(duration=...).replace(model=...)`` is ``replace(duration=..., model=...)``."""
    chained = spatial(model="paper-planar").replace(duration=5.0).replace(model="bluerov2-heavy-alpha")
    assert chained == spatial(duration=5.0)
    assert (chained.noise, chained.task_dim, chained.actuation) == (SensorNoise(), 3, "thrusters")


@pytest.mark.parametrize("model", [*PLANAR, *OTHERS])
def test_the_plain_form_writes_the_resolved_noise_and_reads_back_equal(model: str) -> None:
    """``to_dict`` keeps the noise explicitly (as ``task_dim``): a stored scenario reads back the same."""
    sc = spatial(model=model, duration=4.0)
    plain = json.loads(json.dumps(sc.to_dict()))  # as sweep.json and run.json keep it
    assert plain["noise"] == fields.to_plain(sc.noise)
    back = fields.from_dict(GeneralScenario, plain)
    assert back == sc
    # Read back, the noise is given: another machine keeps it (a stored sweep resumes unchanged).
    other = "paper-planar-thrusters" if model in PLANAR else "bluerov2-heavy-alpha"
    assert back.replace(model=other).noise == sc.noise


def test_a_plain_table_given_in_part_takes_the_levels_for_the_keys_left_out() -> None:
    sc = fields.from_dict(GeneralScenario, {"model": "paper-planar", "noise": {"yaw": 0.3}})
    assert sc.noise == SensorNoise(yaw=0.3)
    assert fields.from_dict(GeneralScenario, {"model": "paper-planar"}).noise == _planar_zero_mean()
    assert (
        fields.from_dict(GeneralScenario, {"model": "paper-planar", "noise": None}).noise
        == _planar_zero_mean()
    )
    with pytest.raises(
        Invalid, match=r"^GeneralScenario\.noise = 3: must be a table \(SensorNoise: position,"
    ):
        spatial(noise=3)
