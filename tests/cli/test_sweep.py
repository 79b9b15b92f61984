"""``uvms sweep`` and ``uvms plot`` through typer's runner."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from uvms.cli import app

runner = CliRunner()


def _text(result) -> str:  # type: ignore[no-untyped-def]
    return " ".join(result.output.replace("│", " ").split())


def test_sweep_writes_the_store_and_a_summary(tmp_path: Path) -> None:
    out = tmp_path / "s"
    result = runner.invoke(
        app, ["sweep", "--uncertainty", "0.2:0.8:2", "--seeds", "2", "--duration", "2", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    assert "median RMS" in result.stdout
    table = pd.read_parquet(out / "runs.parquet")
    assert len(table) == 2 * 3 * 2
    assert sorted(table["uncertainty"].unique()) == [0.2, 0.8]


def test_sweep_json(tmp_path: Path) -> None:
    result = runner.invoke(
        app,
        [
            "sweep",
            "--K",
            "1,2",
            "--seeds",
            "1",
            "--duration",
            "1",
            "--labels",
            "csmc,nftsmc+do",
            "--json",
            "-q",
        ],
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["runs"] == 4
    assert {row["label"] for row in data["summary"]} == {"csmc", "nftsmc+do"}


def test_resume_finishes_an_interrupted_sweep(tmp_path: Path) -> None:
    out = tmp_path / "s"
    args = ["sweep", "--uncertainty", "0.2,0.5", "--seeds", "2", "--duration", "1", "--out", str(out), "-q"]
    assert runner.invoke(app, args).exit_code == 0
    (out / "runs.parquet").unlink()
    for chunk in sorted((out / "chunks").glob("runs-*.parquet"))[:1]:
        chunk.unlink()  # as if the first chunk had been in flight when the sweep stopped
    result = runner.invoke(app, [*args, "--resume", "--json"])
    assert result.exit_code == 0, result.output
    assert len(pd.read_parquet(out / "runs.parquet")) == 12


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["sweep", "--uncertainty", "0.8:0.2:0"], 1, "--uncertainty = '0.8:0.2:0': give A:B:N"),
        (["sweep", "--uncertainty", "low:high:3"], 1, "give A:B:N"),
        (
            ["sweep", "--grid", "uncertanty=0.2:0.8:3"],
            1,
            "unknown sweep field 'uncertanty'; valid fields: uncertainty",
        ),
        (["sweep", "--grid", "nonsense"], 1, "give FIELD=A:B:N"),
        (["sweep", "--backend", "spark"], 2, "unknown backend 'spark'"),
        (["sweep", "--labels", "lqr"], 1, "unknown controller 'lqr'"),
        (["sweep", "--workers", "2"], 1, "--workers go with --backend dask"),
        (["sweep", "--seeds", "0"], 1, "seeds = 0"),
    ],
)
def test_sweep_bad_options(args: list[str], code: int, message: str) -> None:
    result = runner.invoke(app, args)
    assert result.exit_code == code, result.output
    assert message in _text(result)
    assert "Traceback" not in result.output


def test_sweep_refuses_a_directory_with_something_else(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("mine")
    result = runner.invoke(app, ["sweep", "--seeds", "1", "--duration", "1", "--out", str(tmp_path)])
    assert result.exit_code == 1
    assert "is not empty" in _text(result)
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_resume_of_a_different_sweep_says_what_differs(tmp_path: Path) -> None:
    out = tmp_path / "s"
    base = ["sweep", "--seeds", "1", "--duration", "1", "--out", str(out), "-q"]
    assert runner.invoke(app, [*base, "--uncertainty", "0.2"]).exit_code == 0
    result = runner.invoke(app, [*base, "--uncertainty", "0.3", "--resume"])
    assert result.exit_code == 1
    assert "different sweep" in _text(result)
    assert "0.3" in _text(result)


def test_unreachable_scheduler(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("uvms.sweeps.runner.SCHEDULER_TIMEOUT", 0.25)  # the default is 10 s
    out = tmp_path / "s"
    result = runner.invoke(
        app,
        ["sweep", "--backend", "dask", "--scheduler", "tcp://127.0.0.1:9", "--seeds", "1", "--out", str(out)],
    )
    assert result.exit_code == 1
    assert "cannot reach the Dask scheduler" in _text(result)
    assert not out.exists()


def test_plot_draws_the_sweep_figures(tmp_path: Path) -> None:
    out = tmp_path / "s"
    args = ["sweep", "--uncertainty", "0.2,0.8", "--seeds", "2", "--duration", "2", "--out", str(out), "-q"]
    assert runner.invoke(app, args).exit_code == 0
    result = runner.invoke(app, ["plot", str(out)])
    assert result.exit_code == 0, result.output
    for name in ("fig5.png", "fig5.svg", "rms_uncertainty.png", "rms_uncertainty.svg"):
        assert (out / name).stat().st_size > 1000
        assert name in result.stdout


def test_plot_of_an_empty_directory_says_what_to_run_first(tmp_path: Path) -> None:
    result = runner.invoke(app, ["plot", str(tmp_path)])
    assert result.exit_code == 1
    assert "uvms sweep" in _text(result)
    assert "Traceback" not in result.output


def _scenario_files(tmp_path: Path) -> tuple[Path, Path]:
    default = tmp_path / "default.toml"
    assert runner.invoke(app, ["scenario", "new", str(default), "--planar"]).exit_code == 0
    changed = tmp_path / "current.toml"
    text = default.read_text(encoding="utf-8").replace("current = [0.1, 0.2]", "current = [0.5, -0.3]")
    changed.write_text(text.replace("duration = 200.0", "duration = 1.0"), encoding="utf-8")
    return default, changed


def test_sweep_with_a_scenario_file(tmp_path: Path) -> None:
    default, changed = _scenario_files(tmp_path)
    base = ["sweep", "--K", "1,2", "--seeds", "1", "--labels", "csmc,nftsmc+do", "--json", "-q"]
    plain = json.loads(runner.invoke(app, [*base, "--duration", "1"]).stdout)["summary"]
    result = runner.invoke(app, [*base, "--duration", "1", "--scenario", str(default)])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["summary"] == plain  # the template is the built-in scenario
    result = runner.invoke(app, [*base, "--scenario", str(changed)])  # the file's 1 s duration
    assert result.exit_code == 0, result.output
    other = json.loads(result.stdout)["summary"]
    assert [row["rms_x_median"] for row in other] != [row["rms_x_median"] for row in plain]


def test_resume_with_another_scenario_file_is_refused(tmp_path: Path) -> None:
    default, changed = _scenario_files(tmp_path)
    out = tmp_path / "s"
    base = ["sweep", "--seeds", "1", "--duration", "1", "--labels", "csmc", "--out", str(out), "-q"]
    assert runner.invoke(app, [*base, "--scenario", str(default)]).exit_code == 0
    result = runner.invoke(app, [*base, "--scenario", str(changed), "--resume"])
    assert result.exit_code == 1
    assert "different sweep" in _text(result)
    assert "config scenario.current: requested [0.5, -0.3], the stored sweep has [0.1, 0.2]" in _text(result)
    assert "Traceback" not in result.output


# --- faults of the environment: one line that names them, exit code 1, never a traceback --------

SMALL_ARGS = ["sweep", "--uncertainty", "0.2,0.5", "--seeds", "2", "--duration", "1", "-q"]


def _one_error_line(result) -> str:  # type: ignore[no-untyped-def]
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: ")
    return str(lines[0])


def _finished(tmp_path: Path) -> Path:
    out = tmp_path / "s"
    assert runner.invoke(app, [*SMALL_ARGS, "--out", str(out)]).exit_code == 0
    return out


def test_a_full_disk_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import errno

    from uvms.sweeps import store

    def full(*_args: object, **_kw: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(store.pq, "write_table", full)
    out = tmp_path / "s"
    line = _one_error_line(runner.invoke(app, [*SMALL_ARGS, "--out", str(out)]))
    assert f"{out}/chunks/runs-0000000-0000012.parquet: No space left on device" in line
    assert not list(out.rglob("*.tmp*"))
    assert not (out / ".uvms.lock").exists()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "sweep.json is empty"),
        ("not json", "sweep.json is not JSON"),
        ('{"spec": {}}', "sweep.json has no 'versions'"),
        ('{"format": 7, "spec": {}, "versions": {}}', "store of format 7, from a newer uvms"),
    ],
)
def test_a_bad_sweep_json_is_one_line(tmp_path: Path, text: str, message: str) -> None:
    out = _finished(tmp_path)
    (out / "sweep.json").write_text(text)
    line = _one_error_line(runner.invoke(app, [*SMALL_ARGS, "--out", str(out), "--resume"]))
    assert message in line
    assert str(out / "sweep.json") in line


def test_a_locked_directory_is_one_line_naming_the_holder(tmp_path: Path) -> None:
    import os

    from uvms.lock import acquire

    out = tmp_path / "s"
    with acquire(out, "uvms sweep --seeds 9"):
        line = _one_error_line(runner.invoke(app, [*SMALL_ARGS, "--out", str(out)]))
    assert f"{out} is in use by `uvms sweep --seeds 9` PID {os.getpid()}" in line


def test_a_damaged_chunk_is_a_warning_and_is_recomputed(tmp_path: Path) -> None:
    out = _finished(tmp_path)
    reference = pd.read_parquet(out / "runs.parquet")
    (out / "runs.parquet").unlink()
    path = next((out / "chunks").glob("runs-*.parquet"))
    path.write_bytes(path.read_bytes()[:100])
    result = runner.invoke(app, [*SMALL_ARGS, "--out", str(out), "--resume"])
    assert result.exit_code == 0, result.output
    assert f"warning: {path} rejected: it is not a readable Parquet file" in _text(result)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "runs.parquet"), reference, check_exact=True)
    assert (out / "chunks" / "rejected" / f"{path.name}.reason.json").exists()


def test_a_resume_under_other_versions_needs_allow_version_change(tmp_path: Path) -> None:
    out = _finished(tmp_path)
    meta = json.loads((out / "sweep.json").read_text())
    meta["versions"]["uvms"] = "0.0.1"
    (out / "sweep.json").write_text(json.dumps(meta))
    line = _one_error_line(runner.invoke(app, [*SMALL_ARGS, "--out", str(out), "--resume"]))
    assert "uvms 0.0.1 then" in line
    assert "--allow-version-change" in line
    result = runner.invoke(app, [*SMALL_ARGS, "--out", str(out), "--resume", "--allow-version-change"])
    assert result.exit_code == 0, result.output


def test_a_scheduler_without_workers_is_one_line(tmp_path: Path) -> None:
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=0,
        processes=False,
        protocol="tcp",
        host="127.0.0.1",
        dashboard_address=":0",  # the scheduler's HTTP server on a free port: 8787 may be taken
        scheduler_kwargs={"dashboard": False},
    ) as cluster:
        args = [*SMALL_ARGS, "--backend", "dask", "--scheduler", cluster.scheduler_address]
        line = _one_error_line(runner.invoke(app, [*args, "--worker-timeout", "0.5"]))
    assert "no Dask worker joined the scheduler" in line
    assert "within 0.5 s" in line


def _worker_processes(pid: int) -> list[object]:
    """The worker processes (multiprocessing's spawned children) of the process ``pid``."""
    import psutil

    try:
        children = psutil.Process(pid).children()
        return [c for c in children if "spawn_main" in " ".join(c.cmdline())]
    except psutil.Error:  # gone (it ended), or a child that ended while we looked
        return []


@pytest.mark.slow
@pytest.mark.parametrize("when", ["the workers spawn", "the workers import", "a chunk is done"])
def test_ctrl_c_on_a_local_dask_cluster_is_one_line_whenever_it_comes(tmp_path: Path, when: str) -> None:
    # SIGINT to the whole process group, as a terminal sends it: the workers get it too. A worker
    # interrupted while it started printed its own traceback; they now leave it to the sweep.
    out = tmp_path / "s"
    args = ["--uncertainty", "0.2", "--seeds", "12", "--duration", "5", "-q", "--out", str(out)]
    # SIGINT as a terminal has it, even where the tests run with it ignored (a background job).
    start = (
        "import signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
        "from uvms.cli import app; app()"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", start, "sweep", *args, "--backend", "dask"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 300  # a loaded machine: the workers start in 3 to 20 s
        chunks = out / "chunks"  # 36 runs: one chunk of 32, one of 4 that is done first
        while (
            not _worker_processes(child.pid) if when != "a chunk is done" else not list(chunks.glob("runs-*"))
        ):
            assert child.poll() is None, child.communicate()
            assert time.monotonic() < deadline, f"waited 300 s for {when}"
            time.sleep(0.01)
        if when == "the workers import":
            time.sleep(1.0)
        kept = sorted(p.name for p in chunks.glob("runs-*.parquet")) if chunks.is_dir() else []
        sent = time.monotonic()
        os.killpg(child.pid, signal.SIGINT)
        _, stderr = child.communicate(timeout=60)
        latency = time.monotonic() - sent
    finally:
        if child.poll() is None:  # never leave a sweep behind
            os.killpg(child.pid, signal.SIGKILL)
            child.communicate()
    assert child.returncode == 130, stderr
    assert len(stderr.splitlines()) == 1, stderr  # not a traceback, not a log line: one line
    assert stderr.startswith("error: interrupted"), stderr
    assert latency < 2.0, latency  # the issue asks for 2 s at most
    assert not (out / ".uvms.lock").exists()
    assert set(kept) <= {p.name for p in chunks.glob("runs-*.parquet")}  # finished work is kept
    if kept:
        assert "finished runs are kept" in stderr, stderr


# --- the spatial scenario -----------------------------------------------------------------------

SPATIAL = [
    "sweep",
    "--scenario",
    "spatial",
    "--grid",
    "current_direction=0,90",
    "--seeds",
    "1",
    "--duration",
    "1",
]


def test_a_spatial_sweeps_json_rows_carry_its_measures(tmp_path: Path) -> None:
    out = tmp_path / "s"
    result = runner.invoke(app, [*SPATIAL, "--labels", "nftsmc+do", "--json", "-q", "--out", str(out)])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)["summary"]
    table = pd.read_parquet(out / "runs.parquet")
    assert [r["current_direction"] for r in rows] == [0.0, 90.0]
    for row, (_, run) in zip(rows, table.iterrows(), strict=True):  # one seed: the median is the run
        for name in ("rms", "thrust_energy", "max_roll_pitch_deg"):
            assert row[name] == run[name], name
        assert (row["completed"], row["diverged"], row["saturated"]) == (1, 0, int(run["saturated"]))
    plotted = runner.invoke(app, ["plot", str(out)])
    assert plotted.exit_code == 0, plotted.output
    names = {Path(line).name for line in plotted.stdout.split()}
    assert {
        "error_current_direction.png",
        "spatial_current_direction.png",
        "polar_current_direction.png",
    } <= names


@pytest.mark.parametrize("model", ["alpha5-fixed", "paper-planar"])
def test_a_sweep_without_thrusters_prints_and_gives_the_measures_its_runs_have(
    model: str, tmp_path: Path
) -> None:
    """One summary for every machine: the measures its runs have, in the JSON and the table alike.

    Without thrusters and off a free base, the table's effort is the generalized forces' energy
    (not the thrust's), with no attitude and no saturated count; the JSON holds every measure of
    the runs table that the summary knows (IAE and effort beside the error norm), none it lacks.
    """
    from uvms.cli.sweep import _band
    from uvms.sweeps.summary import SUMMARY_METRICS

    out = tmp_path / "s"
    args = ["sweep", "--model", model, "--uncertainty", "0.1,0.3", "--labels", "csmc", "--seeds", "1"]
    args += ["--duration", "1", "-q", "--out", str(out)]
    given = runner.invoke(app, [*args, "--json"])
    assert given.exit_code == 0, given.output
    rows = json.loads(given.stdout)["summary"]
    table = pd.read_parquet(out / "runs.parquet")
    assert "thrust_energy" not in table.columns
    assert "saturated" not in table.columns
    for row, (_, run) in zip(rows, table.iterrows(), strict=True):  # one seed: the median is the run
        held = {name for name in SUMMARY_METRICS if f"{name}_median" in row}
        assert held == {name for name in SUMMARY_METRICS if name in table.columns}
        assert {"rms", "e_max", "iae_x", "iae_y", "control_energy", "peak_tau", "hf_share"} <= held
        assert row["control_energy_median"] == run["control_energy"]
    shown = runner.invoke(app, [*args, "--resume"])  # the finished store: its summary as a table
    assert shown.exit_code == 0, shown.output
    assert "Traceback" not in shown.output
    header, body = shown.stdout.split("─", 1)
    for name in ("∫‖τ‖²", "RMS ‖e‖", "diverged"):
        assert name in header, name
    for name in ("∫ΣT²", "saturated", "roll"):
        assert name not in header, name
    for row in rows:
        assert _band(row, "control_energy") in body


def test_a_spatial_sweep_without_labels_runs_the_spatial_comparisons(tmp_path: Path) -> None:
    from uvms.cli.sweep import build_spec
    from uvms.comparison import SPATIAL_LABELS
    from uvms.sweeps import SweepSpec

    spec: SweepSpec = build_spec(
        {}, ["current_direction=0"], "csmc", 1, 0, 200.0, "zero-mean", Path("spatial"), (), None
    )
    assert spec.scenario == "spatial"
    assert spec.labels == SPATIAL_LABELS == ("csmc", "ntsmc", "nftsmc", "nftsmc+do", "ctc", "stsmc", "pid")
    assert spec.duration == 60.0  # the spatial scenario's, not the planar 200 s


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            ["--grid", "noise_std=0.1"],
            "sweep field noise_std = [0.1]: applies only to a sensor noise of one std per measured "
            "coordinate of a planar base (x, y, ψ: the paper's",
        ),
        (
            ["--Gamma", "1,2", "--labels", "csmc"],
            "the observer gain Γ is swept, but no label has an observer",
        ),
        (["--noise", "paper"], "--noise = 'paper': a free base takes zero-mean"),
        (["--grid", "path_period=-1"], "period"),
    ],
)
def test_a_bad_spatial_sweep_is_refused_before_any_work(
    tmp_path: Path, extra: list[str], message: str
) -> None:
    out = tmp_path / "s"
    result = runner.invoke(app, [*SPATIAL, *extra, "--out", str(out)])
    assert result.exit_code == 1, result.output
    assert message in _text(result)
    assert "Traceback" not in result.output
    assert not out.exists()


def test_a_spatial_store_is_not_resumed_as_a_planar_one(tmp_path: Path) -> None:
    out = tmp_path / "s"
    assert runner.invoke(app, [*SPATIAL, "--labels", "csmc", "-q", "--out", str(out)]).exit_code == 0
    planar = runner.invoke(app, ["sweep", "--seeds", "1", "--duration", "1", "--out", str(out), "--resume"])
    assert planar.exit_code == 1
    assert "requested a sweep of the paper scenario, the stored sweep is of the spatial scenario" in _text(
        planar
    )


def test_a_planar_store_resumed_as_a_spatial_one_is_named_in_one_short_line(tmp_path: Path) -> None:
    out = tmp_path / "s"
    planar = ["sweep", "--uncertainty", "0.2", "--labels", "csmc", "--seeds", "1", "--duration", "1", "-q"]
    assert runner.invoke(app, [*planar, "--out", str(out)]).exit_code == 0
    spatial = runner.invoke(app, [*SPATIAL, "--labels", "csmc", "-q", "--out", str(out), "--resume"])
    assert spatial.exit_code == 1
    lines = [line for line in spatial.output.splitlines() if line.strip()]
    text = " ".join(_text(spatial).split())
    assert "the stored sweep is of the paper scenario" in text
    assert len(text) < 300, text  # once the whole base scenario's repr, 1.7 KB: the kind alone is said
    assert len(lines) <= 3
    assert "Traceback" not in spatial.output


@pytest.mark.slow
def test_ctrl_c_on_a_spatial_sweep_keeps_the_finished_runs(tmp_path: Path) -> None:
    out = tmp_path / "s"
    args = [
        "--scenario",
        "spatial",
        "--grid",
        "current_direction=0:315:8",
        "--seeds",
        "4",
        "--duration",
        "60",
    ]  # 32 runs of 60 s: long enough on every core of the batch to be stopped mid-way
    start = (
        "import signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
        "from uvms.cli import app; app()"
    )
    # The batch kernel compiled into the cache first, so that the Ctrl-C below meets running runs,
    # not a cold compile that holds the interpreter for a minute
    warm = subprocess.run(
        [sys.executable, "-c", start, "sweep", *args[:-1], "0.1", "-q", "--out", str(tmp_path / "warm")],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert warm.returncode == 0, warm.stderr
    child = subprocess.Popen(
        [sys.executable, "-c", start, "sweep", *args, "-q", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 300
        while not (out / "sweep.json").exists():  # the store began: the runs are under way
            assert child.poll() is None, child.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.01)
        time.sleep(3.0)
        os.killpg(child.pid, signal.SIGINT)
        _, stderr = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            os.killpg(child.pid, signal.SIGKILL)
            child.communicate()
    assert child.returncode == 130, stderr
    assert len(stderr.splitlines()) == 1, stderr
    assert stderr.startswith("error: interrupted"), stderr
    assert not (out / ".uvms.lock").exists()
    kept = sum(len(pd.read_parquet(p)) for p in (out / "chunks").glob("runs-*.parquet"))
    assert kept < 40
    if kept:
        assert f"the {kept} finished runs are kept" in stderr, stderr
