"""The benchmark on a general scenario: its rows are direct runs' medians, its schema holds, it repeats.

A general suite (``spatial-1``) runs through the general loop (the sweeps' spatial kind). Each row
is checked against :func:`uvms.simulation.general.simulate_general` of the same scenario, gains and
seeds; tuned gains from a study on another machine are refused in one line.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms.atomic import write_json_checked
from uvms.benchmark import (
    BASE_SEED,
    GENERAL_ROW_METRICS,
    SUITES,
    BenchmarkSpec,
    changes,
    problems,
    read_tuned,
    run_benchmark,
)
from uvms.benchmark.run import machine_metrics, plan
from uvms.cli import app
from uvms.report.leaderboard import HEADERS, build_leaderboard
from uvms.scenario import spatial
from uvms.simulation.general import simulate_general
from uvms.sweeps.spec import SweepSpec

LABELS = ("csmc", "nftsmc+do")
DURATION = 1.0
PLANT = {"kind": "general", "model": "bluerov2-heavy-alpha", "task_dim": 3}
TUNED = {"K": 3.0, "Phi": [0.04, 0.05, 0.06], "lam": 2.0}

runner = CliRunner()


def _tune_file(folder: Path, gains: dict[str, Any], plant: dict[str, Any] | None) -> Path:
    """A ``tune.json`` of CSMC's gains, tuned on ``plant`` (None: a file of before plants were named)."""
    folder.mkdir(parents=True, exist_ok=True)
    entry = {"gains": gains, "test_rms": 1e-3, "control_energy": 1.0, "within_budget": True}
    write_json_checked(
        folder / "tune.json", {"labels": {"csmc": entry}, **({"plant": plant} if plant else {})}
    )
    return folder


@pytest.fixture(scope="module")
def general(tmp_path_factory: pytest.TempPathFactory) -> tuple[BenchmarkSpec, dict[str, Any]]:
    """The general suite with two labels, 2 seeds of a second, CSMC tuned too."""
    tuned = _tune_file(tmp_path_factory.mktemp("tuned"), TUNED, PLANT)
    spec = BenchmarkSpec(
        suite_version="spatial-1",
        labels=LABELS,
        seeds=2,
        duration=DURATION,
        tuned=read_tuned(tuned, PLANT, "diagonal"),
    )
    return spec, run_benchmark(spec).document


def test_the_document_follows_the_schema_and_names_its_plant(general: tuple[BenchmarkSpec, Any]) -> None:
    _, doc = general
    assert problems(doc) == []
    assert json.loads(json.dumps(doc, allow_nan=False)) == doc  # plain JSON, no NaN
    assert doc["plant"] == PLANT
    assert doc["metrics"] == list(machine_metrics(spatial()))  # what the BlueROV2 with its arm has
    assert set(GENERAL_ROW_METRICS) < set(doc["metrics"])
    assert [s["name"] for s in doc["suite"]] == [e.name for e in SUITES["spatial-1"]]
    assert len(doc["rows"]) == len(SUITES["spatial-1"]) * (len(LABELS) + 1)  # + CSMC tuned, each scenario
    broken = json.loads(json.dumps(doc))
    del broken["rows"][0]["thrust_energy_band"]
    assert problems(broken) == ["rows[0].thrust_energy_band = 'missing': must be [p05, p95]"]


def test_each_row_is_the_median_of_direct_runs(general: tuple[BenchmarkSpec, Any]) -> None:
    _, doc = general
    seeds = [SweepSpec(base_seed=BASE_SEED, seeds=2).run_seed(j) for j in range(2)]
    for entry in SUITES["spatial-1"]:
        scenario = spatial(**entry.changes, duration=DURATION)
        for label, tuned in (("nftsmc+do", False), ("csmc", False), ("csmc", True)):
            (row,) = [
                r
                for r in doc["rows"]
                if (r["scenario"], r["label"], r["tuned"]) == (entry.name, label, tuned)
            ]
            runs = [simulate_general(scenario, label, seed=s, gains=TUNED if tuned else None) for s in seeds]
            assert row["completed"] == 2
            assert row["rms"] == pytest.approx(np.median([r.metrics.rms for r in runs]), rel=1e-12)
            assert row["rms_z"] == pytest.approx(np.median([r.metrics.rms_axes[2] for r in runs]), rel=1e-12)
            assert row["thrust_energy"] == pytest.approx(
                np.median([r.metrics.thrust_energy for r in runs]), rel=1e-12
            )
            energy = [r.metrics.control_energy for r in runs]  # measured ∫‖τ‖² dt, not tau_rms² · T
            assert row["control_energy"] == pytest.approx(np.median(energy), rel=1e-12)
            tv = [r.metrics.chattering for r in runs]  # per second
            assert row["chattering"] == pytest.approx(np.median(tv), rel=1e-12)
            if tuned:  # every gain the runs used: the tuned ones on every task axis, the base's
                assert {k: row["gains"][k] for k in TUNED} == {
                    "K": [3.0] * 3,
                    "Phi": TUNED["Phi"],
                    "lam": [2.0] * 3,
                }


def test_two_runs_with_the_same_seeds_are_identical(general: tuple[BenchmarkSpec, Any]) -> None:
    spec, doc = general
    again = run_benchmark(spec).document
    assert again["rows"] == doc["rows"]
    assert [c.what for c in changes(doc, again)] == []


def test_the_leaderboard_shows_the_general_columns(general: tuple[BenchmarkSpec, Any]) -> None:
    _, doc = general
    html = build_leaderboard(doc)
    for name in ("thrust_energy", "saturation_share", "max_roll_pitch_deg", "rms_z"):
        assert HEADERS[name] in html
    assert HEADERS["hf_share"] in html  # measured on every machine (docs/metrics.md)
    assert "bluerov2-heavy-alpha (general, task_dim 3)" in html
    for entry in SUITES["spatial-1"]:
        assert entry.name in html


def test_an_eso_rows_bandwidth_is_named_and_a_tuned_one_reaches_its_runs(tmp_path: Path) -> None:
    """The plan's rows name eso's ω_o per task axis; a tuned ω_o is the one its runs resolve."""
    folder = tmp_path / "t"
    folder.mkdir()
    entry = {"gains": {"K": 3.0, "observer.omega": [30.0, 35.0, 40.0]}, "test_rms": 1e-3}
    write_json_checked(folder / "tune.json", {"labels": {"csmc+eso": entry}, "plant": PLANT})
    spec = BenchmarkSpec(
        suite_version="spatial-1",
        labels=("csmc+eso",),
        seeds=1,
        duration=DURATION,
        tuned=read_tuned(folder, PLANT, "diagonal"),
    )
    parts = plan(spec)
    assert {tuple(p.gains["csmc+eso"]["observer.omega"]) for p in parts} == {(20.0,) * 3, (30.0, 35.0, 40.0)}
    for part in parts:
        point = part.sweep.points()[0]
        at = part.sweep.scenario_at(point)
        run = part.sweep.loop.resolve(at, point, "csmc+eso", 0, part.sweep.base_gains)
        assert list(run.observer_values["omega"]) == part.gains["csmc+eso"]["observer.omega"]


def test_gains_tuned_on_another_machine_are_refused_in_one_line(tmp_path: Path) -> None:
    planar = _tune_file(tmp_path / "planar", {"K": 3.0}, None)  # older: no plant, the paper's machine
    with pytest.raises(ValueError, match=r"tuned on paper-planar \(general, task_dim 2\), but this run is on "
                       r"bluerov2-heavy-alpha \(general, task_dim 3\)") as caught:  # fmt: skip
        read_tuned(planar, PLANT, "diagonal")
    assert "\n" not in str(caught.value)
    general = _tune_file(tmp_path / "general", TUNED, PLANT)
    with pytest.raises(ValueError, match=r"tuned on bluerov2-heavy-alpha .* this run is on paper-planar"):
        read_tuned(general)
    rexrov = _tune_file(tmp_path / "rexrov", TUNED, {**PLANT, "model": "rexrov"})
    with pytest.raises(ValueError, match="tuned on rexrov"):
        read_tuned(rexrov, PLANT, "diagonal")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scenario", "spatial", "--suite", "1"], "error: --suite 1: the paper's condition"),
        (["--suite", "spatial-2"], "error: --suite = 'spatial-2': unknown benchmark suite"),
        (["--scenario", "spatial", "--quick", "--seeds", "5"], "error: --seeds = 5: conflicts with --quick"),
    ],
)
def test_bad_options_are_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    out = tmp_path / "bad"
    result = runner.invoke(app, ["benchmark", *args, "--out", str(out)])
    assert result.exit_code == 1, result.output
    assert message in result.output
    assert "Traceback" not in result.output
    assert not out.exists()


def test_the_cli_refuses_a_tune_result_of_the_other_kind(tmp_path: Path) -> None:
    planar = _tune_file(tmp_path / "planar", {"K": 3.0}, None)
    general = _tune_file(tmp_path / "general", TUNED, PLANT)
    for args, tuned_on in ((["--scenario", "spatial"], planar), ([], general)):
        result = runner.invoke(
            app, ["benchmark", *args, "--tuned", str(tuned_on), "--out", str(tmp_path / "o")]
        )
        assert result.exit_code == 1, result.output
        assert f"error: --tuned {tuned_on}: tuned on" in result.output
        assert len(result.output.strip().splitlines()) == 1, result.output


def test_benchmark_quick_on_the_spatial_scenario_writes_its_files(tmp_path: Path) -> None:
    out = tmp_path / "b"
    result = runner.invoke(
        app, ["benchmark", "--scenario", "spatial", "--quick", "--labels", "csmc", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    for name in ("benchmark.json", "index.html", "runs.parquet"):
        assert (out / name).is_file(), name
    doc = json.loads((out / "benchmark.json").read_text())
    assert problems(doc) == []
    assert doc["suite_version"] == "spatial-1"
    assert doc["protocol"]["seeds"] == 3
    assert doc["protocol"]["duration"] == 10.0
    assert "Benchmark suite spatial-1 on bluerov2-heavy-alpha" in " ".join(result.output.split())
