"""The benchmark: its rows are the runs' medians and bands, its schema holds, --compare flags a change."""

from __future__ import annotations

import copy
import json
import re
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms.atomic import write_json_checked
from uvms.benchmark import (
    BASE_SEED,
    QUICK,
    ROW_METRICS,
    SUITES,
    BenchmarkSpec,
    changes,
    problems,
    quick_labels,
    read_tuned,
    registered_labels,
    run_benchmark,
)
from uvms.benchmark.run import plan
from uvms.cli import app
from uvms.controllers import GainWarning
from uvms.report.leaderboard import build_leaderboard
from uvms.scenario import paper
from uvms.simulation.closed_loop import simulate
from uvms.sweeps.spec import SweepSpec

LABELS = ("csmc", "nftsmc+do")
DURATION = 0.5


def _tune_file(folder: Path, gains: dict[str, Any]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    entry = {"gains": gains, "test_rms": 1e-3, "control_energy": 1.0, "within_budget": True}
    write_json_checked(folder / "tune.json", {"labels": {"csmc": entry}})
    return folder


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Suite 1 with two labels, 2 seeds of half a second, CSMC tuned too."""
    tuned = _tune_file(tmp_path_factory.mktemp("tuned"), {"K": 3.0, "Phi": [0.04, 0.06]})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        spec = BenchmarkSpec(labels=LABELS, seeds=2, duration=DURATION, tuned=read_tuned(tuned))
        return run_benchmark(spec).document


def test_the_document_follows_the_schema(small: dict[str, Any]) -> None:
    assert problems(small) == []
    assert json.loads(json.dumps(small, allow_nan=False)) == small  # plain JSON, no NaN
    assert small["suite_version"] == "1"
    assert small["protocol"]["base_seed"] == BASE_SEED
    assert re.fullmatch(r"\d+\.\d+\.\d+\S*\+[0-9a-f]{16}", small["code_version"])
    assert small["machine"]["cpus"] >= 1
    names = [s["name"] for s in small["suite"]]
    assert names == [s.name for s in SUITES["1"]]
    keys = [(r["scenario"], r["label"], r["tuned"]) for r in small["rows"]]
    expected = [(n, label, False) for n in names for label in LABELS]
    assert sorted(keys) == sorted([*expected, *((n, "csmc", True) for n in names)])


def test_a_row_is_the_median_and_band_of_its_runs_each_repeatable_on_its_own(small: dict[str, Any]) -> None:
    """The row's RMS from the sweep equals the median of ``simulate`` run by hand on the same seeds."""
    entry = next(s for s in SUITES["1"] if s.name == "paper-under-80")
    row = next(r for r in small["rows"] if r["scenario"] == entry.name and r["label"] == "nftsmc+do")
    seeds = [SweepSpec(base_seed=BASE_SEED).run_seed(j) for j in range(2)]
    scenario = entry.scenario(DURATION, paper().to_general())  # suite 1's base: the paper's
    metrics = [simulate(scenario, "nftsmc+do", seed=s).metrics for s in seeds]
    rms = [m.rms for m in metrics]  # the one Metrics' RMS of the norm
    assert row["rms"] == pytest.approx(float(np.median(rms)), rel=1e-12)
    assert row["rms_band"] == pytest.approx(list(np.quantile(rms, (0.05, 0.95))), rel=1e-12)
    energy = [m.control_energy for m in metrics]
    assert row["control_energy"] == pytest.approx(float(np.median(energy)), rel=1e-12)
    for name in ROW_METRICS:
        low, high = row[f"{name}_band"]
        assert low <= row[name] <= high, name
    assert row["gains"]["observer.Gamma"] == [200.0, 200.0]


def test_tuned_gains_are_used_and_recorded(small: dict[str, Any]) -> None:
    for scenario in {r["scenario"] for r in small["rows"]}:
        rows = {r["tuned"]: r for r in small["rows"] if r["scenario"] == scenario and r["label"] == "csmc"}
        assert rows[True]["gains"]["K"] == [3.0, 3.0]  # a number sets both axes
        assert rows[True]["gains"]["Phi"] == [0.04, 0.06]
        assert rows[False]["gains"]["K"] == [2.0, 2.0]
        assert rows[True]["rms"] != rows[False]["rms"]


def test_an_observers_settings_are_named_in_its_row_and_tuned_ones_reach_its_runs(tmp_path: Path) -> None:
    """The plan's rows name the label's observer settings (eso's omega); no run is needed to see them."""
    folder = tmp_path / "t"
    folder.mkdir()
    entry = {"gains": {"K": 3.0, "observer.omega": 35.0}, "test_rms": 1e-3, "within_budget": True}
    write_json_checked(folder / "tune.json", {"labels": {"csmc+eso": entry}})
    spec = BenchmarkSpec(
        labels=("csmc+eso", "nftsmc+do"), seeds=1, duration=DURATION, tuned=read_tuned(folder)
    )
    parts = plan(spec)
    default = parts[0]
    assert default.gains["csmc+eso"]["observer.omega"] == [20.0, 20.0]  # ESOGains' default
    assert default.gains["nftsmc+do"]["observer.Gamma"] == [200.0, 200.0]  # the key kept
    for part in parts:
        point = part.sweep.points()[0]
        at = part.sweep.scenario_at(point)
        run = part.sweep.loop.resolve(at, point, "csmc+eso", 0, part.sweep.base_gains)
        assert list(run.observer_values["omega"]) == part.gains["csmc+eso"]["observer.omega"]
    tuned = [part for part in parts if part.tuned]
    assert tuned
    assert all(part.gains["csmc+eso"]["observer.omega"] == [35.0, 35.0] for part in tuned)


def test_the_schema_check_finds_what_is_wrong(small: dict[str, Any]) -> None:
    doc = copy.deepcopy(small)
    del doc["machine"]
    assert problems(doc) == ["machine: missing"]
    doc = copy.deepcopy(small)
    doc["schema"] = 1  # before the one Metrics: other numbers under the same names
    assert problems(doc) == ["schema = 1: this uvms reads schema 2"]
    doc = copy.deepcopy(small)
    doc["suite_version"] = "99"
    doc["rows"][0]["rms"] = doc["rows"][0]["rms_band"][1] * 2
    doc["rows"][1]["hf_share_band"] = [0.1]
    doc["rows"][2]["label"] = "mine"
    found = problems(doc)
    assert len(found) == 4
    assert found[0].startswith("suite_version = '99': unknown")
    assert any(p.startswith("rows[0].rms = ") and "outside its band" in p for p in found)
    assert "rows[1].hf_share_band = [0.1]: must be [p05, p95]" in found
    assert "rows[2].label = 'mine': not in labels" in found


def test_compare_flags_a_changed_row_and_only_that(small: dict[str, Any]) -> None:
    assert changes(small, copy.deepcopy(small)) == []
    new = copy.deepcopy(small)
    row = new["rows"][3]
    row["control_energy"] *= 1.5
    row["control_energy_band"] = [v * 1.5 for v in row["control_energy_band"]]
    removed = new["rows"].pop(0)
    found = changes(small, new)
    assert [(c.row, c.what) for c in found] == [
        (f"{removed['scenario']} / {removed['label']} (default gains)", "removed"),
        (
            f"{row['scenario']} / {row['label']} ({'tuned' if row['tuned'] else 'default'} gains)",
            "control_energy",
        ),
    ]
    assert found[1].text().endswith("(+0.5 relative)")


def test_the_leaderboard_shows_every_row_with_its_band(small: dict[str, Any]) -> None:
    page = build_leaderboard(small)
    assert page.count('<table class="leaderboard"') == len(small["suite"])
    assert page.count('<svg class="band"') == len(small["rows"]) * len(ROW_METRICS)
    for row in small["rows"]:
        assert f'data-value="{row["rms"]!r}"' in page
    assert not re.search(r'(src|href)="(https?:)?//', page)  # self-contained


def _invoke(*args: str) -> Any:
    return CliRunner().invoke(app, ["benchmark", *args])


def test_quick_from_the_command_line_then_compare_flags_the_row_that_changed(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    first = _invoke("--quick", "--labels", "csmc", "--out", str(out), "--quiet")
    assert first.exit_code == 0, first.output
    doc = json.loads((out / "benchmark.json").read_text(encoding="utf-8"))
    assert problems(doc) == []
    assert (
        doc["protocol"] | {"quick": True, "seeds": QUICK.seeds, "duration": QUICK.duration} == doc["protocol"]
    )
    assert (out / "index.html").is_file()
    assert (out / "runs.parquet").is_file()
    assert not (out / ".uvms.lock").exists()  # released
    again = _invoke("--quick", "--labels", "csmc", "--out", str(out), "--quiet")
    assert again.exit_code == 1
    assert "already holds results (benchmark.json, index.html, runs.parquet)" in again.output
    old = copy.deepcopy(doc)
    old["rows"][2]["rms"] *= 0.5
    old["rows"][2]["rms_band"] = [v * 0.5 for v in old["rows"][2]["rms_band"]]
    write_json_checked(tmp_path / "old.json", old)  # a result edited with its record: the rows differ
    second = _invoke(
        "--quick", "--labels", "csmc", "--out", str(out), "--force", "--compare", str(tmp_path / "old.json")
    )
    assert second.exit_code == 0, second.output
    flagged = [line for line in second.stdout.splitlines() if line.startswith("changed:")]
    was, now = old["rows"][2], doc["rows"][2]
    expected = (
        f"{was['scenario']} / csmc (default gains): rms {was['rms']:.6g} → {now['rms']:.6g} (+1 relative)"
    )
    assert flagged == [f"changed: {expected}"]  # every other row is bit for bit the same


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--labels", "csmc,mine"], "--labels: 'mine': unknown controller 'mine'"),
        (["--suite", "7"], "--suite = '7': unknown benchmark suite; known: 1"),
        (["--quick", "--seeds", "5"], "--seeds = 5: conflicts with --quick"),
        (["--seeds", "0"], "--seeds = 0: must be an integer >= 1"),
    ],
)
def test_bad_input_is_one_line_before_any_run(tmp_path: Path, args: list[str], message: str) -> None:
    out = tmp_path / "never"
    shown = _invoke(*args, "--out", str(out))
    assert shown.exit_code == 1
    lines = shown.output.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"error: {message}"), lines[0]
    assert not out.exists()


def test_bad_tuned_gains_are_named(tmp_path: Path) -> None:
    folder = _tune_file(tmp_path / "t", {"K": 3.0, "zeta": 1.0})
    shown = _invoke("--tuned", str(folder), "--out", str(tmp_path / "never"))
    assert shown.exit_code == 1
    assert "labels.csmc.gains.zeta = 1.0: csmc has no such gain" in shown.output
    folder = _tune_file(tmp_path / "u", {"K": -1.0})
    shown = _invoke("--tuned", str(folder), "--out", str(tmp_path / "never"))
    assert shown.exit_code == 1
    assert "K" in shown.output
    assert "-1.0" in shown.output
    shown = _invoke("--tuned", str(tmp_path / "nothing"), "--out", str(tmp_path / "never"))
    assert "no tune.json there" in shown.output
    assert not (tmp_path / "never").exists()


def test_the_default_labels_follow_the_registries_by_one_documented_rule(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from uvms.controllers import REGISTRY
    from uvms.observers import REGISTRY as OBSERVERS

    controllers = ("csmc", "ntsmc", "nftsmc", "ctc", "stsmc", "pid")
    # full: every controller with every observer (C × O); --quick: every controller alone and
    # every observer on nftsmc (C + O − 1), docs/benchmark.md
    assert BenchmarkSpec().labels == registered_labels()
    assert registered_labels() == tuple(c + o for c in controllers for o in ("", "+do", "+eso"))
    assert BenchmarkSpec(quick=True).labels == quick_labels()
    assert quick_labels() == ("csmc", "ntsmc", "nftsmc", "nftsmc+do", "nftsmc+eso", "ctc", "stsmc", "pid")
    assert BenchmarkSpec(labels=("pid",), quick=True).labels == ("pid",)
    # read from the registries when asked: a controller or an observer registered since is in
    monkeypatch.setitem(REGISTRY, "mine", REGISTRY["csmc"])
    monkeypatch.setitem(OBSERVERS, "myobs", OBSERVERS["do"])
    assert quick_labels()[-2:] == ("pid", "mine")
    assert "nftsmc+myobs" in quick_labels()
    assert {"mine", "mine+do", "mine+eso", "mine+myobs", "csmc+myobs"} <= set(registered_labels())
