"""The one table of sweep fields: each field once, its setters on either scenario, its refusals.

No run is made here: a refusal comes before any work, and a setter is held against the scenario
it gives (closed forms: a rotation of the current keeps its speed, ω = 2π/T).
"""

from __future__ import annotations

import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import uvms
from uvms.cli import app
from uvms.config import default_config, to_dict
from uvms.scenario import Trajectory, planar_paper, spatial
from uvms.sweeps import FIELDS, SPATIAL_FIELDS, SWEEP_FIELDS, SweepSpec
from uvms.sweeps.fields import applicable
from uvms.sweeps.loops import point_gains, point_gamma, point_observer_settings

runner = CliRunner()


def _text(result) -> str:  # type: ignore[no-untyped-def]
    return " ".join(result.output.replace("│", " ").split())


def test_the_views_are_the_fields_of_the_one_table_that_apply() -> None:
    assert set(FIELDS) | set(SPATIAL_FIELDS) <= set(SWEEP_FIELDS)
    assert all(FIELDS[n] is SWEEP_FIELDS[n] for n in FIELDS)
    assert all(SPATIAL_FIELDS[n] is SWEEP_FIELDS[n] for n in SPATIAL_FIELDS)
    # fields that apply to both scenarios now: the run's length, the path's period, Γ, λ, the direction
    both = {"uncertainty", "current_speed", "current_direction", "disturbance_scale", "path_period"}
    assert both | {"duration", "K", "Phi", "Gamma", "lam"} <= set(FIELDS) & set(SPATIAL_FIELDS)
    assert "path_radius" not in FIELDS  # the paper's path has no radius
    assert "current_elevation" not in FIELDS  # nor its current a z axis
    assert "noise_std" not in SPATIAL_FIELDS  # its sensors each have their own level
    assert "path_radius" in applicable(planar_paper(trajectory=Trajectory("circle")).to_general())


def test_the_setters_give_the_closed_forms_on_the_paper_scenario() -> None:
    spec = SweepSpec(grid={"current_direction": (90.0,)}, labels=("csmc",), seeds=1, duration=1.0)
    at = spec.scenario_at
    speed = math.hypot(*planar_paper().current)
    np.testing.assert_allclose(
        at({"current_direction": 90.0}).current_velocity, (0.0, speed, 0.0), atol=1e-16
    )
    turned = at({"current_direction": 30.0, "current_speed": 0.5}).current_velocity[:2]
    assert math.hypot(*turned) == pytest.approx(0.5, rel=1e-15)
    assert math.degrees(math.atan2(turned[1], turned[0])) == pytest.approx(30.0, rel=1e-14)
    assert at({"path_period": 100.0}).path_params["period"] == 100.0
    assert at({"duration": 0.5}).duration == 0.5
    circle = SweepSpec(
        grid={"path_radius": (0.5,)},
        labels=("csmc",),
        seeds=1,
        duration=1.0,
        config=to_dict(replace(default_config(), scenario=planar_paper(trajectory=Trajectory("circle")))),
    )
    assert circle.scenario_at({"path_radius": 0.5}).path_params["r"] == 0.5  # the circle's helix


def test_the_gain_fields_reach_the_spatial_runs() -> None:
    point = {"lam": 2.0, "Gamma": 7.0, "K": 0.4, "omega": 12.0}
    assert point_gains(point, "csmc") == {"K": 0.4, "lam": 2.0}
    assert point_gains(point, "nftsmc+do") == {"K": 0.4}  # λ set where the controller has it
    assert point_gamma("nftsmc+do", None, point) == 7.0
    assert point_gamma("nftsmc", None, point) is None
    # each observer takes the settings it has, by name: Γ on +do, ω_o on +eso, none on the others
    assert point_observer_settings("nftsmc+do", None, point) == {"Gamma": 7.0}
    assert point_observer_settings("nftsmc+eso", None, point) == {"omega": 12.0}
    assert point_observer_settings("nftsmc", None, point) is None


def test_every_observer_setting_is_a_field_described_by_its_observer() -> None:
    omega = SWEEP_FIELDS["omega"]  # from the registry: eso's ESOGains.omega, its text and unit
    assert (omega.observer, omega.gain, omega.unit, omega.shortcut) == (True, "omega", "rad/s", False)
    assert omega.axis == "bandwidth ω_o [rad/s]"
    assert omega.help == "Bandwidth ω_o of the observer (+eso) [rad/s]"
    assert SWEEP_FIELDS["Gamma"].observer
    assert not SWEEP_FIELDS["K"].observer
    assert {"coupling", "form"}.isdisjoint(SWEEP_FIELDS)  # a switch and a word are not swept
    assert "omega" in FIELDS
    assert "omega" in SPATIAL_FIELDS


@pytest.mark.parametrize("scenario", ["paper", "spatial"])
def test_a_swept_bandwidth_is_the_eso_runs_bandwidth_and_no_other_labels(scenario: str) -> None:
    labels = ("csmc+eso", "nftsmc+do", "csmc")
    spec = SweepSpec(grid={"omega": (8.0, 30.0)}, labels=labels, seeds=1, duration=0.5, scenario=scenario)
    m = 2 if scenario == "paper" else spec.scenario_at({"omega": 8.0}).task_dim
    default = spec.loop.resolve(spec.scenario_at({"omega": 8.0}), {}, "nftsmc+do", 0, spec.base_gains)
    for value in (8.0, 30.0):
        point = {"omega": value}
        at = spec.scenario_at(point)
        eso = spec.loop.resolve(at, point, "csmc+eso", 0, spec.base_gains)
        assert eso.observer_values["omega"] == (value,) * m  # every task axis
        np.testing.assert_array_equal(eso.observer_gains[:m, 0], value)  # packed: ω_a in slot 0
        do = spec.loop.resolve(at, point, "nftsmc+do", 0, spec.base_gains)
        assert do.observer_values == default.observer_values  # Γ untouched
        assert spec.loop.resolve(at, point, "csmc", 0, spec.base_gains).observer_values == {}


def test_an_observer_setting_no_label_has_or_at_nyquist_is_refused_in_one_line() -> None:
    with pytest.raises(ValueError, match=r"^grid\.omega") as no_eso:
        SweepSpec(grid={"omega": (10.0,)}, labels=("csmc", "nftsmc+do"), seeds=1, duration=1.0)
    assert str(no_eso.value) == (
        "grid.omega = [10.0]: the bandwidth ω_o is swept, but no label has an observer with it "
        "(labels csmc, nftsmc+do), so every value would give the same runs; add a label with +eso, "
        "or sweep another field"
    )
    with pytest.raises(ValueError, match=re.escape("grid.Gamma = [1.0]: the observer gain Γ is swept")):
        SweepSpec(grid={"Gamma": (1.0,)}, labels=("csmc+eso",), seeds=1, duration=1.0)  # eso has no Γ
    # π / T_c = 314.16 rad/s at the spatial scenario's 10 ms: the per-run rule, before any work
    with pytest.raises(ValueError, match=r"^grid\.omega = \[20\.0, 320\.0\]") as nyquist:
        SweepSpec(
            grid={"omega": (20.0, 320.0)}, labels=("csmc+eso",), seeds=1, duration=1.0, scenario="spatial"
        )
    assert str(nyquist.value) == (
        "grid.omega = [20.0, 320.0]: 320 on +eso: must be below the control rate's Nyquist frequency "
        "pi/control_period = 314.159 rad/s (control_period = 0.01 s)"
    )
    with pytest.raises(
        ValueError, match=re.escape("grid.omega = [-1.0]: -1 on +eso: must be greater than 0")
    ):
        SweepSpec(grid={"omega": (-1.0,)}, labels=("csmc+eso",), seeds=1, duration=1.0)


MACHINES = {
    "paper": (
        [],
        "path_radius",
        "applies only to a path with a radius (helix, circle; a planar scenario's circle is a helix "
        "without rise); this scenario's path is 'paper'",
    ),
    "spatial": (
        ["--scenario", "spatial"],
        "noise_std",
        "applies only to a sensor noise of one std per measured",
    ),
    "alpha5-fixed": (["--model", "alpha5-fixed"], "noise_std", "applies only to a sensor noise of one std"),
}


@pytest.mark.parametrize("machine", list(MACHINES))
def test_a_field_that_does_not_apply_is_one_line_from_the_command_line(tmp_path: Path, machine: str) -> None:
    options, name, rule = MACHINES[machine]
    out = tmp_path / "s"
    result = runner.invoke(
        app, ["sweep", *options, "--grid", f"{name}=0.2,0.3", "--seeds", "1", "--out", str(out)]
    )
    assert result.exit_code == 1
    line = _text(result)
    assert f"sweep field {name} = [0.2, 0.3]: {rule}" in line
    assert "Fields of this scenario: uncertainty, current_speed" in line
    assert not out.exists()  # before any work


def test_a_field_that_does_not_apply_is_one_line_from_python_and_from_a_stored_spec(tmp_path: Path) -> None:
    rule = re.escape("sweep field current_elevation = [10.0]: applies only to a current given by its speed")
    with pytest.raises(ValueError, match=rule):
        uvms.sweeps.sweep({"current_elevation": [10.0]}, seeds=1, duration=1.0, out=tmp_path / "s")
    assert not (tmp_path / "s").exists()
    stored = SweepSpec(grid={"uncertainty": (0.2,)}, labels=("csmc",), seeds=1, duration=1.0).to_dict()
    stored["grid"] = {"current_elevation": [10.0]}
    with pytest.raises(ValueError, match=rule):
        SweepSpec.from_dict(stored)
    with pytest.raises(
        ValueError, match=re.escape("sweep field path_radius = [0.2]: applies only to a path with")
    ):
        SweepSpec(
            grid={"path_radius": (0.2,)},
            labels=("csmc",),
            seeds=1,
            duration=1.0,
            config={"scenario": spatial(path="lemniscate").to_dict()},
            scenario="spatial",
        )


def test_a_gain_field_no_label_has_is_refused() -> None:
    with pytest.raises(ValueError, match=re.escape("grid.lam = [1.0]: the slope λ is swept, but no label's")):
        SweepSpec(grid={"lam": (1.0,)}, labels=("ntsmc", "nftsmc+do"), seeds=1, duration=1.0)
    with pytest.raises(
        ValueError, match=re.escape("grid.Gamma = [1.0]: the observer gain Γ is swept, but no")
    ):
        SweepSpec(grid={"Gamma": (1.0,)}, labels=("csmc",), seeds=1, duration=1.0, scenario="spatial")
