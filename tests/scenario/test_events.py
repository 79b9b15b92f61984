"""Scenario events as settings: their checks against the run and the machine, the warning, the file.

Nothing here runs the loop (the runs are tests/simulation/test_events.py): a refusal comes on
construction, before any work, in one line naming ``events[i].field``, the value and the rule.
"""

from __future__ import annotations

import dataclasses
import warnings

import pytest

from uvms.config import loads_general
from uvms.config.template import general_template
from uvms.fields import Invalid
from uvms.model.multibody.backend import CORE
from uvms.models import preset
from uvms.scenario import Payload, ThrusterLoss, spatial
from uvms.scenario.events import PayloadWarning
from uvms.simulation.general import pack_general, resolve_general, upward_force


def refused(**changes: object) -> str:
    with pytest.raises(Invalid) as info:
        spatial(duration=1.0, **changes)
    message = str(info.value)
    assert "\n" not in message, "one line"
    return message


def test_events_are_read_from_tables_and_kept_as_given() -> None:
    sc = spatial(
        duration=1.0,
        events=[
            {"kind": "payload", "time": 0.5, "mass": 0.5, "volume": 1.94e-4},
            ThrusterLoss(0.2, "T2", True),
        ],
    )
    assert sc.events == (Payload(0.5, 0.5, 1.94e-4), ThrusterLoss(0.2, "T2", told=True))
    assert sc.payload() == Payload(0.5, 0.5, 1.94e-4)
    assert sc.event_period(Payload(0.5, 0.5)) == 50  # 0.5 s at 10 ms: on the grid, exact
    assert sc.event_period(Payload(0.005, 0.5)) == 0  # inside the first period: from its start
    assert spatial(events=[]).events is None


@pytest.mark.parametrize(
    ("events", "field", "words"),
    [
        ([Payload(1.0, 0.5)], "events[0].time = 1.0", "0 < time < duration = 1 s"),
        ([{"kind": "payload", "time": 0.0, "mass": 0.5}], "events[0].time = 0", "greater than 0"),
        ([Payload(0.5, 0.5, frame="gripper")], 'events[0].frame = "gripper"', "must be a frame of"),
        ([ThrusterLoss(0.5, 8)], "events[0].thruster = 8", "an index 0-7 or a name"),
        ([ThrusterLoss(0.5, "T9")], 'events[0].thruster = "T9"', "(T1, T2, T3, T4, T5, T6, T7, T8)"),
        (
            [Payload(0.2, 0.5), Payload(0.4, 0.5)],
            'events[1].kind = "payload"',
            "at most one event of each kind",
        ),
        ([{"kind": "leak", "time": 0.5}], 'events[0].kind = "leak"', "'payload', 'thruster_loss'"),
        ([{"time": 0.5}], "events[0].kind is missing", "'payload', 'thruster_loss'"),
    ],
)
def test_an_event_the_run_cannot_have_is_refused_naming_its_field(
    events: list, field: str, words: str
) -> None:
    message = refused(events=events)
    assert f"GeneralScenario.{field}" in message
    assert words in message


def test_a_thruster_loss_needs_thrusters() -> None:
    message = refused(events=[ThrusterLoss(0.5, 0)], actuation="direct")
    assert "GeneralScenario.events[0].thruster = 0: needs a machine actuated by thrusters" in message
    assert "actuation = direct" in message
    message = refused(model="alpha5-fixed", events=[ThrusterLoss(0.5, 0)])
    assert "'alpha5-fixed' (fixed base): it has none" in message


def test_a_thruster_loss_that_leaves_a_direction_uncontrolled_is_refused() -> None:
    spec = preset("bluerov2-heavy-alpha")
    # Four horizontal thrusters and one vertical: losing the vertical one loses heave.
    five = dataclasses.replace(
        spec, thrusters=spec.thrusters[:5], thruster_dofs=("surge", "sway", "heave", "yaw")
    )
    spatial(model=five, duration=1.0, events=[ThrusterLoss(0.5, "T1")])  # the others still span them
    message = refused(model=five, events=[ThrusterLoss(0.5, "T5")])
    assert 'events[0].thruster = "T5": the other thrusters' in message
    assert "cannot control surge, sway, heave, yaw (allocation rank 3 of 4 without 'T5')" in message


def test_a_payload_heavier_than_the_thrust_is_warned_with_the_numbers() -> None:
    sc = spatial(duration=1.0, events=[Payload(0.5, 40.0)])
    up = upward_force(sc, sc.spec())
    assert up > 0.0
    with pytest.warns(PayloadWarning) as caught:
        pack_general(resolve_general(sc, "csmc"))
    message = str(caught[0].message)
    spec = sc.spec()
    rho, g = spec.water.density, spec.water.gravity
    wet = sum((b.mass - rho * b.volume) * g for b in spec.bodies) + 40.0 * g  # the whole machine, down
    assert wet > up
    assert (
        f"events[0]: the payload's wet weight of {40.0 * g:.3g} N makes 'bluerov2-heavy-alpha' {wet:.3g} N"
        in message
    )
    assert f"above the {up:.3g} N of upward force its thrusters can give: it will sink" in message
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pack_general(resolve_general(spatial(duration=1.0, events=[Payload(0.5, 0.5, 1.94e-4)]), "csmc"))


def test_a_payload_on_the_planar_closed_forms_runs_on_the_core() -> None:
    from uvms.scenario import paper

    sc = paper(duration=1.0).to_general().replace(events=(Payload(0.5, 1.0, frame="end_effector"),))
    C, true, _ = pack_general(resolve_general(sc, "csmc"))
    assert true.info[0]["backend"] == CORE
    assert len(true.bodies) == 2 * int(true.info[0]["nb"]), "the bodies before and after the payload"
    assert C[0]["payload_k"] == round(0.5 / sc.control_period)
    with pytest.raises(ValueError, match="backend = 'planar': a payload event changes the plant's bodies"):
        pack_general(resolve_general(sc, "csmc"), backend="planar")


def test_a_general_scenario_file_takes_events_as_an_array_of_tables() -> None:
    text = (
        general_template()
        + """
[[scenario.events]]
kind = "payload"
time = 20.0
mass = 0.5
volume = 1.94e-4

[[scenario.events]]
kind = "thruster_loss"
time = 25.0
thruster = "T1"
told = true
"""
    )
    config = loads_general(text, "f.toml")
    assert config.scenario.events == (Payload(20.0, 0.5, 1.94e-4), ThrusterLoss(25.0, "T1", told=True))
    with pytest.raises(ValueError, match=r"f.toml: scenario.events\[0\].time = 70.0: must be inside the run"):
        loads_general(text.replace("time = 20.0", "time = 70.0"), "f.toml")
