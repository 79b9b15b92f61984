"""Spatial scenario files: the template loads back to ``spatial()``, and every bad input is named.

A file is spatial when its ``[scenario]`` has a ``model`` key; it holds a ``GeneralScenario``, the
gains of every controller per task axis and the observer's Γ (``uvms.config.spatial``).
"""

from __future__ import annotations

import re
import shutil
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tests.config.test_bad_input import bad_value
from uvms import fields
from uvms.atomic import json_safe
from uvms.comparison import SPATIAL_LABELS
from uvms.config import (
    Config,
    ConfigError,
    SpatialConfig,
    default_spatial_config,
    load,
    load_file,
    load_spatial,
    loads,
    loads_spatial,
    planar_template,
    scenario_kind,
    spatial_template,
    spatial_to_dict,
    to_toml,
)
from uvms.config.general import Axes
from uvms.config.template import file_tables
from uvms.config.toml import dumps
from uvms.controllers import REGISTRY
from uvms.controllers.base import per_axis_fields
from uvms.errors import SimulationDiverged
from uvms.fields import NumberMap, Optional, PerJoint, Shape
from uvms.scenario import spatial
from uvms.scenario.events import EventList
from uvms.scenario.general import (
    SPATIAL_GAINS,
    SPATIAL_OBSERVER_GAMMA,
    SPATIAL_OBSERVER_SCHEDULED,
    PerCoordinate,
    Text,
)
from uvms.simulation.closed_loop import make_label, parse_label
from uvms.simulation.general import resolve_general, run_general, simulate_general

pytestmark = pytest.mark.filterwarnings("ignore::uvms.controllers.GainWarning")

SOURCE = "bad.toml"
PRESET = resources.files("uvms.models") / "presets" / "bluerov2-heavy-alpha.toml"


def _data() -> dict[str, Any]:
    return spatial_to_dict(default_spatial_config())


def _messages(data: dict[str, Any], folder: Path | None = None) -> list[str]:
    with pytest.raises(ConfigError) as info:
        loads_spatial(dumps(data), SOURCE, folder)
    return info.value.messages


# --- the template and the round trip ---------------------------------------------------------------


def test_the_template_loads_back_to_the_built_in_spatial_scenario_exactly() -> None:
    text = spatial_template()
    config = loads_spatial(text)
    assert config == default_spatial_config()
    assert config.scenario == spatial()
    assert config.observer_gamma == SPATIAL_OBSERVER_GAMMA
    # and it runs as the built-in one: every label packs the same gains, bit for bit
    for key in REGISTRY:
        for observer in ("none", "do"):
            label = make_label(key, observer)
            gamma = config.observer_gamma if observer == "do" else None
            from_file = resolve_general(config.scenario, label, gains=config.gains[key], observer_gamma=gamma)
            built_in = resolve_general(spatial(), label)
            np.testing.assert_array_equal(from_file.gains, built_in.gains)
            np.testing.assert_array_equal(from_file.gamma, built_in.gamma)


def test_the_template_documents_every_setting_with_its_unit() -> None:
    text = spatial_template()
    for line in (
        'model = "bluerov2-heavy-alpha"',
        "# Speed of the current [m/s]; 0.3 (0.2-0.5).",
        "[scenario.thrusters]",
        "# time_constant = 0.05",  # optional: shown commented out
        "# period = 30.0",  # the helix's parameters, each optional
        "[gains.ctc]",
        "# kp = 36.0",  # a per-axis gain at the task's default: shown commented out
        "# Gamma = [1.0, 15.0, 25.0]",  # and Γ at its form's
        '# form = "diagonal"',
    ):
        assert line in text
    for table in file_tables("spatial"):
        for s in fields.settings(table.cls):
            if s.table is None and s.doc is not None and s.doc.unit:
                assert f"[{s.doc.unit}]" in text, s.name


def test_to_toml_of_a_changed_config_loads_back_equal() -> None:
    config = default_spatial_config()
    changed = config.replace(
        scenario=config.scenario.replace(
            path="lemniscate", path_params={"period": 20.0}, current_direction=200.0, task_dim=2
        ),
        gains={**config.gains, "csmc": {**config.gains["csmc"], "K": (1.0, 3.0)}},
        observer_gamma=(2.0, 4.0),
    )
    assert loads_spatial(to_toml(changed)) == changed
    assert loads_spatial(to_toml(changed, annotate=True)) == changed


def _without_noise(text: str) -> str:
    """A general scenario file's text with its ``[scenario.noise]`` table (and its comment) cut out."""
    data = tomllib.loads(text)
    assert "noise" in data["scenario"], "the template writes the resolved noise"
    del data["scenario"]["noise"]
    return dumps(data)


@pytest.mark.parametrize(
    "model", ["paper-planar", "paper-planar-thrusters", "bluerov2-heavy-alpha", "alpha5-fixed"]
)
def test_a_file_without_a_noise_table_runs_the_machines_zero_mean_preset(model: str) -> None:
    """A file left without ``[scenario.noise]`` is the file run with ``--noise zero-mean``."""
    from uvms.config.overrides import with_options
    from uvms.scenario import SensorNoise
    from uvms.scenario import paper as planar_paper

    text = spatial_template(model)  # --model NAME: the machine's defaults, the noise written out
    left_out = loads_spatial(_without_noise(text))
    assert left_out == loads_spatial(text)
    assert left_out.scenario == with_options(left_out.scenario, {"noise": "zero-mean"})
    if model.startswith("paper-planar"):  # the paper's zero-mean sensors, as the planar file draws them
        assert left_out.scenario.noise == planar_paper(noise="zero-mean").to_general().noise
    else:  # the documented sensor levels, as before
        assert left_out.scenario.noise == SensorNoise()
    shown = to_toml(left_out)  # `uvms scenario show`: the noise written out, and it reads back equal
    assert "[scenario.noise]" in shown
    assert loads_spatial(shown) == left_out


def test_a_noise_table_given_in_a_file_still_names_every_key() -> None:
    data = tomllib.loads(spatial_template("paper-planar"))
    data["scenario"]["noise"] = {"yaw": 0.3}
    messages = _messages(data)
    assert f"{SOURCE}: scenario.noise.position is missing: give a finite number >= 0" in messages
    assert not any("yaw" in m or "coordinate_std" in m for m in messages), messages
    data["scenario"]["noise"] = 3
    (message,) = _messages(data)
    assert message.startswith(f"{SOURCE}: scenario.noise = 3: must be a table (SensorNoise: position, "), (
        message
    )


def test_a_file_is_spatial_by_its_model_key(tmp_path: Path) -> None:
    planar, spatial_file = tmp_path / "p.toml", tmp_path / "s.toml"
    planar.write_text(planar_template(), encoding="utf-8")
    spatial_file.write_text(spatial_template(), encoding="utf-8")
    assert scenario_kind(planar) == "planar"
    assert scenario_kind(spatial_file) == "spatial"
    assert isinstance(load(planar), Config)  # the one entry point reads either form
    assert load(spatial_file) == default_spatial_config()
    with pytest.raises(ConfigError) as info:  # the planar loader says what it was given, in one line
        load_file(spatial_file)
    (message,) = info.value.messages
    assert message.startswith(f"{spatial_file}: a general scenario file (its [scenario] names its machine")
    assert "(scenario.model)" in message
    with pytest.raises(ConfigError) as info:  # and the general one
        load_spatial(planar)
    (message,) = info.value.messages
    assert message.startswith(f"{planar}: a paper-planar scenario file (no model")
    assert "(params, scenario.actuators, scenario.current, ...)" in message


@pytest.mark.parametrize(
    ("extra", "named"),
    [
        ({"params": {}}, "scenario.model (general: [scenario] model names the machine) with params"),
        (
            {"scenario": {"trajectory": {}}},
            "scenario.model (general: [scenario] model names the machine) with scenario.trajectory",
        ),
    ],
)
def test_a_file_mixing_the_two_forms_is_refused_in_one_line_naming_the_keys(
    tmp_path: Path, extra: dict[str, Any], named: str
) -> None:
    data = spatial_to_dict(default_spatial_config())
    for key, value in extra.items():
        data[key] = {**data.get(key, {}), **value}
    path = tmp_path / "mixed.toml"
    path.write_text(dumps(data), encoding="utf-8")
    for reader in (load, load_file, load_spatial, scenario_kind):
        with pytest.raises(ConfigError) as info:
            reader(path)
        (message,) = info.value.messages
        assert message.startswith(f"{path}: mixes the two forms of a scenario file: ")
        assert named in message


# --- the model: a preset, or a file read from the scenario file's folder ---------------------------


def test_a_relative_model_file_is_read_from_the_scenario_files_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "study"
    folder.mkdir()
    shutil.copyfile(str(PRESET), folder / "rov.toml")
    data = _data()
    data["scenario"]["model"] = "rov.toml"
    (folder / "s.toml").write_text(dumps(data), encoding="utf-8")
    monkeypatch.chdir(tmp_path)  # not the file's folder
    config = load_spatial(Path("study") / "s.toml")
    assert config.scenario.model == str(folder / "rov.toml")
    assert config.scenario.spec().thrusters == spatial().spec().thrusters
    # stored resolved: what `scenario show` prints loads from anywhere
    monkeypatch.chdir(folder)
    assert loads_spatial(to_toml(config), "shown", tmp_path / "elsewhere") == config


def test_a_missing_model_file_names_the_field_the_value_and_where_it_was_looked_for(tmp_path: Path) -> None:
    data = _data()
    data["scenario"]["model"] = "no-such-model.toml"
    (message,) = _messages(data, tmp_path)
    assert message.startswith(f'{SOURCE}: scenario.model = "no-such-model.toml": must be a preset (')
    assert "bluerov2-heavy-alpha" in message
    assert str(tmp_path / "no-such-model.toml") in message


def test_a_model_file_with_a_non_monotone_thrust_curve_is_refused_naming_it(tmp_path: Path) -> None:
    model = tomllib.loads(PRESET.read_text(encoding="utf-8"))
    thrust = model["curves"]["t200_16v"]["thrust"]
    thrust[3], thrust[4] = thrust[4], thrust[3]  # -29.36 before -32.47: the curve goes down
    text = PRESET.read_text(encoding="utf-8")
    old = "thrust = " + fields.format_value(tomllib.loads(text)["curves"]["t200_16v"]["thrust"])
    assert old in text
    (tmp_path / "bent.toml").write_text(text.replace(old, "thrust = " + fields.format_value(thrust)))
    data = _data()
    data["scenario"]["model"] = "bent.toml"
    data["scenario"]["end_effector"] = "nowhere"  # checked against the model: not reported as well
    data["scenario"]["duration"] = -1.0  # the rest of the file is still checked
    messages = _messages(data, tmp_path)
    assert len(messages) == 2, messages
    model_line = next(m for m in messages if "scenario.model" in m)
    assert model_line.startswith(f'{SOURCE}: scenario.model = "bent.toml": the model file does not load: ')
    assert "monotone" in model_line
    assert "thrust[4]" in model_line
    assert any(m.startswith(f"{SOURCE}: scenario.duration = -1.0: must be") for m in messages)


# --- bad values: the field, the value and the rule -------------------------------------------------


def test_an_unknown_key_is_refused_with_the_nearest_one() -> None:
    data = _data()
    data["scenario"]["curent_speed"] = 0.4
    data["scenario"]["thrusters"]["lag"] = 0.1
    data["gains"]["lqr"] = {"kp": 1.0}  # no such controller
    data["extra"] = {}
    messages = _messages(data)
    assert f"{SOURCE}: unknown key 'scenario.curent_speed'; did you mean 'current_speed'?" in messages
    assert any(m.startswith(f"{SOURCE}: unknown key 'scenario.thrusters.lag'") for m in messages)
    assert any(m.startswith(f"{SOURCE}: unknown key 'gains.lqr'") for m in messages)
    assert any(m.startswith(f"{SOURCE}: unknown key 'extra'") for m in messages)
    assert len(messages) == 4


@pytest.mark.parametrize(
    ("key", "value", "rule"),
    [
        ("thrust_fraction", 1.5, "must be <= 1"),
        ("thrust_fraction", 0.0, "must be greater than 0"),
        ("allocation", "clip", "must be one of 'pseudo-inverse', 'bounded'"),
        ("time_constant", 1.0, "must be less than 1"),
        ("saturation_warning", -0.1, "must be greater than or equal to 0"),
    ],
)
def test_a_bad_thruster_setting_is_named(key: str, value: Any, rule: str) -> None:
    data = _data()
    data["scenario"]["thrusters"][key] = value
    assert _messages(data) == [f"{SOURCE}: scenario.thrusters.{key} = {fields.show(value)}: {rule}"]


@pytest.mark.parametrize("period", [0.0, -2.0])
def test_a_helix_with_a_zero_or_negative_period_is_refused(period: float) -> None:
    data = _data()
    data["scenario"]["path_params"] = {"period": period}
    assert _messages(data) == [f"{SOURCE}: scenario.path_params.period = {period!r}: the period must be > 0"]


def test_a_path_parameter_of_another_kind_is_an_unknown_key() -> None:
    data = _data()
    data["scenario"]["path_params"] = {"tilt": 0.1}  # a lemniscate's
    (message,) = _messages(data)
    assert message.startswith(
        f"{SOURCE}: unknown key 'scenario.path_params.tilt' (not a parameter of a helix"
    )


def test_gains_of_the_wrong_length_for_the_task_are_named_with_the_task_dimension() -> None:
    data = _data()
    data["gains"]["csmc"]["K"] = [1.0, 2.0]
    data["observer"]["do"]["Gamma"] = [1.0, 2.0, 3.0, 4.0]
    rule = "must be one number or 3 numbers (task_dim = 3: one per task axis)"
    assert _messages(data) == [
        f"{SOURCE}: gains.csmc.K = [1.0, 2.0]: {rule}",
        f"{SOURCE}: observer.do.Gamma = [1.0, 2.0, 3.0, 4.0]: {rule}",
    ]
    data["scenario"]["task_dim"] = 2  # now the gain fits and Γ does not
    (message,) = _messages(data)
    assert message.startswith(f"{SOURCE}: observer.do.Gamma = [1.0, 2.0, 3.0, 4.0]: must be one number or 2")


def test_a_rule_joining_gains_is_checked_per_axis() -> None:
    data = _data()
    data["gains"]["nftsmc"]["p"] = 7  # p/q = 7/3 > 2
    (message,) = _messages(data)
    assert message.startswith(f"{SOURCE}: gains.nftsmc.")
    assert "p/q" in message or "7" in message


def test_every_problem_is_reported_at_once_one_line_each() -> None:
    data = _data()
    data["scenario"]["current_speed"] = -0.2
    data["scenario"]["noise"]["dvl"] = "high"
    data["gains"]["ctc"]["kp"] = [1.0, -1.0, 1.0]
    data["observer"]["do"]["Gamma"] = 0.0
    messages = _messages(data)
    assert messages == [
        f"{SOURCE}: scenario.current_speed = -0.2: must be greater than or equal to 0",
        f'{SOURCE}: scenario.noise.dvl = "high": must be a finite number >= 0',
        f"{SOURCE}: gains.ctc.kp[1] = -1.0: must be greater than 0",
        f"{SOURCE}: observer.do.Gamma = 0.0: must be greater than 0",
    ]


def _bad(shape: Shape, default: Any) -> tuple[Any, str]:
    """A value that breaks ``shape`` (the planar file's cases, and the spatial file's own shapes)."""
    if isinstance(shape, Optional):  # a key that may be left out (a per-axis gain, Γ, the form)
        return _bad(shape.shape, default)
    if isinstance(shape, Axes):
        item, _ = bad_value(shape.element, 0.0)
        return [1.0, 1.0, item], "[2]"  # task_dim = 3 numbers, the last one bad
    if isinstance(shape, PerCoordinate):
        item, _ = bad_value(shape.element, 1.0)
        return [1.0, 1.0, item], "[2]"  # one per coordinate of a planar base, the last one bad
    if isinstance(shape, PerJoint):
        item, _ = bad_value(shape.element, 0.0)
        return [1.0, 1.0, 1.0, item], "[3]"  # one per joint of the Alpha, the last one bad
    if isinstance(shape, NumberMap) and not default:  # the path's parameters, all left at their defaults
        return {"r": "x"}, ".r"
    if isinstance(shape, Text):  # a name, or the machine (a name, a file or a ModelSpec): empty is bad
        return "", ""
    if isinstance(shape, EventList):  # the events: an item that is not an event table
        return [1.0], "[0]"
    return bad_value(shape, default)


SETTINGS = [
    pytest.param(table.path, s, id=f"{'.'.join(table.path)}.{s.name}")
    for table in file_tables("spatial")
    for s in fields.settings(table.cls)
    if s.shape is not None
]


def test_every_setting_of_the_spatial_file_has_a_case() -> None:
    names = {f"{'.'.join(p.values[0])}.{p.values[1].name}" for p in SETTINGS}
    assert len(names) > 45
    for name in (
        "scenario.model",
        "scenario.thrusters.allocation",
        "gains.nftsmc.p",
        "observer.do.Gamma",
        "observer.do.form",
    ):
        assert name in names


@pytest.mark.parametrize(("path", "setting"), SETTINGS)
def test_each_bad_value_is_named_by_the_file_the_field_the_value_and_the_rule(
    path: tuple[str, ...], setting: fields.Setting
) -> None:
    data = _data()
    target: Any = data
    for part in path:
        target = target[part]
    value, under = _bad(setting.shape, target.get(setting.name))  # type: ignore[arg-type]
    target[setting.name] = value
    shown = fields.show(value[-1] if under.startswith("[") else value[under[1:]] if under else value)
    messages = _messages(data)
    assert len(messages) == 1, messages
    where = ".".join((*path, setting.name)) + under
    assert re.match(
        rf"{re.escape(SOURCE)}: {re.escape(where)} = {re.escape(shown)}: (must be|the )", messages[0]
    ), messages[0]


def test_the_config_refuses_gains_of_the_wrong_length_from_python_too() -> None:
    config = default_spatial_config()
    with pytest.raises(
        fields.Invalid, match=r"GeneralConfig\.gains\.csmc\.K = \[1\.0, 2\.0\]: must be one number or 3"
    ):
        SpatialConfig(gains={**config.gains, "csmc": {"K": [1.0, 2.0]}})
    with pytest.raises(ConfigError):
        loads("[scenario]\nmodel = 1\n")  # the planar loader refuses a spatial file


def test_the_observers_gain_defaults_to_the_tasks_axes_and_is_checked_from_python() -> None:
    assert SpatialConfig().observer_gamma == SPATIAL_OBSERVER_GAMMA[:3]
    assert SpatialConfig(scenario=spatial(task_dim=2)).observer_gamma == SPATIAL_OBSERVER_GAMMA[:2]
    assert SpatialConfig(observer_gamma=5.0).observer_gamma == (5.0, 5.0, 5.0)  # type: ignore[arg-type]
    with pytest.raises(fields.Invalid) as info:
        SpatialConfig(observer_gamma=(1.0, -1.0, 2.0))
    assert str(info.value) == "GeneralConfig.observer_gamma[1] = -1.0: must be greater than 0"


# --- the pose task (task_dim = 6) and the observer gain's form --------------------------------------

POSE_TEXT = (
    spatial_template().replace("task_dim = 3", "task_dim = 6").replace("duration = 60.0", "duration = 1.0")
)


def _pose_data() -> dict[str, Any]:
    data = tomllib.loads(POSE_TEXT)
    assert data["scenario"]["task_dim"] == 6
    assert data["scenario"]["duration"] == 1.0
    return data


def _metrics(run: Any) -> tuple[str, float, dict[str, Any]]:
    """A resolved run's status, end time and metrics (a diverged run's too: over the time it ran)."""
    try:
        result = run_general(run)
    except SimulationDiverged as exc:
        result = exc.result
    return result.status, result.t_end, _plain(result)


def _plain(result: Any) -> dict[str, Any]:
    """A result's metrics with NaN (not measured) as None, so that two equal runs compare equal."""
    return json_safe(result.metrics.to_dict())  # type: ignore[no-any-return]


def _from_file(config: SpatialConfig, label: str, seed: int) -> Any:
    """``label`` resolved from a file's config as ``uvms simulate --scenario FILE`` resolves it."""
    controller, observer = parse_label(label)
    return resolve_general(
        config.scenario,
        label,
        seed=seed,
        gains=config.gains[controller],
        observer_gamma=config.observer_gamma if observer == "do" else None,
        observer_gain=config.observer_gain,
    )


@pytest.mark.parametrize("joint_disturbance", [None, 0.0], ids=["as-written", "no-joint-disturbance"])
def test_the_template_with_task_dim_6_is_the_python_pose_task_bit_for_bit(joint_disturbance: Any) -> None:
    # Only task_dim (and a short duration) changed: every label runs what simulate_general runs.
    # With the default joint disturbance every label but ctc diverges within 0.5 s on the pose task
    # (docs/spatial.md, "Not yet good on the full scenario"), so the runs are also compared without it,
    # where the comparison's labels complete.
    text = POSE_TEXT
    scenario = spatial(task_dim=6, duration=1.0)
    if joint_disturbance is not None:
        assert "joint_disturbance = 0.05\n" in text
        text = text.replace("joint_disturbance = 0.05\n", f"joint_disturbance = {joint_disturbance}\n")
        scenario = scenario.replace(joint_disturbance=joint_disturbance)
    config = loads_spatial(text)
    assert config.scenario == scenario
    assert config.observer_gain == "scheduled"
    assert config.observer_gamma == SPATIAL_OBSERVER_SCHEDULED
    assert config == SpatialConfig(scenario=scenario)  # the Python defaults of a pose config
    seed = 3
    for key in REGISTRY:
        for observer in ("none", "do"):
            label = make_label(key, observer)
            from_file = _from_file(config, label, seed)
            built_in = resolve_general(scenario, label, seed=seed)
            np.testing.assert_array_equal(from_file.gains, built_in.gains)
            assert from_file.observer_gain == built_in.observer_gain == "scheduled"
            np.testing.assert_array_equal(from_file.gamma, built_in.gamma)
            status, t_end, metrics = _metrics(from_file)
            if status == "completed":
                alone = simulate_general(scenario, label, seed=seed)
                assert (alone.status, alone.t_end, json_safe(alone.metrics.to_dict())) == (
                    status,
                    t_end,
                    metrics,
                )
            else:
                with pytest.raises(SimulationDiverged) as info:
                    simulate_general(scenario, label, seed=seed)
                alone = info.value.result
                assert (alone.status, alone.t_end, json_safe(alone.metrics.to_dict())) == (
                    status,
                    t_end,
                    metrics,
                )
            assert metrics["rms_orientation_deg"] is not None  # a pose task's run
            if joint_disturbance == 0.0 and label in SPATIAL_LABELS:  # csmc+do ... diverge there too
                assert status == "completed", label


def test_a_pose_file_keeps_the_orientation_rows_defaults_when_they_differ(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # A gain the file leaves out is the task's default on each row, not the position rows' number
    # on all six: with orientation defaults unlike the position ones, the rows differ as in Python.
    from dataclasses import replace

    import uvms.simulation.defaults as D

    def tripled(key: str) -> dict[str, float]:  # a controller without spatial defaults: its type's
        gains = SPATIAL_GAINS.get(key) or {
            name: getattr(REGISTRY[key].gains(), name)[0] for name in per_axis_fields(REGISTRY[key].gains)
        }
        return {name: 3.0 * v for name, v in gains.items()}

    orientation = {key: tripled(key) for key in REGISTRY}
    monkeypatch.setattr(D, "SPATIAL", replace(D.SPATIAL, orientation_gains=orientation))
    config = loads_spatial(POSE_TEXT)
    for key in REGISTRY:
        from_file = _from_file(config, key, 0).gains
        built_in = resolve_general(spatial(task_dim=6), key).gains
        np.testing.assert_array_equal(from_file, built_in)
        assert not np.array_equal(from_file[3:], from_file[:3]), key  # the orientation rows' own
    shown = to_toml(config)  # `scenario show` writes them, and the file loads back the same
    assert loads_spatial(shown) == config
    # a one-number gain in the file is that number on every axis, as on the other tasks
    data = _pose_data()
    data["gains"]["csmc"]["K"] = 2.5
    np.testing.assert_array_equal(_from_file(loads_spatial(dumps(data)), "csmc", 0).gains[:, 0], [2.5] * 6)


def test_a_pose_file_with_the_rate_form_runs_as_python_with_that_form() -> None:
    data = _pose_data()
    data["observer"]["do"] = {"form": "rate", "Gamma": 3.0}
    config = loads_spatial(dumps(data))
    assert config.observer_gain == "rate"
    assert config.observer_gamma == (3.0,) * 6
    scenario = spatial(task_dim=6, duration=1.0)
    for label in ("nftsmc+do", "csmc+do"):
        from_file = _from_file(config, label, 1)
        python = resolve_general(scenario, label, seed=1, observer_gain="rate", observer_gamma=3.0)
        assert from_file.observer_gain == "rate"
        np.testing.assert_array_equal(from_file.gamma, python.gamma)
        assert _metrics(from_file) == _metrics(python)
        scheduled = resolve_general(scenario, label, seed=1)  # the default form runs otherwise
        assert _metrics(from_file) != _metrics(scheduled)
    assert loads_spatial(to_toml(config)) == config
    assert 'form = "rate"' in to_toml(config)


def test_the_form_is_kept_and_written_on_a_position_task_too() -> None:
    data = _data()
    data["observer"]["do"] = {"form": "scheduled"}  # Γ left out: the form's default, γ = 5/s
    config = loads_spatial(dumps(data))
    assert config.observer_gain == "scheduled"
    assert config.observer_gamma == SPATIAL_OBSERVER_SCHEDULED[:3]
    run = _from_file(config, "nftsmc+do", 0)
    np.testing.assert_array_equal(
        run.gamma, resolve_general(spatial(), "nftsmc+do", observer_gain="scheduled").gamma
    )
    assert loads_spatial(to_toml(config)) == config
    # left out on a position task: the diagonal form, Γ in kg/s as before
    assert default_spatial_config().observer_gain == "diagonal"
    assert "form" not in spatial_to_dict(default_spatial_config())["observer"]["do"]


def test_an_unknown_form_is_named_with_the_allowed_ones() -> None:
    data = _pose_data()
    data["observer"]["do"]["form"] = "fast"
    assert _messages(data) == [
        f"{SOURCE}: observer.do.form = \"fast\": must be one of 'diagonal', 'rate', 'scheduled'"
    ]
    with pytest.raises(fields.Invalid) as info:
        SpatialConfig(observer_gain="fast")
    assert (
        str(info.value)
        == "GeneralConfig.observer_gain = \"fast\": must be one of 'diagonal', 'rate', 'scheduled'"
    )


def test_a_pose_files_gamma_without_its_form_is_refused() -> None:
    # 3 kg/s (diagonal) or 3/s (scheduled, rate)? The file must say, as resolve_general makes Python say.
    data = _pose_data()
    data["observer"]["do"]["Gamma"] = 3.0
    (message,) = _messages(data)
    assert message.startswith(
        f"{SOURCE}: observer.do.form is missing: give one of 'diagonal', 'rate', 'scheduled', as "
        "observer.do.Gamma = 3.0 is given on a pose task (task_dim = 6): "
    )
    with pytest.raises(ValueError, match="needs observer_gain"):
        resolve_general(spatial(task_dim=6), "nftsmc+do", observer_gamma=3.0)
    with pytest.raises(fields.Invalid, match=r"^GeneralConfig\.observer_gain is missing: give one of"):
        SpatialConfig(scenario=spatial(task_dim=6), observer_gamma=3.0)  # type: ignore[arg-type]
    data["observer"]["do"]["form"] = "diagonal"  # named: Γ in kg/s on every axis
    assert loads_spatial(dumps(data)).observer_gamma == (3.0,) * 6
    data = _data()
    data["observer"]["do"]["Gamma"] = 3.0  # a position task's Γ without a form is the diagonal one's
    assert loads_spatial(dumps(data)).observer_gain == "diagonal"


def test_a_pose_files_gains_of_the_wrong_length_are_named_with_six() -> None:
    data = _pose_data()
    data["gains"]["csmc"]["K"] = [1.0, 2.0, 3.0]  # a position task's three
    data["gains"]["ctc"]["kp"] = [1.0] * 7
    data["observer"]["do"] = {"form": "rate", "Gamma": [1.0, 2.0, 3.0]}
    rule = "must be one number or 6 numbers (task_dim = 6: one per task axis)"
    assert _messages(data) == [  # seven is too many for any task; three, for this one
        f"{SOURCE}: gains.ctc.kp = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]: must be a finite number > 0, or a "
        "list of one per task axis (task_dim of them)",
        f"{SOURCE}: gains.csmc.K = [1.0, 2.0, 3.0]: {rule}",
        f"{SOURCE}: observer.do.Gamma = [1.0, 2.0, 3.0]: {rule}",
    ]
    data = _pose_data()
    data["gains"]["nftsmc"]["K"] = [1.0, 1.0, 1.0, 0.5, 0.5, 0.5]  # six: taken, row by row
    gains = _from_file(loads_spatial(dumps(data)), "nftsmc", 0).gains
    np.testing.assert_array_equal(gains[:, 0], [1.0, 1.0, 1.0, 0.5, 0.5, 0.5])


def test_another_observers_table_is_checked_and_reaches_its_runs() -> None:
    """``[observer.eso]`` comes from the registry (its gains type's fields), as ``[gains.KEY]`` does."""
    from uvms.comparison import compare

    data = _data()
    data["observer"]["eso"] = {"omega": [1.0, 2.0]}
    assert _messages(data) == [
        "bad.toml: observer.eso.omega = [1.0, 2.0]: must be one number or 3 numbers (task_dim = 3: one "
        "per task axis)"
    ]
    data["observer"]["eso"] = {"omega": [10.0, 20.0, 30.0]}
    config = loads_spatial(dumps(data))
    assert config.observer_gains == {"eso": {"omega": (10.0, 20.0, 30.0)}}
    assert loads_spatial(to_toml(config)) == config
    scenario = config.scenario.replace(duration=0.2)
    (from_file,) = compare(scenario, ["csmc+eso"], observer_gains=dict(config.observer_gains)).results
    python = simulate_general(scenario, "csmc+eso", observer_bandwidth=[10.0, 20.0, 30.0])
    assert from_file.run.bandwidth.tolist() == [10.0, 20.0, 30.0]
    assert repr(from_file.measures()) == repr(python.measures())  # NaN alike
    assert repr(from_file.measures()) != repr(
        simulate_general(scenario, "csmc+eso").measures()
    )  # not the default
