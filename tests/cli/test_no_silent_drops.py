"""Issue 24's "no silent drops" and "messages": refused in one line before any work, or warned.

Each option a command would ignore, or a setting it cannot read, is refused in one line before
any work, or said in a ``warning:`` line.

Each test fails on the behaviour before the fix (recorded in the tests' comments): a sweep that
ran with one of two values given for a field, a traceback, a kilobyte of repr.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms.atomic import write_json_checked
from uvms.cli import app

runner = CliRunner()
TINY = ["--seeds", "1", "--labels", "csmc", "--duration", "1", "--quiet"]


def _lines(output: str) -> list[str]:
    return [line for line in output.splitlines() if line.strip()]


def _one_error(result) -> str:  # type: ignore[no-untyped-def]
    """The one ``error:`` line of a refused command (exit 1, no traceback, nothing on stdout)."""
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    lines = [line for line in _lines(result.output) if not line.startswith("warning: NFTSMC gamma")]
    assert len(lines) == 1, lines  # (beside the default gains' one documented warning)
    assert lines[0].startswith("error: ")
    return " ".join(lines[0].split())


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        # before: ran K = 1, 2 (the option's 5 silently dropped)
        (["--grid", "K=1,2", "--K", "5"], "--grid K=1,2: the field K is already given by --K 5"),
        # before: ran uncertainty = 0.5 alone
        (
            ["--uncertainty", "0.2", "--grid", "uncertainty=0.5"],
            "--grid uncertainty=0.5: the field uncertainty is already given by --uncertainty 0.2",
        ),
        # before: ran K = 5 alone (the first --grid dropped)
        (["--grid", "K=1,2", "--grid", "K=5"], "--grid K=5: the field K is already given by --grid K=1,2"),
        # before: two identical runs, one per Γ
        (
            ["--Gamma", "1,5"],
            "--Gamma 1,5: the observer gain Γ is swept, but no label has an observer with it (labels csmc)",
        ),
        (
            ["--grid", "Gamma=2"],
            "--grid Gamma=2: the observer gain Γ is swept, but no label has an observer with it "
            "(labels csmc)",
        ),
    ],
)
def test_a_sweep_field_given_twice_or_to_no_effect_is_refused(args: list[str], expected: str) -> None:
    result = runner.invoke(app, ["sweep", *args, *TINY])
    assert expected in _one_error(result)


def test_an_observer_gain_swept_beside_labels_without_one_is_said_once() -> None:
    from uvms.cli.sweep import build_spec, sweep_notes

    spec = build_spec({"Gamma": "1,5"}, [], "csmc,ntsmc,nftsmc+do", 1, 0, 1.0, "zero-mean")
    assert sweep_notes(spec) == [
        "the observer setting Gamma is swept, but csmc, ntsmc have no observer with it: their runs are "
        "the same at every value"
    ]
    spec = build_spec({}, ["omega=5,10"], "csmc+do,csmc+eso", 1, 0, 1.0, "zero-mean")
    assert sweep_notes(spec) == [
        "the observer setting omega is swept, but csmc+do has no observer with it: its runs are the "
        "same at every value"
    ]
    assert sweep_notes(build_spec({"Gamma": "1,5"}, [], "nftsmc+do", 1, 0, 1.0, "zero-mean")) == []
    assert sweep_notes(build_spec({"K": "1,5"}, [], "csmc", 1, 0, 1.0, "zero-mean")) == []


@pytest.mark.parametrize(("setting", "rule"), [("abc", "give bytes"), ("-5", "must be more than 0")])
@pytest.mark.parametrize(
    "args",
    [
        ["simulate", "--duration", "1"],  # before: a traceback (a ValueError nobody caught)
        ["compare", "--duration", "1"],
        ["release", "--duration", "1"],
        # before: ran as if the setting were unset
        ["tune", "--labels", "csmc", "--trials", "1", "--duration", "1"],
        ["benchmark", "--quick", "--labels", "csmc"],
        ["sweep", *TINY],
    ],
)
def test_an_unreadable_memory_budget_is_one_line_before_any_work(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, setting: str, rule: str, args: list[str]
) -> None:
    monkeypatch.setenv("UVMS_MEMORY_BUDGET", setting)
    out = ["--out", str(tmp_path / "out")] if args[0] in ("tune", "benchmark") else []
    line = _one_error(runner.invoke(app, [*args, *out]))
    assert line.startswith(f"error: UVMS_MEMORY_BUDGET = '{setting}': {rule}")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", ["compare", "simulate", "sweep"])
@pytest.mark.parametrize("name", ["Spatial", "spacial", "Paper"])
def test_a_near_miss_of_a_built_in_scenario_says_which_was_meant(
    command: str, name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # no file of that name here
    line = _one_error(runner.invoke(app, [command, "--scenario", name, "--duration", "1"]))
    assert f"did you mean {name.lower().replace('spacial', 'spatial')}?" in line  # before: "no such file"


def test_tune_refuses_a_budget_the_machines_runs_cannot_measure(tmp_path: Path) -> None:
    # a fixed-base arm has no thrusters: a limit on the thrust energy is one line before any trial
    args = ["tune", "--model", "alpha5-fixed", "--max-thrust-energy", "10", "--out", str(tmp_path / "t")]
    line = _one_error(runner.invoke(app, args))
    assert line.startswith(
        "error: --max-thrust-energy 10.0: the runs of this machine have no metric 'thrust_energy' "
        "(its budget metrics: control_energy, hf_share)"
    )
    assert not (tmp_path / "t").exists()


def test_a_scenario_of_the_other_kind_is_named_not_printed() -> None:
    from uvms.config.spatial import SpatialConfig
    from uvms.scenario import planar_paper, spatial
    from uvms.simulation.closed_loop import simulate
    from uvms.simulation.general import simulate_general

    # before: "scenario = GeneralScenario(model='bluerov2-heavy-alpha', ...": 1.1 KB of repr
    with pytest.raises(ValueError, match=r"^scenario = a GeneralConfig: must be a Scenario") as planar:
        simulate(SpatialConfig(spatial()), "csmc")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^scenario = a Scenario: must be a GeneralScenario") as other:
        simulate_general(planar_paper(), "ctc")  # type: ignore[arg-type]
    assert len(str(planar.value)) < 200
    assert len(str(other.value)) < 200


def test_release_with_a_step_longer_than_the_run_is_refused() -> None:
    # before: a "drift" table of the one logged instant, 0 m in 0 s
    line = _one_error(runner.invoke(app, ["release", "--dt", "100", "--duration", "10"]))
    assert line == "error: --dt = 100 s: longer than the run (--duration = 10 s); give --dt <= --duration"


def test_release_says_when_the_step_moves_the_log_period_and_the_end() -> None:
    result = runner.invoke(app, ["release", "--dt", "0.3", "--duration", "1", "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["duration_s"] == pytest.approx(0.9)  # the end the warning names
    warnings = " ".join(result.stderr.split()).split("warning: ")  # folded to the terminal's width
    assert warnings == [
        "",
        "the log period is 0.3 s, not 0.01 s: the nearest whole number of --dt steps ",
        "the run ends at 0.9 s, not 1 s: the nearest whole number of --dt = 0.3 s steps (give "
        "a duration that is a multiple of it)",
    ]
    assert all(len(line) <= 80 for line in result.stderr.splitlines())
    quiet = runner.invoke(app, ["release", "--dt", "0.002", "--duration", "1", "--json"])
    assert quiet.exit_code == 0, quiet.output
    assert quiet.stderr == ""  # 0.01 s and 1 s are whole numbers of 2 ms steps: nothing to say


def test_a_step_that_moves_the_log_period_or_the_end_is_said_before_the_run() -> None:
    from uvms.config.overrides import timing_notes, with_options
    from uvms.scenario import planar_paper

    base = planar_paper()
    moved = with_options(base, {"dt": 0.003, "duration": 1.0})
    assert moved.log_period == pytest.approx(0.009)  # the whole number of 3 ms periods nearest 0.01 s
    assert moved.control_samples() * moved.control_period == pytest.approx(0.999)
    assert timing_notes(base, moved) == [
        "the log period is 0.009 s, not 0.01 s: the nearest whole number of control periods of 0.003 s",
        "the run ends at 0.999 s, not 1 s: the last whole control period of 0.003 s (give a duration "
        "that is a multiple of it)",
    ]
    assert timing_notes(base, with_options(base, {"dt": 5e-4, "duration": 1.0})) == []


def test_simulate_says_the_moved_log_period_before_it_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("UVMS_MEMORY_BUDGET", "1KiB")  # refused once the log is sized: nothing runs
    result = runner.invoke(app, ["simulate", "--dt", "0.003", "--duration", "1"])
    assert result.exit_code == 1
    text = " ".join(result.stderr.split())
    assert text.startswith("warning: the log period is 0.009 s, not 0.01 s"), text
    assert "warning: the run ends at 0.999 s, not 1 s" in text
    assert text.index("warning: the run ends") < text.index("error: ") < text.index("memory budget")


def _tuned_study(folder: Path) -> Path:
    folder.mkdir()
    write_json_checked(folder / "tune.json", {"labels": {"csmc": {"gains": {"K": 2.0}}}})  # with its record
    return folder


def test_tuned_gains_of_none_of_the_labels_are_refused(tmp_path: Path) -> None:
    study = _tuned_study(tmp_path / "study")
    # before: ran ntsmc at its default gains only, as if --tuned had not been given
    args = ["benchmark", "--labels", "ntsmc", "--tuned", str(study), "--out", str(tmp_path / "b")]
    line = _one_error(runner.invoke(app, args))
    assert line == (
        f"error: --tuned {study}: holds tuned gains of csmc, none of the labels to run (ntsmc); give "
        "--labels among them, or another study"
    )
    assert not (tmp_path / "b").exists()


def test_tuned_gains_of_some_of_the_labels_say_which_run_at_defaults_only(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from uvms.cli.benchmark import build_spec

    study = _tuned_study(tmp_path / "study")
    spec = build_spec(True, "csmc,ntsmc,nftsmc+do", None, None, study)
    assert spec.tuned_labels() == ("csmc",)
    assert " ".join(capsys.readouterr().err.split()) == (
        f"warning: --tuned {study} holds no tuned gains of ntsmc, nftsmc+do: they run at the default "
        "gains only"
    )
    build_spec(True, "csmc", None, None, study)
    assert capsys.readouterr().err == ""


def test_a_huge_benchmark_says_its_runs_and_time_then_meets_the_budget(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv("UVMS_MEMORY_BUDGET", "1MiB")  # refused after the estimate: nothing runs
    monkeypatch.setattr("uvms.cli._common.cores", lambda: 2)
    result = runner.invoke(
        app, ["benchmark", "--seeds", "1000", "--labels", "csmc", "--out", str(tmp_path / "b")]
    )
    assert result.exit_code == 1, result.output
    text = " ".join(result.stderr.split())
    # 5 scenarios x 1 label x 1000 seeds; 200 s at 1 ms: 2e5 steps a run; 2 us a step over 2 cores
    assert text.startswith(
        "5,000 runs, 1e+09 integration steps: about 16.7 minutes of work on 2 cores at ~2 µs a step"
    ), text
    assert "error: a benchmark of 5,000 runs would need" in text
    assert not (tmp_path / "b").exists()


def test_a_huge_study_says_its_runs_and_time_before_the_first_trial(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from uvms.cli.tune import _announce, _reference_status, build_spec

    monkeypatch.setattr("uvms.cli._common.cores", lambda: 2)
    spec = build_spec(
        "csmc,ntsmc,nftsmc+do",
        10**6,
        1000,
        3,
        0,
        50.0,
        "zero-mean",
        None,
        None,
        None,
        [],
        None,
        None,
        "nftsmc+do",
        frozenset(),
    )
    _announce(spec, quiet=False)
    assert _reference_status(spec, quiet=False) is None  # no terminal: one line, nothing to stop
    lines = capsys.readouterr().err.splitlines()
    text = " ".join(" ".join(lines).split())
    # 3 labels x (1e6 trials x 1000 seeds + 2 x 3 test seeds) + 1000 reference runs; 5e4 steps each
    runs = 3 * (10**6 * 1000 + 2 * 3) + 1000
    assert text.startswith(f"{runs:,} runs, {runs * 5e4:.3g} integration steps: about 4.75 years of work")
    assert "tune: measuring the budget, nftsmc+do at its default gains on 1000 training seeds" in text
    _announce(
        build_spec(
            "csmc", 3, 1, 1, 0, 5.0, "zero-mean", None, None, None, [], None, None, "none", frozenset()
        ),
        quiet=False,
    )
    assert capsys.readouterr().err == ""  # a short study: nothing to announce


def test_without_a_terminal_progress_is_a_line_a_minute() -> None:
    import io

    from rich.console import Console

    from uvms.cli._common import WorkProgress

    now = [0.0]
    out = io.StringIO()
    console = Console(file=out, force_terminal=False, width=200)
    with WorkProgress("benchmark", "runs", False, console=console, clock=lambda: now[0]) as bar:
        for t, done in ((0, 0), (30, 100), (61, 200), (90, 300), (125, 400), (130, 1000)):
            now[0] = t
            bar.update(done, 1000)
    assert out.getvalue().splitlines() == [
        "benchmark: 0 of 1,000 runs (0 %), 0 s",
        "benchmark: 200 of 1,000 runs (20 %), 61 s, about 4 min left",  # 800 at 200/61 runs a second
        "benchmark: 400 of 1,000 runs (40 %), 2 min, about 3 min left",  # 125 s; 600 at 3.2 a second
        "benchmark: 1,000 of 1,000 runs (100 %), 2 min",  # the end, whenever it comes
    ]
    quiet = io.StringIO()
    with WorkProgress("x", "runs", True, console=Console(file=quiet, force_terminal=False)) as bar:
        bar.update(0, 10)
        bar.update(10, 10)
    assert quiet.getvalue() == ""


def test_an_animation_path_that_cannot_be_written_is_named_as_given(tmp_path: Path) -> None:
    (tmp_path / "a-file").write_text("")
    run = tmp_path / "no-run"  # refused before the run is read
    target = tmp_path / "a-file" / "sub" / "video.gif"
    line = _one_error(runner.invoke(app, ["animate", str(run), "--out", str(target)]))
    # before: "[Errno 17] File exists: ..." or the library's temporary ".video.x1y2.tmp.gif"
    assert line == f"error: --out {target}: {tmp_path / 'a-file'} is a file, not a directory"
    line = _one_error(runner.invoke(app, ["animate", str(run), "--out", str(tmp_path)]))
    assert line == f"error: --out {tmp_path}: is a directory; give a file's path"


@pytest.mark.slow
def test_report_on_a_sweep_writes_the_page_of_the_sweep(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    assert runner.invoke(app, ["sweep", "--uncertainty", "0.2", *TINY, "--out", "sw"]).exit_code == 0
    result = runner.invoke(app, ["report", "sw"])
    # before: "run `uvms compare --out sw` first", which --out refuses (sw holds the sweep); then advice
    # to compare into another folder first. The one page has a sweep's folder alone as a page of the sweep.
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{Path('sw') / 'report.html'}\n"
    assert 'id="sweep-summary"' in (tmp_path / "sw" / "report.html").read_text(encoding="utf-8")


def test_on_a_terminal_progress_is_a_bar_with_the_count_and_no_log_lines() -> None:
    import io

    from rich.console import Console

    from uvms.cli._common import WorkProgress

    out = io.StringIO()
    console = Console(file=out, force_terminal=True, width=100)
    with WorkProgress("tune", "trials", False, console=console) as bar:
        bar.update(0, 10)
        bar.update(7, 10)
    text = out.getvalue()
    assert "7/10" in text  # the bar's count (MofNCompleteColumn), redrawn in place
    assert "tune: 7 of 10" not in text  # the log form is for standard error without a terminal


def test_a_long_sweep_says_its_runs_and_time_before_it_starts(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from uvms.cli.sweep import _announce, build_spec

    monkeypatch.setattr("uvms.cli.sweep.cores", lambda: 2)
    # The README's Fig. 5: 7 points x 3 labels x 10 seeds of 200 s at 1 ms, 2 us a step on 2 cores
    _announce(
        build_spec({"uncertainty": "0.2:0.8:7"}, [], "csmc,ntsmc,nftsmc+do", 10, 0, 200.0, "zero-mean"), False
    )
    text = " ".join(capsys.readouterr().err.split())
    assert text.startswith("210 runs, 4.2e+07 integration steps: about 42 seconds of work on 2 cores"), text
    _announce(build_spec({"uncertainty": "0.2"}, [], "csmc", 1, 0, 200.0, "zero-mean"), False)
    assert capsys.readouterr().err == ""  # 0.4 s of work: nothing to say


def test_the_default_gains_warning_is_said_once_per_command_and_not_for_a_swept_gain(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # sweep, tune and benchmark build their gains in workers, where NFTSMC's gamma <= p/q warning
    # was silenced; it does not change from run to run, so the command says it once, one line
    from uvms.cli._common import say_default_gain_warnings

    say_default_gain_warnings(("csmc", "nftsmc", "nftsmc+do"), quiet=False)
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("warning: NFTSMC gamma = 1.4")
    say_default_gain_warnings(("csmc", "ntsmc+do"), quiet=False)  # no NFTSMC: nothing to say
    assert capsys.readouterr().err == ""
    say_default_gain_warnings(("nftsmc",), quiet=False, swept=("gamma",))  # the grid's values run
    assert capsys.readouterr().err == ""
    say_default_gain_warnings(("nftsmc",), quiet=True)
    assert capsys.readouterr().err == ""


def test_a_sweep_of_nftsmc_says_the_gamma_warning_once(tmp_path: Path) -> None:
    result = runner.invoke(
        app,
        [
            "sweep",
            "--labels",
            "nftsmc,nftsmc+do",
            "--seeds",
            "2",
            "--duration",
            "0.2",
            "--out",
            str(tmp_path / "s"),
        ],
    )
    assert result.exit_code == 0, result.output
    assert result.stderr.count("NFTSMC gamma = 1.4") == 1
