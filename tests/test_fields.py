"""The single description of every setting (uvms.fields): shapes, texts, units, plain data."""

from __future__ import annotations

import dataclasses
import math
import pickle
import warnings
from typing import Annotated

import numpy as np
import pytest

from uvms import fields
from uvms.controllers import REGISTRY, GainWarning, NFTSMCGains
from uvms.fields import (
    FINITE,
    NON_NEGATIVE,
    POSITIVE,
    FrozenMap,
    Invalid,
    Number,
    OddInteger,
    PerAxis,
    Vector,
)
from uvms.observers import REGISTRY as OBSERVERS
from uvms.params import LinkParams, UVMSParams, VehicleParams
from uvms.scenario import Noise, Scenario, Trajectory


def _rule(shape: fields.Shape, value: object) -> str:
    with pytest.raises(Invalid) as info:
        shape.check(value)
    (problem,) = info.value.problems
    return fields.path_text(problem.path) + " " + problem.rule


@pytest.mark.parametrize(
    ("shape", "value", "rule"),
    [
        (POSITIVE, 0.0, " must be greater than 0"),
        (POSITIVE, -1, " must be greater than 0"),
        (POSITIVE, math.nan, " must be a finite number > 0"),
        (POSITIVE, True, " must be a finite number > 0"),
        (POSITIVE, "1.0", " must be a finite number > 0"),
        (NON_NEGATIVE, -1e-300, " must be greater than or equal to 0"),
        (Number(ge=0, lt=1), 1.0, " must be less than 1"),
        (Number(ge=0, integer=True), 1.5, " must be an integer >= 0"),
        (OddInteger(), 4, " must be a positive odd integer"),
        (OddInteger(), 5.0, " must be a positive odd integer"),
        (Vector(5, NON_NEGATIVE), [0, 0, -1, 0, 0], "[2] must be greater than or equal to 0"),
        (Vector(2, FINITE), [0.1], " must be a list of 2 finite numbers"),
        (Vector(2, FINITE), "ab", " must be a list of 2 finite numbers"),
        (
            PerAxis(POSITIVE),
            (1.0, 2.0, 3.0),
            " must be a list of 2 finite numbers > 0 (or one number for both axes)",
        ),
        (PerAxis(POSITIVE), [1.0, 0.0], "[1] must be greater than 0"),
    ],
)
def test_each_shape_names_its_rule(shape: fields.Shape, value: object, rule: str) -> None:
    assert _rule(shape, value) == rule


def test_shapes_store_plain_values() -> None:
    assert POSITIVE.check(3) == 3.0
    assert isinstance(POSITIVE.check(3), float)
    assert Number(integer=True).check(np.int64(4)) == 4
    assert PerAxis(POSITIVE).check(2) == (2.0, 2.0)
    assert Vector(3, FINITE).check(np.array([1.0, 2.0, 3.0])) == (1.0, 2.0, 3.0)
    assert fields.exponent_ratio(5, 3) is None
    problem = fields.exponent_ratio(3, 3)
    assert problem is not None
    assert problem.text() == "p/q = 3/3 = 1: the rule is 1 < p/q < 2"


def test_every_bad_setting_is_reported_at_once() -> None:
    with pytest.raises(Invalid) as info:
        VehicleParams(mass=-1.0, added_mass_x=-2.0)
    assert str(info.value).splitlines() == [
        "VehicleParams.mass = -1.0: must be greater than 0",
        "VehicleParams.added_mass_x = -2.0: must be greater than or equal to 0",
    ]


def test_trajectory_params_are_read_only_and_keep_their_plain_form() -> None:
    t = Trajectory("circle", {"r": 0.5})
    with pytest.raises(TypeError):
        t.params["r"] = 1.0  # type: ignore[index]
    assert dict(t.params) == {"cx": -1.5, "cy": 0.0, "r": 0.5, "omega": 2 * math.pi / 100}
    assert t.to_dict() == {"kind": "circle", "params": dict(t.params)}
    assert hash(t) == hash(Trajectory("circle", {"r": 0.5}))  # a frozen dataclass that hashes
    assert pickle.loads(pickle.dumps(t)) == t
    assert FrozenMap({"a": 1.0}) == {"a": 1.0}


def test_to_dict_and_from_dict_are_inverse() -> None:
    scenario = Scenario(trajectory=Trajectory("figure8"), current=(0.3, -0.1))
    plain = fields.to_dict(scenario)
    assert plain["params"]["arm"]["links"][1]["length"] == 1.0
    assert plain["null_space"]["posture"] is None
    assert "posture" not in fields.to_dict(scenario, omit_none=True)["null_space"]
    assert Scenario.from_dict(plain) == scenario
    assert Scenario.from_dict({}) == Scenario()
    with pytest.raises(
        Invalid, match=r"^scenario\.noise\.std\[0\] = -1\.0: must be greater than or equal to 0$"
    ):
        Scenario.from_dict({"noise": {"std": [-1.0, 0, 0, 0, 0]}})


def _leaves(cls: type) -> int:
    n = 0
    for s in fields.settings(cls):
        if s.table is None:
            n += 1
        else:
            n += _leaves(s.table) * (s.count or 1)
    return n


def test_every_setting_has_a_text_and_the_units_cover_every_leaf() -> None:
    units = fields.units(Scenario)
    with_map = 1  # trajectory.params opens into one unit per parameter name
    assert len(units) > _leaves(Scenario) - with_map
    assert units["params.vehicle.mass"] == "kg"
    assert units["params.arm.links[1].joint_friction"] == "N m s/rad"
    assert units["params.water.density"] == "kg/m^3"
    assert units["duration"] == "s"
    assert units["disturbance"] == "N, N, N m, N m, N m"
    assert units["trajectory.params.omega"] == "rad/s"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        classes = [
            Scenario,
            *(s.gains for s in REGISTRY.values()),
            *(o.gains for o in OBSERVERS.values() if o.gains),
        ]
        for cls in classes:
            stack = [cls]
            while stack:
                table = stack.pop()
                for s in fields.settings(table):
                    assert s.doc is not None, f"{table.__name__}.{s.name} has no Doc"
                    if s.table is not None:
                        stack.append(s.table)


def test_help_text_gives_the_unit_the_source_and_the_default() -> None:
    assert fields.help_text(Scenario, "duration") == "Simulated time [s]; the paper's 200. Default 200.0."
    assert (
        fields.help_text(VehicleParams, "mass") == "Rigid-body mass m [kg]. ODIN dynamics file. Default 98.0."
    )
    assert fields.help_text(Noise, "std").endswith("Default [0.01, 0.01, 0.003490658503988659, 0.0, 0.0].")
    assert fields.help_text(UVMSParams, "vehicle") == "The vehicle."
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        assert fields.help_text(NFTSMCGains, "gamma").endswith("the paper's 1.4. Default 1.4.")


def test_a_dataclass_without_a_rule_is_refused_early() -> None:
    @dataclasses.dataclass(frozen=True)
    class Loose:
        x: float = 1.0

    with pytest.raises(TypeError, match=r"Loose\.x: give it a Shape or a dataclass type"):
        fields.settings(Loose)


def test_a_link_off_its_length_is_one_rule_of_several_fields() -> None:
    with pytest.raises(Invalid, match=r"^LinkParams\.com = 2\.0: must lie on the link"):
        LinkParams(com=2.0)


@dataclasses.dataclass(frozen=True)
class _Sensors:
    """A table of two settings (the optional table's contents)."""

    a: Annotated[float, POSITIVE, fields.Doc("a", "m")] = 1.0
    b: Annotated[float, POSITIVE, fields.Doc("b", "m")] = 2.0

    def __post_init__(self) -> None:
        fields.check(self)


@dataclasses.dataclass(frozen=True)
class _Owner:
    """An owner of an optional table (``None``: left out, for its owner to resolve)."""

    sensors: Annotated[_Sensors, fields.Optional(), fields.Doc("Sensors", None, "left out: the owner's")] = (
        None  # type: ignore[assignment]
    )
    n: Annotated[int, Number(integer=True), fields.Doc("n", "-")] = 1

    def __post_init__(self) -> None:
        fields.check(self)


def test_an_optional_table_may_be_left_out_and_is_a_table_when_given() -> None:
    """``Optional()`` on a dataclass-typed field: a table, or ``None``, by every path of plain data."""
    s = fields.setting(_Owner, "sensors")
    assert (s.table, s.shape, s.optional, s.default) == (_Sensors, None, True, None)
    assert s.describe() == "a table (_Sensors: a, b) (or leave it out)"
    assert not fields.setting(UVMSParams, "vehicle").optional  # a plain table stays required
    assert _Owner().sensors is None
    assert fields.from_dict(_Owner, {}) == _Owner()
    assert fields.from_dict(_Owner, {"sensors": None}) == _Owner()
    assert fields.from_dict(_Owner, {"sensors": {"a": 3.0}}) == _Owner(_Sensors(a=3.0))  # b: its default
    assert fields.to_dict(_Owner()) == {"sensors": None, "n": 1}
    assert fields.to_dict(_Owner(), omit_none=True) == {"n": 1}  # TOML has no null: the table left out
    given = _Owner(_Sensors(a=3.0))
    assert fields.to_dict(given) == {"sensors": {"a": 3.0, "b": 2.0}, "n": 1}
    assert fields.from_dict(_Owner, fields.to_dict(given)) == given
    # A file: the table may be absent; a table given names every key (each a required setting).
    check = fields.file_validator(_Owner)
    assert check.validate_python({"value": {"n": 2}}).value == _Owner(n=2)
    from pydantic import ValidationError

    with pytest.raises(ValidationError) as info:
        check.validate_python({"value": {"n": 2, "sensors": {"a": 3.0}}})
    assert [p.text() for p in fields.problems(info.value, _Owner)] == [
        "sensors.b is missing: give a finite number > 0"
    ]
    # Bad input: one line naming the field, the value and the rule, by either path.
    with pytest.raises(Invalid, match=r"^_Owner\.sensors = 3: must be a table \(_Sensors: a, b\) \(or leave"):
        _Owner(sensors=3)  # type: ignore[arg-type]
    with pytest.raises(
        Invalid, match=r"^sensors = 3: must be a table \(_Sensors: a, b\) \(or leave it out\)$"
    ):
        fields.from_dict(_Owner, {"sensors": 3})
    with pytest.raises(Invalid, match=r"^sensors\.a = -1\.0: must be greater than 0$"):
        fields.from_dict(_Owner, {"sensors": {"a": -1.0}})


def test_optional_without_a_shape_is_for_a_table_alone() -> None:
    @dataclasses.dataclass(frozen=True)
    class Loose:
        x: Annotated[float, fields.Optional(), fields.Doc("x")] = None  # type: ignore[assignment]

    with pytest.raises(TypeError, match=r"Loose\.x: Optional\(\) without a shape is for a table's field"):
        fields.settings(Loose)
