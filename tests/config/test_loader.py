"""Scenario files: round trips, every field reachable, and every mistake reported (file and field)."""

from __future__ import annotations

import dataclasses
import math
import tomllib
import warnings
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from uvms import fields
from uvms.config import (
    Config,
    ConfigError,
    default_config,
    from_dict,
    load_file,
    loads,
    planar_template,
    to_dict,
    to_toml,
)
from uvms.config.loader import file_type
from uvms.config.toml import dumps
from uvms.controllers import REGISTRY, CSMCGains, CTCGains, GainWarning, NFTSMCGains, NTSMCGains
from uvms.controllers.pid import PIDGains
from uvms.controllers.stsmc import STSMCGains
from uvms.observers import REGISTRY as OBSERVERS
from uvms.observers import DOGains
from uvms.params import ArmParams, LinkParams, UVMSParams, VehicleParams, WaterParams
from uvms.scenario import Actuators, Noise, NullSpace, Scenario, Trajectory

pytestmark = pytest.mark.filterwarnings("ignore::uvms.controllers.GainWarning")

SOURCE = "bad.toml"


def _default() -> Config:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return default_config()


DEFAULT = _default()
DEFAULT_DICT = tomllib.loads(to_toml(DEFAULT))


# --- round trips -------------------------------------------------------------------------------


def test_default_round_trips_through_toml(tmp_path: Path) -> None:
    path = tmp_path / "default.toml"
    path.write_text(to_toml(DEFAULT), encoding="utf-8")
    assert load_file(path) == DEFAULT
    assert loads(to_toml(DEFAULT)) == DEFAULT


def test_the_annotated_template_loads_to_the_default() -> None:
    text = planar_template()
    assert loads(text) == DEFAULT
    assert "# Rigid-body mass m [kg]. ODIN dynamics file." in text
    assert "# limits = [" in text  # the optional keys are shown, commented out


def test_a_modified_config_round_trips() -> None:
    s = DEFAULT.scenario
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        nftsmc = NFTSMCGains(K=(3.0, 4.0), gamma=1.9)
    params = dataclasses.replace(
        s.params,
        vehicle=dataclasses.replace(s.params.vehicle, mass=120.5),
        arm=ArmParams(base_offset=(0.2, 0.1), links=(LinkParams(length=0.8, com=0.3), LinkParams())),
        water=WaterParams(density=1025.0, drag_points=4),
    )
    scenario = s.replace(
        params=params,
        current=(0.3, -0.1),
        noise=Noise(mean=(0.01, 0.0, 0.0, 0.0, 0.0), velocity_std=(0.1, 0.0, 0.0, 0.0, 0.0)),
        uncertainty=0.45,
        trajectory=Trajectory("circle", {"r": 0.5}),
        null_space=NullSpace(mode="damping", posture=(0.0, 0.0, 0.1, 0.5, -0.5)),
        actuators=Actuators(limits=(150.0, 150.0, 50.0, 30.0, 30.0), time_constant=0.2),
        duration=12.5,
        dt=5e-4,
    )
    config = Config(
        scenario=scenario,
        gains={
            "csmc": CSMCGains(lam=2.0),
            "ntsmc": NTSMCGains(p=7, q=5),
            "nftsmc": nftsmc,
            "ctc": CTCGains(kp=(2.0, 3.0)),
            "stsmc": STSMCGains(L=(0.3, 0.4), c1=4.0),
            "pid": PIDGains(Kp=(300.0, 200.0), Ki=0.0, c_d=0.5),
        },
        observer=DOGains(Gamma=(50.0, 80.0), coupling=False),
    )
    assert config != DEFAULT
    assert loads(to_toml(config)) == config
    assert from_dict(to_dict(config)) == config


def test_a_number_means_both_axes() -> None:
    data = to_dict(DEFAULT)
    data["gains"]["csmc"]["K"] = 3
    assert loads(dumps(data)).gains["csmc"].K == (3.0, 3.0)


# --- every field reachable ---------------------------------------------------------------------


def _names(cls: Any) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)}


@pytest.mark.parametrize(
    ("path", "cls", "leave_out"),
    [
        (
            ("scenario",),
            Scenario,
            {"params", "uncertainty_model", "uncertainty_weights", "hf_cutoff"},
        ),  # None
        (("scenario", "noise"), Noise, set()),
        (("scenario", "trajectory"), Trajectory, set()),
        (("scenario", "null_space"), NullSpace, {"posture"}),  # None: left out
        (("scenario", "actuators"), Actuators, {"limits"}),  # None: left out
        (("params",), UVMSParams, set()),
        (("params", "vehicle"), VehicleParams, set()),
        (("params", "arm"), ArmParams, set()),
        (("params", "water"), WaterParams, set()),
        (("gains", "csmc"), CSMCGains, set()),
        (("gains", "ntsmc"), NTSMCGains, set()),
        (("gains", "nftsmc"), NFTSMCGains, set()),
        (("observer", "do"), DOGains, set()),
    ],
)
def test_every_dataclass_field_is_in_the_file(path: tuple[str, ...], cls: Any, leave_out: set[str]) -> None:
    table: Any = DEFAULT_DICT
    for part in path:
        table = table[part]
    assert set(table) == _names(cls) - leave_out


def test_every_link_field_is_in_the_file() -> None:
    links = DEFAULT_DICT["params"]["arm"]["links"]
    assert len(links) == 2
    for link in links:
        assert set(link) == _names(LinkParams)
    assert set(DEFAULT_DICT["scenario"]["trajectory"]["params"]) == {"x0", "A", "y0", "B", "omega"}


def test_the_files_tables_are_the_dataclasses_and_the_registries() -> None:
    """No mirror: the file's tables are the frozen dataclasses; gains and observers from the registries."""
    root = {s.name: s for s in fields.settings(file_type())}
    assert root["scenario"].table is Scenario
    assert {s.name: s.table for s in fields.settings(root["gains"].table)} == {
        k: v.gains for k, v in REGISTRY.items()
    }
    observers = {s.name: s.table for s in fields.settings(root["observer"].table)}
    # The disturbance observer's table alone: a file's eso run takes ESOGains' defaults (docs/controllers.md).
    assert observers == {k: o.gains for k, o in OBSERVERS.items() if o.gains is DOGains} == {"do": DOGains}


# --- named mistakes ----------------------------------------------------------------------------


def _errors(data: Any) -> list[str]:
    with pytest.raises(ConfigError) as info:
        loads(dumps(data), SOURCE)
    assert str(info.value) == "\n".join(info.value.messages)
    return info.value.messages


def _changed(path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    data = to_dict(DEFAULT)
    table = data
    for part in path[:-1]:
        table = table[part]
    table[path[-1]] = value
    return data


@pytest.mark.parametrize(
    ("path", "value", "expected"),
    [
        (
            ("params", "vehicle", "mass"),
            -98.0,
            "bad.toml: params.vehicle.mass = -98.0: must be greater than 0",
        ),
        (("scenario", "uncertainty"), 1.5, "bad.toml: scenario.uncertainty = 1.5: must be less than 1"),
        (("scenario", "noise", "std"), [0.01, 0.01, -1.0, 0, 0], "bad.toml: scenario.noise.std[2] = -1.0"),
        (
            ("scenario", "current"),
            [0.1],
            "bad.toml: scenario.current = [0.1]: must be a list of 2 finite numbers",
        ),
        (
            ("scenario", "duration"),
            "long",
            'bad.toml: scenario.duration = "long": must be a finite number > 0',
        ),
        (("scenario", "dt"), True, "bad.toml: scenario.dt = true: must be a finite number > 0"),
        (("scenario", "trajectory", "kind"), "papr", 'scenario.trajectory.kind = "papr": must be one of'),
        (
            ("params", "arm", "links", 1, "mass"),
            0.0,
            "params.arm.links[1].mass = 0.0: must be greater than 0",
        ),
        (("observer", "do", "coupling"), 1, "observer.do.coupling = 1: must be true or false"),
        (("gains", "nftsmc", "gamma"), 0.5, "gains.nftsmc.gamma = 0.5: must be greater than 1"),
        (("params", "water", "drag_points"), 1.5, "params.water.drag_points = 1.5: must be an integer >= 0"),
    ],
)
def test_a_bad_value_names_the_file_the_field_the_value_and_the_rule(
    path: tuple[Any, ...], value: Any, expected: str
) -> None:
    messages = _errors(_changed(path, value))
    assert len(messages) == 1, messages
    assert expected in messages[0]


@pytest.mark.parametrize(
    ("path", "value", "expected"),
    [
        (
            ("params", "arm", "links", 0, "com"),
            2.0,
            "bad.toml: params.arm.links[0].com = 2.0: must lie on the link",
        ),
        (
            ("scenario", "control_period"),
            0.0015,
            "bad.toml: scenario.control_period = 0.0015: must be a whole",
        ),
        (("gains", "ntsmc", "p"), 4, "bad.toml: gains.ntsmc.p = 4: must be a positive odd integer"),
        (("gains", "ntsmc", "q"), 5, "bad.toml: gains.ntsmc.p/q = 5/5"),
    ],
)
def test_the_dataclasses_own_checks_come_out_the_same_way(
    path: tuple[Any, ...], value: Any, expected: str
) -> None:
    messages = _errors(_changed(path, value))
    assert len(messages) == 1, messages
    assert messages[0].startswith(expected)


def test_every_mistake_is_reported_at_once() -> None:
    data = _changed(("params", "vehicle", "mass"), -1.0)
    data["scenario"]["uncertainty"] = 1.5
    data["scenario"]["curent"] = [0.1, 0.2]
    del data["gains"]["csmc"]["lam"]
    messages = _errors(data)
    assert len(messages) == 4
    text = "\n".join(messages)
    assert "params.vehicle.mass" in text
    assert "scenario.uncertainty" in text
    assert "bad.toml: unknown key 'scenario.curent'; did you mean 'current'?" in text
    assert "bad.toml: gains.csmc.lam is missing: give a list of 2 finite numbers > 0" in text


def test_a_typo_in_a_trajectory_parameter_suggests_the_real_one() -> None:
    data = to_dict(DEFAULT)
    data["scenario"]["trajectory"]["params"]["omgea"] = 0.1
    (message,) = _errors(data)
    assert "unknown key 'scenario.trajectory.params.omgea'" in message
    assert "did you mean 'omega'?" in message


def test_broken_toml_gives_the_line_and_column() -> None:
    text = to_toml(DEFAULT).replace("uncertainty = 0.2", "uncertainty = = 0.2")
    line = text.splitlines().index("uncertainty = = 0.2") + 1
    with pytest.raises(ConfigError) as info:
        loads(text, SOURCE)
    assert info.value.messages == [f"bad.toml: line {line}, column 15: not valid TOML: Invalid value"]


def test_a_missing_file_says_so(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such file"):
        load_file(tmp_path / "nope.toml")
    with pytest.raises(ConfigError, match="is a directory"):
        load_file(tmp_path)


# --- hypothesis: any bad file is a ConfigError naming the file and the field --------------------


def _leaves(data: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    if isinstance(data, dict):
        return [p for k, v in data.items() for p in _leaves(v, (*path, k))]
    if isinstance(data, list) and data and isinstance(data[0], dict):
        return [p for i, v in enumerate(data) for p in _leaves(v, (*path, i))]
    return [path]


def _tables(data: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    if isinstance(data, dict):
        return [path, *(p for k, v in data.items() for p in _tables(v, (*path, k)))]
    if isinstance(data, list) and data and isinstance(data[0], dict):
        return [p for i, v in enumerate(data) for p in _tables(v, (*path, i))]
    return []


def _text(path: tuple[Any, ...]) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


LEAVES = _leaves(DEFAULT_DICT)
TABLES = _tables(DEFAULT_DICT)[1:]
KEYS = [p for p in LEAVES + TABLES if p[:3] != ("scenario", "trajectory", "params") or len(p) == 3]
WRONG_TYPES = st.sampled_from(["x", {"a": 1.0}, [1.0] * 7, [], "1.0", [True, False]])
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _check(data: Any, field: str) -> list[str]:
    messages = _errors(data)
    assert messages
    assert all(m.startswith(f"{SOURCE}: ") for m in messages)
    assert any(field in m for m in messages), (field, messages)
    return messages


@SETTINGS
@given(st.sampled_from(LEAVES), WRONG_TYPES)
def test_a_wrong_type_anywhere(path: tuple[Any, ...], value: Any) -> None:
    _check(_changed(path, value), _text(path))


@SETTINGS
@given(st.sampled_from(KEYS))
def test_a_missing_key_anywhere(path: tuple[Any, ...]) -> None:
    data = _changed(path, None)
    table: Any = data
    for part in path[:-1]:
        table = table[part]
    del table[path[-1]]
    if isinstance(path[-1], int):  # a link left out: the list of links is too short
        messages = _check(data, _text(path[:-1]))
        assert any("must be a list of 2 tables" in m for m in messages)
    else:
        messages = _check(data, _text(path))
        assert any("is missing" in m for m in messages)


def _typo(key: str, kind: int, i: int) -> str:
    i %= len(key)
    if kind == 0:
        return key[:i] + key[i + 1 :] + "_"
    if kind == 1:
        return key[:i] + key[i] + key[i:]
    return key + "s"


@SETTINGS
@given(st.sampled_from(LEAVES), st.integers(0, 2), st.integers(0, 30))
def test_an_unknown_key_near_a_real_one(path: tuple[Any, ...], kind: int, i: int) -> None:
    data = to_dict(DEFAULT)
    table: Any = data
    for part in path[:-1]:
        table = table[part]
    typo = _typo(str(path[-1]), kind, i)
    if typo in table:
        return
    table[typo] = table[path[-1]]
    messages = _check(data, _text((*path[:-1], typo)))
    assert any("unknown key" in m for m in messages)


POSITIVE = [
    p for p in LEAVES if p[-1] in {"mass", "inertia_z", "length", "radius", "dt", "duration", "K", "Gamma"}
]


@SETTINGS
@given(
    st.sampled_from(POSITIVE),
    st.floats(max_value=0.0, allow_nan=False, allow_infinity=False),
)
def test_a_non_positive_value_where_one_must_be_positive(path: tuple[Any, ...], value: float) -> None:
    current: Any = DEFAULT_DICT
    for part in path:
        current = current[part]
    bad = [value, 1.0] if isinstance(current, list) else value
    _check(_changed(path, bad), _text(path))


@SETTINGS
@given(st.floats(allow_nan=True, allow_infinity=True).filter(lambda u: not (0 <= u < 1)))
def test_an_uncertainty_out_of_range(value: float) -> None:
    _check(_changed(("scenario", "uncertainty"), value), "scenario.uncertainty")


@SETTINGS
@given(st.sampled_from([math.inf, -math.inf, math.nan]))
def test_inf_and_nan_are_refused(value: float) -> None:
    _check(_changed(("scenario", "current"), [value, 0.0]), "scenario.current[0]")


@SETTINGS
@given(st.integers(0, 200), st.sampled_from(["= = =", "[scenario", "x = [1, 2", 'k = "open', "[[]]"]))
def test_broken_toml_anywhere(line: int, garbage: str) -> None:
    lines = to_toml(DEFAULT).splitlines()
    line %= len(lines) + 1
    text = "\n".join([*lines[:line], garbage, *lines[line:]])
    with pytest.raises(ConfigError) as info:
        loads(text, SOURCE)
    (message,) = info.value.messages
    assert message.startswith(f"{SOURCE}: ")
    assert "not valid TOML" in message


JSONISH = st.recursive(
    st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=5),
    lambda children: (
        st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4)
    ),
    max_leaves=20,
)


@SETTINGS
@given(JSONISH)
def test_anything_else_is_a_config_error(data: Any) -> None:
    with pytest.raises(ConfigError) as info:
        from_dict(data, SOURCE)
    assert all(m.startswith(f"{SOURCE}: ") for m in info.value.messages)


@SETTINGS
@given(st.sampled_from(TABLES), JSONISH)
def test_any_value_in_place_of_a_table(path: tuple[Any, ...], value: Any) -> None:
    data = _changed(path, value)
    if path == ("scenario", "trajectory", "params") and value == {}:
        assert from_dict(data, SOURCE) == DEFAULT  # every parameter takes the kind's default
        return
    with pytest.raises(ConfigError) as info:
        from_dict(data, SOURCE)
    assert all(m.startswith(f"{SOURCE}: ") for m in info.value.messages)
