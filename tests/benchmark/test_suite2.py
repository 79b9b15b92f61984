"""Suite 2: the field's scenarios on their own machines, checked before any run, drawn per seed, repeated.

Suite 2's entries (issue 23) each name their machine; the payload is 0.5 kg weighing 3 N in the
scenario's own water; the current of ``helix-current`` is drawn from each run's seed; every event
lies inside both protocols' runs. A small run's rows are direct runs' medians (the drawn direction
and the seed index's seed), its document passes the schema and a second run repeats it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms.atomic import write_json_checked
from uvms.benchmark import BASE_SEED, SUITES, Benchmark, BenchmarkSpec, changes, problems, run_benchmark
from uvms.benchmark.run import plan
from uvms.benchmark.suite import (
    EVENT_TIME,
    PAYLOAD_MASS,
    PAYLOAD_WEIGHT,
    PROTOCOLS,
    REXROV_SCALE,
    built_in_base,
    current_direction,
)
from uvms.cli import app
from uvms.report.leaderboard import build_leaderboard
from uvms.report.median_view import median_views
from uvms.scenario import Payload, ThrusterLoss, spatial
from uvms.scenario.general import arm_geometry
from uvms.simulation.general import simulate_general
from uvms.sweeps.spec import SweepSpec, seed_of

ENTRIES = {entry.name: entry for entry in SUITES["2"]}
runner = CliRunner()


def test_suite_2_has_the_issues_entries_each_on_its_machine() -> None:
    spec = BenchmarkSpec(suite_version="2", labels=("csmc",), quick=True)
    machines = {e.name: spec.machine(e) for e in SUITES["2"]}
    assert list(machines) == [
        "helix-current",
        "pose",
        "payload",
        "thruster-loss-told",
        "thruster-loss-untold",
        "rexrov-oberon",
        "alpha5-fixed",
    ]
    assert {n: (m["model"], m["task_dim"]) for n, m in machines.items()} == {
        "helix-current": ("bluerov2-heavy-alpha", 3),
        "pose": ("bluerov2-heavy-alpha", 6),
        "payload": ("bluerov2-heavy-alpha", 3),
        "thruster-loss-told": ("bluerov2-heavy-alpha", 3),
        "thruster-loss-untold": ("bluerov2-heavy-alpha", 3),
        "rexrov-oberon": ("rexrov", 3),
        "alpha5-fixed": ("alpha5-fixed", 3),
    }
    assert spec.observer_gain(ENTRIES["pose"]) == "scheduled"  # the pose task's form
    assert spec.observer_gain(ENTRIES["payload"]) == "diagonal"
    # a fixed arm has no thrusters and no free base: its rows carry those metrics as null
    assert "thrust_energy" not in spec.entry_metrics(ENTRIES["alpha5-fixed"])
    assert "thrust_energy" in spec.metrics()


def test_the_payload_weighs_3_n_in_the_scenarios_own_water() -> None:
    scenario = BenchmarkSpec(suite_version="2", labels=("csmc",)).entry_scenario(ENTRIES["payload"])
    (event,) = scenario.events
    assert isinstance(event, Payload)
    water = scenario.spec().water
    wet = (event.mass - water.density * event.volume) * water.gravity
    assert event.mass == PAYLOAD_MASS
    assert wet == pytest.approx(PAYLOAD_WEIGHT, rel=1e-12)
    assert (event.time, event.frame) == (EVENT_TIME, "end_effector")


def test_the_lost_thruster_is_a_horizontal_one_told_and_not() -> None:
    spec = spatial().spec()
    for name, told in (("thruster-loss-told", True), ("thruster-loss-untold", False)):
        (event,) = ENTRIES[name].changes["events"]
        assert isinstance(event, ThrusterLoss)
        (thruster,) = [t for t in spec.thrusters if t.name == event.thruster]
        assert thruster.direction[2] == 0.0
        assert math.hypot(*thruster.direction[:2]) == pytest.approx(1.0)
        assert (event.time, event.told) == (EVENT_TIME, told)


def test_rexrovs_helix_is_scaled_by_its_arms_reach() -> None:
    reach = {}
    for model in ("rexrov", "bluerov2-heavy-alpha"):
        s = spatial(model=model)
        reach[model] = arm_geometry(s.spec(), s.joint_posture(s.spec()), s.end_effector)[2]
    assert reach["rexrov"] / reach["bluerov2-heavy-alpha"] == pytest.approx(REXROV_SCALE, rel=1e-4)
    path = ENTRIES["rexrov-oberon"].scenario(60.0, built_in_base("rexrov")).path_spec()
    assert path.params["r"] == pytest.approx(0.1 * REXROV_SCALE)


@pytest.mark.parametrize("quick", [True, False])
def test_every_entry_builds_and_its_events_lie_inside_the_protocol(quick: bool) -> None:
    chosen = PROTOCOLS["2"][0 if quick else 1]
    spec = BenchmarkSpec(suite_version="2", labels=("csmc", "nftsmc+do"), quick=quick)
    assert (spec.seeds, spec.duration) == (chosen.seeds, chosen.duration)
    parts = plan(spec)  # every sweep built, so every scenario and gain checked, before any run
    assert [p.scenario.name for p in parts] == list(ENTRIES)
    times = [e.time for entry in SUITES["2"] for e in entry.changes.get("events", ())]
    assert times
    assert all(0 < t < chosen.duration for t in times)
    assert sum(p.n_runs for p in parts) == len(ENTRIES) * 2 * chosen.seeds


def test_an_event_outside_the_run_is_refused_before_any_run() -> None:
    spec = BenchmarkSpec(suite_version="2", labels=("csmc",), seeds=1, duration=EVENT_TIME)
    with pytest.raises(ValueError, match=r"events.*time") as info:
        plan(spec)
    assert "\n" not in str(info.value)


def test_the_current_direction_is_drawn_per_seed_and_repeats() -> None:
    seeds = [seed_of(BASE_SEED, j) for j in range(10)]
    assert seeds == [SweepSpec(base_seed=BASE_SEED, seeds=10).run_seed(j) for j in range(10)]
    drawn = [current_direction(s) for s in seeds]
    assert drawn == [current_direction(s) for s in seeds]  # bit for bit
    assert len(set(drawn)) == 10
    assert all(0.0 <= d < 360.0 for d in drawn)
    assert max(drawn) - min(drawn) > 90.0  # spread round the compass, not one side
    spec = BenchmarkSpec(suite_version="2", labels=("csmc",), seeds=3, duration=EVENT_TIME + 1)
    (part,) = [p for p in plan(spec) if p.scenario.name == "helix-current"]
    assert part.draws == {"current_direction": drawn[:3]}
    for j, sweep in enumerate(part.sweeps):  # seed index j runs seed index j's seed, its own direction
        assert (sweep.seeds, sweep.first_seed, sweep.run_seed(0)) == (1, j, seeds[j])
        assert sweep.scenario_at(sweep.points()[0]).current_direction == drawn[j]


def test_the_other_suites_are_unchanged_in_form() -> None:
    for version in ("1", "spatial-1"):
        for entry in SUITES[version]:
            assert (entry.base, entry.drawn) == (None, ())
            assert not {"base", "drawn"} & set(entry.to_dict())
        for part in plan(BenchmarkSpec(suite_version=version, labels=("csmc",), seeds=2, duration=1.0)):
            assert len(part.sweeps) == 1
            assert "first_seed" not in part.sweep.to_dict()


@pytest.fixture(scope="module")
def small_run() -> tuple[BenchmarkSpec, Benchmark]:
    """Suite 2 with one label, 2 seeds just past the events."""
    spec = BenchmarkSpec(suite_version="2", labels=("csmc",), seeds=2, duration=EVENT_TIME + 0.5)
    return spec, run_benchmark(spec)


@pytest.fixture(scope="module")
def small(small_run: tuple[BenchmarkSpec, Benchmark]) -> tuple[BenchmarkSpec, dict[str, Any]]:
    """The small run's document."""
    return small_run[0], small_run[1].document


@pytest.mark.slow
def test_a_small_run_follows_the_schema_and_records_its_settings(small: tuple[BenchmarkSpec, Any]) -> None:
    _, doc = small
    assert problems(doc) == []
    assert json.loads(json.dumps(doc, allow_nan=False)) == doc
    listed = {s["name"]: s for s in doc["suite"]}
    assert listed["rexrov-oberon"]["plant"]["model"] == "rexrov"
    assert listed["payload"]["changes"]["events"][0]["kind"] == "payload"
    assert "current_direction" in listed["helix-current"]["drawn"]
    rows = {r["scenario"]: r for r in doc["rows"]}
    assert rows["helix-current"]["drawn"]["current_direction"] == [
        current_direction(seed_of(BASE_SEED, j)) for j in range(2)
    ]
    assert rows["alpha5-fixed"]["thrust_energy"] is None
    assert rows["alpha5-fixed"]["thrust_energy_band"] == [None, None]
    assert rows["payload"]["thrust_energy"] is not None
    broken = json.loads(json.dumps(doc))
    broken["rows"][0]["drawn"]["current_direction"].pop()
    broken["suite"][5]["plant"] = {"model": "rexrov"}
    assert problems(broken) == [
        "suite[5].plant = {'model': 'rexrov'}: must be {'kind', 'model', 'task_dim'}",
        f"rows[0].drawn = {broken['rows'][0]['drawn']!r}: must map each drawn field to its value per seed",
    ]


@pytest.mark.slow
def test_a_drawn_rows_runs_are_direct_runs_of_their_seed(small: tuple[BenchmarkSpec, Any]) -> None:
    _, doc = small
    (row,) = [r for r in doc["rows"] if r["scenario"] == "helix-current"]
    entry = ENTRIES["helix-current"]
    runs = []
    for j in range(2):
        seed = seed_of(BASE_SEED, j)
        scenario = entry.scenario(EVENT_TIME + 0.5, spatial(), seed)
        assert scenario.current_direction == row["drawn"]["current_direction"][j]
        runs.append(simulate_general(scenario, "csmc", seed=seed))
    assert row["completed"] == 2
    assert row["rms"] == pytest.approx(np.median([r.metrics.rms for r in runs]), rel=1e-12)


@pytest.mark.slow
def test_two_small_runs_are_identical(small: tuple[BenchmarkSpec, Any]) -> None:
    spec, doc = small
    again = run_benchmark(spec).document
    assert again["rows"] == doc["rows"]
    assert [c.what for c in changes(doc, again)] == []


@pytest.mark.slow
def test_the_page_replays_each_labels_median_run_in_3d(small_run: tuple[BenchmarkSpec, Benchmark]) -> None:
    _, result = small_run
    table = result.table
    runs = table[table["scenario"] == "helix-current"].sort_values("rms")
    (view,) = median_views(result.document, table)
    # of two seeds the lower middle one, replayed to the table's RMS bit for bit (else left out)
    assert (view.label, view.seed_index, view.rms) == (
        "csmc",
        int(runs.iloc[0]["seed_index"]),
        runs.iloc[0]["rms"],
    )
    assert view.view is not None
    assert view.note == ""
    page = build_leaderboard(result.document, table)
    assert page.count('id="median-csmc"') == 1
    assert 'id="radars"' in page
    assert "median-runs" not in build_leaderboard(result.document)  # no table, no replay


def _tune_file(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    entry = {"gains": {"K": 3.0}, "test_rms": 1e-3, "control_energy": 1.0, "within_budget": True}
    plant = {"kind": "general", "model": "bluerov2-heavy-alpha", "task_dim": 3}
    write_json_checked(folder / "tune.json", {"labels": {"csmc": entry}, "plant": plant})
    return folder


def test_the_cli_refuses_a_base_or_tuned_gains_for_suite_2(tmp_path: Path) -> None:
    file = tmp_path / "rex.toml"
    assert runner.invoke(app, ["scenario", "new", str(file), "--spatial"]).exit_code == 0
    cases = [
        (["--scenario", str(file)], "error: --suite 2: its scenarios run on machines of their own"),
        (["--model", "rexrov"], "error: --suite 2: its scenarios run on machines of their own"),
        (["--tuned", str(_tune_file(tmp_path / "t"))], "suite 2's scenarios run on machines and tasks"),
    ]
    for args, message in cases:
        out = tmp_path / "o"
        result = runner.invoke(app, ["benchmark", "--suite", "2", *args, "--out", str(out)])
        assert result.exit_code == 1, result.output
        assert message in " ".join(result.output.split())
        assert len(result.output.strip().splitlines()) == 1, result.output
        assert not out.exists()
    with pytest.raises(ValueError, match=r"^base: suite 2's scenarios run on their own machines"):
        BenchmarkSpec(suite_version="2", base={"scenario": spatial().to_dict()})
