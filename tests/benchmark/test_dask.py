"""The benchmark on Dask: its sweeps and its tuning's trial batches on one client, the same numbers.

Each run is seeded by its own seed and computed alone by the batch kernel, so where it runs cannot
change it: a tiny benchmark on a ``LocalCluster`` of two worker processes gives the local backend's
rows and table bit for bit, and a study run there the local study's trials, values and gains. The
benchmark connects to no cluster of its own when given a client (one for the whole command). The
options ``--backend``, ``--scheduler`` and ``--workers`` are the sweep's, refused alike in one line
before any work.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pandas as pd
import pytest
from typer.testing import CliRunner

from uvms.benchmark import Benchmark, BenchmarkSpec, run_benchmark
from uvms.cli import app
from uvms.controllers import GainWarning
from uvms.scenario import spatial
from uvms.tune import TuneSpec, run_tune
from uvms.tune.measure import Trial, evaluate

runner = CliRunner()


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    """One ``LocalCluster`` of two single-threaded worker processes, as ``--backend dask --workers 2``."""
    from uvms.sweeps.runner import dask_client

    with dask_client(workers=2, worker_timeout=120.0) as c:
        yield c


def _rows(result: Benchmark) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = result.document["rows"]
    return rows


@pytest.mark.slow
def test_a_benchmark_on_dask_gives_the_local_rows_bit_for_bit(
    client: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    spec = BenchmarkSpec(suite_version="spatial-1", labels=("pid", "nftsmc+do"), seeds=2, duration=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        local = run_benchmark(spec)
        import uvms.sweeps.cluster as cluster

        def no_new_cluster(*_args: Any, **_kwargs: Any) -> Any:
            raise AssertionError("a sweep connected to a cluster of its own")

        monkeypatch.setattr(cluster, "connect", no_new_cluster)  # every sweep runs on the one client
        seen: list[tuple[int, int]] = []
        on_dask = run_benchmark(spec, lambda done, total: seen.append((done, total)), client)
    assert len(_rows(local)) == 2 * len(spec.scenarios) == len(_rows(on_dask))
    assert _rows(on_dask) == _rows(local)  # every metric and band, exactly
    pd.testing.assert_frame_equal(on_dask.table, local.table, check_exact=True)
    assert seen[-1] == (len(local.table), len(local.table))


@pytest.mark.slow
def test_a_tuning_batch_on_dask_gives_the_local_trial_values(client: Any) -> None:
    study = TuneSpec(
        labels=("pid", "nftsmc"),
        trials=3,
        train_seeds=2,
        test_seeds=1,
        seed=5,
        scenario=spatial().replace(duration=1.0),
    )
    trials = [
        Trial(label, study.spaces[label].gains, study.spaces[label].observer_gains) for label in study.labels
    ]
    seeds = study.train_seed_list()
    here = evaluate(study.scenario, trials, seeds)
    there = evaluate(study.scenario, trials, seeds, client)
    assert [m.runs for m in there] == [len(seeds)] * len(trials)
    assert there == here  # every mean, exactly
    assert here[0] != here[1]  # two labels, two outcomes: the order of the chunks was kept

    local = run_tune(study)
    remote = run_tune(study, client=client)
    for result in (local, remote):
        result.pop("wall_s")
    assert remote == local  # every trial's values, the chosen gains and their test measures
    assert all(len(r["trials"]) == study.trials for r in local["labels"].values())


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["--backend", "spark"], 2, "unknown backend 'spark'; known: local, dask"),
        (["--backend", "dask", "--scheduler", "nonsense"], 2, "PROTOCOL://HOST:PORT"),
        (["--scheduler", "tcp://127.0.0.1:9"], 1, "error: --scheduler and --workers go with --backend dask"),
        (["--workers", "2"], 1, "error: --scheduler and --workers go with --backend dask"),
        (["--backend", "dask", "--workers", "0"], 1, "error: workers = 0: must be an integer >= 1"),
    ],
)
@pytest.mark.parametrize("command", [["sweep", "--seeds", "1", "--duration", "1"], ["benchmark", "--quick"]])
def test_the_backend_options_are_refused_alike_before_any_work(
    command: list[str], args: list[str], code: int, message: str, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    result = runner.invoke(app, [*command, *args, "--out", str(out)])
    assert result.exit_code == code, result.output
    assert message in " ".join(result.output.split()), result.output
    assert "Traceback" not in result.output
    if code == 1:  # a UserError: its one line, and nothing said or written before it
        assert len(result.output.strip().splitlines()) == 1, result.output
    assert not out.exists()


def test_the_clusters_notices_are_warning_lines_not_raw_warnings(capsys: pytest.CaptureFixture[str]) -> None:
    from uvms.cli.benchmark import _notices_said
    from uvms.sweeps.runner import SweepNotice

    with warnings.catch_warnings():
        warnings.simplefilter("default", SweepNotice)  # as a command's (the tests make warnings errors)
        with _notices_said(quiet=False):
            warnings.warn("the Dask worker tcp://a:1 has not answered for 60 s", SweepNotice, stacklevel=1)
        assert capsys.readouterr().err == "warning: the Dask worker tcp://a:1 has not answered for 60 s\n"
        with _notices_said(quiet=True):
            warnings.warn("said nothing", SweepNotice, stacklevel=1)
        assert capsys.readouterr().err == ""


def test_a_runs_gain_warning_is_one_warning_line_however_many_runs_give_it(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from uvms.cli.benchmark import _notices_said
    from uvms.controllers import GainWarning

    below = "csmc+eso: gains.csmc.K on task row y is 0.69 m/s², below the 1.03 m/s² ..."
    with warnings.catch_warnings():
        warnings.simplefilter("always", GainWarning)  # every run's packing warns again
        with _notices_said(quiet=False):
            for _ in range(3):
                warnings.warn(below, GainWarning, stacklevel=1)
            warnings.warn("pid: another", GainWarning, stacklevel=1)
        said = capsys.readouterr().err
        assert " ".join(said.split()) == f"warning: {below} warning: pid: another"  # the console wraps
        assert said.count("warning:") == 2


def test_an_unreachable_scheduler_is_one_line_and_nothing_is_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr("uvms.sweeps.runner.SCHEDULER_TIMEOUT", 0.25)  # the default is 10 s
    out = tmp_path / "b"
    args = ["benchmark", "--suite", "2", "--quick", "--labels", "pid", "--backend", "dask"]
    result = runner.invoke(app, [*args, "--scheduler", "tcp://127.0.0.1:9", "--out", str(out), "-q"])
    assert result.exit_code == 1, result.output
    assert result.output.startswith("error: cannot reach the Dask scheduler at tcp://127.0.0.1:9"), (
        result.output
    )
    assert len(result.output.strip().splitlines()) == 1, result.output
    assert not out.exists()
