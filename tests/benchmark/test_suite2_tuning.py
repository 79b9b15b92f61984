"""Suite 2's tuned baselines: one study per machine and task, seeds disjoint, gains stored and reused.

The training seeds of every study are never the benchmark's test seeds (compared as sets, and a
shared one refused); a small tuned run stores each study's gains in ``benchmark.json``, every entry
runs at its group's tuned gains, and a later run that reuses them (``--tuned DIR``) gives the same
tuned rows bit for bit; a result of another suite version is refused in one line. Suite 2's rows
carry the peak error and the posture deviation (the peak at or above the RMS); suite 1's and
``spatial-1``'s rows keep their metrics.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from uvms.benchmark import BenchmarkSpec, problems, run_benchmark
from uvms.benchmark.run import GENERAL_ROW_METRICS, OWN_ROW_METRICS, ROW_METRICS, plan
from uvms.benchmark.store import save_benchmark
from uvms.benchmark.suite import BASE_SEED, EVENT_TIME, PROTOCOLS
from uvms.benchmark.tuning import (
    FULL_TUNING,
    QUICK_TUNING,
    TUNE_SEED,
    TuningProtocol,
    apply_tuning,
    check_disjoint,
    groups,
    read_tuning,
    study_draws,
    study_spec,
    tune_suite,
)
from uvms.cli import app
from uvms.controllers import GainWarning
from uvms.sweeps.spec import seed_of
from uvms.tune.spec import run_seed

runner = CliRunner()
LABELS = ("pid",)
TINY = TuningProtocol(trials=2, train_seeds=1, duration=2.0)


def test_one_study_per_machine_and_task_on_its_first_entry() -> None:
    spec = BenchmarkSpec(suite_version="2", labels=LABELS, quick=True)
    found = {key: [e.name for e in entries] for key, entries in groups(spec).items()}
    assert found == {
        "bluerov2-heavy-alpha-m3": ["helix-current", "payload", "thruster-loss-told", "thruster-loss-untold"],
        "bluerov2-heavy-alpha-m6": ["pose"],
        "rexrov-m3": ["rexrov-oberon"],
        "alpha5-fixed-m3": ["alpha5-fixed"],
    }
    for entries in groups(spec).values():
        study = study_spec(spec, entries, QUICK_TUNING)
        assert not study.scenario.events  # the events stay unknown to the tuning
        assert (study.trials, study.train_seeds, study.scenario.duration) == (3, 1, 10.0)
        assert study.machine() == spec.machine(entries[0])
        # the drawn fields' values the study runs at, as tuning.drawn stores them
        draws = study_draws(entries)
        assert set(draws) == set(entries[0].drawn)
        for name, value in draws.items():
            assert getattr(study.scenario, name) == value
            test_values = {entries[0].draws(seed_of(BASE_SEED, j))[name] for j in range(10)}
            assert value not in test_values  # a training draw, not a test seed's


@pytest.mark.parametrize("quick", [True, False])
def test_the_training_seeds_are_disjoint_from_the_test_seeds(quick: bool) -> None:
    protocol = PROTOCOLS["2"][quick]
    tuning = QUICK_TUNING if quick else FULL_TUNING
    spec = BenchmarkSpec(suite_version="2", labels=LABELS, quick=quick)
    tests = {seed_of(BASE_SEED, j) for j in range(protocol.seeds)}
    for entries in groups(spec).values():
        study = study_spec(spec, entries, tuning)
        train = set(study.train_seed_list())
        assert len(train) == tuning.train_seeds
        assert len(tests) == protocol.seeds
        assert not train & tests
    # far beyond either protocol: a thousand test seeds against a hundred training ones
    many = {seed_of(BASE_SEED, j) for j in range(1000)}
    assert len(many) == 1000
    assert not {run_seed(TUNE_SEED, branch, j) for branch in (0, 1) for j in range(100)} & many


def test_a_shared_seed_is_refused_before_any_trial(monkeypatch: pytest.MonkeyPatch) -> None:
    spec = BenchmarkSpec(suite_version="2", labels=LABELS, quick=True)
    entries = next(iter(groups(spec).values()))
    study = study_spec(spec, entries, QUICK_TUNING)
    import uvms.benchmark.tuning as tuning

    monkeypatch.setattr(tuning, "test_seeds", lambda _spec: [*study.train_seed_list(), 1])
    with pytest.raises(ValueError, match=r"^tuning: seed = 2018: its seeds \[\d+\] are among the benchmark"):
        check_disjoint(study, spec)


def test_suite_2s_rows_have_peak_error_and_posture_the_others_keep_theirs() -> None:
    assert BenchmarkSpec(suite_version="1", labels=LABELS).metrics() == ROW_METRICS
    assert set(BenchmarkSpec(suite_version="spatial-1", labels=LABELS).metrics()) >= set(GENERAL_ROW_METRICS)
    assert not set(OWN_ROW_METRICS) & set(BenchmarkSpec(suite_version="spatial-1", labels=LABELS).metrics())
    assert set(OWN_ROW_METRICS) <= set(BenchmarkSpec(suite_version="2", labels=LABELS).metrics())


@pytest.fixture(scope="module")
def tuned_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[BenchmarkSpec, dict[str, Any], Path]:
    """Suite 2 with one label, tuned with 2 trials on 1 seed of 2 s, run on 1 seed past the events; stored."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        spec = BenchmarkSpec(suite_version="2", labels=LABELS, seeds=1, duration=EVENT_TIME + 0.5)
        tuned = apply_tuning(spec, tune_suite(spec, TINY))
        result = run_benchmark(tuned)
    folder = tmp_path_factory.mktemp("tuned")
    save_benchmark(result.document, result.table, folder)
    return tuned, result.document, folder


@pytest.mark.slow
def test_every_entry_runs_at_its_groups_tuned_gains_stored_with_the_result(
    tuned_run: tuple[BenchmarkSpec, dict[str, Any], Path],
) -> None:
    spec, doc, _ = tuned_run
    assert problems(doc) == []
    assert json.loads(json.dumps(doc, allow_nan=False)) == doc
    record = doc["tuning"]
    assert record["protocol"] == {
        "trials": 2,
        "train_seeds": 1,
        "duration": 2.0,
        "test_seeds": 1,
        "seed": 2018,
    }
    assert doc["tuned_from"] == "--tune"
    assert record["from"] is None
    for key, study in record["studies"].items():
        for label in LABELS:  # the same trials for every label, on the training seeds only
            assert len(study["labels"][label]["trials"]) == TINY.trials
        assert study["train_seeds"] == [run_seed(TUNE_SEED, 0, 0)]
        assert key.startswith(study["plant"]["model"])
    # the drawn current the m3 study ran at is stored (helix-current, its group's first entry)
    assert set(record["drawn"]) == set(record["studies"])
    assert set(record["drawn"]["bluerov2-heavy-alpha-m3"]) == {"current_direction"}
    assert not record["drawn"]["alpha5-fixed-m3"]
    rows = {(r["scenario"], r["tuned"]): r for r in doc["rows"]}
    for entry in spec.scenarios:
        study = record["studies"][record["scenarios"][entry.name]]
        assert rows[(entry.name, True)]["gains"] == study["labels"]["pid"]["gains"]
        assert (entry.name, False) in rows
    for row in doc["rows"]:
        assert row["e_max"] >= row["rms"] > 0  # the peak of ‖e‖ bounds its RMS
        assert row["max_posture_deviation_deg"] >= 0


@pytest.mark.slow
def test_a_later_run_reuses_the_stored_gains_bit_for_bit(
    tuned_run: tuple[BenchmarkSpec, dict[str, Any], Path],
) -> None:
    spec, doc, folder = tuned_run
    fresh = BenchmarkSpec(suite_version="2", labels=LABELS, seeds=1, duration=EVENT_TIME + 0.5)
    reused = apply_tuning(fresh, read_tuning(folder, "2"), f"--tuned {folder}")
    assert reused.tuned_by_scenario == spec.tuned_by_scenario
    assert reused.tuning is not None
    assert reused.tuning["studies"] == doc["tuning"]["studies"]
    assert reused.tuning["from"] == reused.tuned_from == f"--tuned {folder}"
    # the same sweeps, so the same runs bit for bit (two runs of one sweep repeat: test_suite2)
    assert [p.sweeps for p in plan(reused)] == [p.sweeps for p in plan(spec)]
    assert [p.gains for p in plan(reused) if p.tuned] == [
        r["gains"] and {r["label"]: r["gains"]} for r in doc["rows"] if r["tuned"]
    ]


@pytest.mark.slow
def test_a_result_of_another_suite_version_is_refused_in_one_line(
    tuned_run: tuple[BenchmarkSpec, dict[str, Any], Path], tmp_path: Path
) -> None:
    _, _, folder = tuned_run
    with pytest.raises(ValueError, match=r"suite_version = '2': this run is suite 'spatial-1'"):
        read_tuning(folder, "spatial-1")
    for suite in ("spatial-1", "1"):
        out = tmp_path / "o"
        result = runner.invoke(
            app, ["benchmark", "--suite", suite, "--tuned", str(folder), "--out", str(out)]
        )
        assert result.exit_code == 1, result.output
        text = " ".join(result.output.split())
        assert f"--tuned {folder}: suite_version = '2'" in text
        assert len(result.output.strip().splitlines()) == 1, result.output
        assert not out.exists()


def test_the_cli_refuses_tune_off_suite_2_and_with_tuned(tmp_path: Path) -> None:
    cases = [
        (["--suite", "1", "--tune"], "error: --tune: suite 1 runs one machine"),
        (["--suite", "2", "--tune", "--tuned", str(tmp_path)], "error: --tuned"),
        (["--suite", "2", "--tuned", str(tmp_path)], "no benchmark.json there"),
    ]
    for args, message in cases:
        out = tmp_path / "o"
        result = runner.invoke(app, ["benchmark", *args, "--labels", "pid", "--out", str(out)])
        assert result.exit_code == 1, result.output
        assert message in " ".join(result.output.split()), result.output
        assert len(result.output.strip().splitlines()) == 1, result.output
        assert not out.exists()


def test_the_plan_runs_each_entry_at_its_own_tuned_gains() -> None:
    from uvms.benchmark.tuned import Tuned

    spec = BenchmarkSpec(
        suite_version="2",
        labels=LABELS,
        seeds=1,
        duration=EVENT_TIME + 0.5,
        tuned_by_scenario={"pose": {"pid": Tuned({"Kp": 3.0}, None)}},
    )
    tuned = [part for part in plan(spec) if part.tuned]
    assert [part.scenario.name for part in tuned] == ["pose"]
    assert tuned[0].gains["pid"]["Kp"] == [3.0] * 6
    with pytest.raises(ValueError, match=r"^tuned_by_scenario: 'nowhere': not a scenario of suite 2"):
        BenchmarkSpec(suite_version="2", labels=LABELS, tuned_by_scenario={"nowhere": {}})


def _options_given(monkeypatch: pytest.MonkeyPatch, args: list[str], tmp_path: Path) -> dict[str, Any]:
    """What ``uvms benchmark ARGS`` hands its body (``uvms.cli.benchmark.run``), which runs nothing here."""
    import uvms.cli.benchmark as command

    seen: dict[str, Any] = {}

    def body(spec: BenchmarkSpec, *rest: Any) -> None:
        seen.update(spec=spec, tune=rest[5], backend=rest[6])

    monkeypatch.setattr(command, "run", body)
    result = runner.invoke(app, ["benchmark", *args, "--labels", "pid", "--out", str(tmp_path / "o")])
    assert result.exit_code == 0, result.output
    seen["output"] = result.output
    return seen


@pytest.mark.parametrize(
    ("args", "tunes"),
    [
        (["--suite", "2", "--quick"], True),  # the default: default and tuned gains
        (["--suite", "2", "--quick", "--tune"], True),
        (["--suite", "2", "--quick", "--no-tune"], False),
        (["--suite", "1", "--quick"], False),  # suites 1 and spatial-1 as before
        (["--suite", "1", "--quick", "--no-tune"], False),
        (["--scenario", "spatial", "--quick"], False),
    ],
)
def test_suite_2_tunes_by_default_the_others_do_not(
    args: list[str], tunes: bool, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    assert _options_given(monkeypatch, args, tmp_path)["tune"] is tunes


def test_stored_gains_are_reused_without_tuning() -> None:
    from uvms.cli.benchmark import _resolve_tune

    spec = BenchmarkSpec(suite_version="2", labels=LABELS, quick=True)
    assert _resolve_tune(spec, None, None) is True
    assert _resolve_tune(spec, None, Path("earlier")) is False  # --tuned DIR: its gains, not tuned again
    assert _resolve_tune(spec, False, None) is False
    assert _resolve_tune(BenchmarkSpec(suite_version="1", labels=LABELS), None, None) is False


def test_the_estimate_counts_the_tuning_trials_and_the_tuned_runs() -> None:
    from uvms.cli._source import step_cost

    spec = BenchmarkSpec(suite_version="2", labels=LABELS, quick=True)
    studies = [study_spec(spec, entries, QUICK_TUNING) for entries in groups(spec).values()]
    # each study: its trials on the training seeds, tuned and default gains on its test seed, and
    # the budget's reference (nftsmc+do, not tuned here) at its defaults on the training seeds
    per_study = QUICK_TUNING.trials * QUICK_TUNING.train_seeds + 2 * 1 + QUICK_TUNING.train_seeds
    assert [s.n_runs for s in studies] == [per_study] * 4
    trial_steps = sum(
        per_study * s.scenario.control_samples() * s.scenario.steps_per_control() for s in studies
    )
    scenarios = [spec.entry_scenario(e) for e in spec.scenarios]
    runs = 2 * len(scenarios) * 3  # every entry x 3 seeds, at default and at tuned gains
    steps = sum(2 * 3 * sc.control_samples() * sc.steps_per_control() for sc in scenarios)
    seconds = sum(
        n * s.scenario.control_samples() * s.scenario.steps_per_control() * step_cost(s.scenario)
        for s, n in zip(studies, [per_study] * 4, strict=True)
    ) + sum(2 * 3 * sc.control_samples() * sc.steps_per_control() * step_cost(sc) for sc in scenarios)
    from uvms.benchmark.run import plan
    from uvms.cli._common import WorkPart
    from uvms.cli.benchmark import _work

    work = _work(spec, plan(spec), True)
    assert [(w.name, w.runs, w.steps) for w in work] == [
        ("tuning", 4 * per_study, trial_steps),
        ("benchmark", runs, steps),
    ]
    assert sum(w.seconds for w in work) == pytest.approx(seconds, rel=1e-12)
    alone = _work(spec, plan(spec), False)  # --no-tune: the default gains' runs only
    assert [(w.name, w.runs, w.steps) for w in alone] == [("benchmark", runs // 2, steps / 2)]
    assert isinstance(alone[0], WorkPart)


def test_the_estimate_says_its_parts_before_the_work(capsys: pytest.CaptureFixture[str]) -> None:
    from uvms.cli._common import WorkPart, announce_work

    parts = [
        WorkPart("tuning", 4472, 1.4534e8, 1282.7, "trial runs"),
        WorkPart("benchmark", 2520, 1.728e8, 1465.9),
    ]
    announce_work(parts, False, spread=2, stop="Ctrl-C stops it")
    text = " ".join(capsys.readouterr().err.split())
    assert text == (
        "tuning: 4,472 trial runs, 1.45e+08 integration steps; benchmark: 2,520 runs, 1.73e+08 "
        "integration steps: about 22.9 minutes of work on 2 cores at each machine's cost a step; "
        "Ctrl-C stops it"
    )
    announce_work(parts[1:], False, spread=2, stop="Ctrl-C stops it")  # one part: said as before
    text = " ".join(capsys.readouterr().err.split())
    assert text.startswith(
        "2,520 runs, 1.73e+08 integration steps: about 12.2 minutes of work on 2 cores at ~8.48"
    )


def test_suite_2_says_nftsmcs_gain_warning_once_as_one_line(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    # every run of NFTSMC at gamma = 1.4 <= p/q = 5/3 (its default on suite 2's machines) would warn;
    # the runs resolve their gains silenced, and the command says it once, through its console
    import uvms.cli.benchmark as command

    monkeypatch.setattr(command, "run", lambda *a: None)
    for args in (["--no-tune"], []):
        result = runner.invoke(
            app,
            ["benchmark", "--suite", "2", "--quick", *args, "--labels", "pid,nftsmc,nftsmc+do", "--out", "o"],
        )
        assert result.exit_code == 0, result.output
        text = result.output
        assert text.count("NFTSMC gamma = 1.4") == 1, text
        assert "warning: NFTSMC gamma = 1.4 <= p/q = 5/3: allowed, not fast; docs/controllers.md" in text
        assert "GainWarning" not in text  # no raw Python warning
        assert ".py:" not in text
    result = runner.invoke(app, ["benchmark", "--suite", "2", "--quick", "--labels", "pid", "--out", "o"])
    assert "NFTSMC" not in result.output  # no NFTSMC label: nothing to say
