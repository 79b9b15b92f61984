"""uvms.io: what a run folder holds reads back as the typed records the report and animation use."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from uvms.atomic import atomic_write, json_safe, write_checked, write_json_checked
from uvms.comparison import compare
from uvms.controllers import GainWarning
from uvms.io import (
    comparison_group,
    load_comparison,
    load_comparison_rows,
    load_info,
    load_log,
    read_run,
    run_folder,
    save_comparison,
    save_run,
    save_spatial_comparison,
)
from uvms.paper import TABLE1
from uvms.scenario import planar_paper
from uvms.simulation import Result
from uvms.simulation.closed_loop import simulate


@pytest.fixture(scope="module")
def result() -> Result:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return simulate(planar_paper(duration=1.0), "nftsmc+do", seed=3)


def test_a_saved_run_reads_back_as_its_record(result: Result, tmp_path: Path) -> None:
    folder = save_run(result, tmp_path / "run")
    record = read_run(folder)
    info = json.loads((folder / "run.json").read_text())
    assert record.directory == folder
    assert (record.label, record.controller, record.observer, record.seed) == ("nftsmc+do", "nftsmc", "do", 3)
    assert record.completed is True
    assert record.t_end == pytest.approx(result.t_end)
    assert info["kind"] == "spatial"  # the one run folder, a paper run's too
    assert info["model"] == "paper-planar"
    assert record.gains == info["gains"]  # a paper run's by name, as asked
    assert record.observer_gains == info["observer_gains"]
    assert info["observer_gamma"] == list(result.run.gamma)  # and Γ per task axis, as every run's
    assert record.scenario == json.loads(json.dumps(json_safe(result.scenario.to_dict())))  # as asked
    assert record.params == result.scenario.params
    assert record.metrics == json_safe(result.metrics.to_dict())  # NaN is null in JSON
    assert record.metrics["chattering_axes"] == list(result.metrics.chattering_axes)
    assert record.versions == info["versions"]
    assert load_info(folder) == info


def test_the_log_is_the_result_log_and_describes_itself(result: Result, tmp_path: Path) -> None:
    folder = save_run(result, tmp_path / "run")
    log = load_log(folder)
    assert list(log.columns) == list(result.log_frame().columns)
    assert len(log.columns) == 40  # t, q, ν, τ_cmd, τ by coordinate (5), μ, μ_d (3), task axes (2), ...
    np.testing.assert_array_equal(log.to_numpy(), result.log_frame().to_numpy())
    np.testing.assert_array_equal(log["q_link2"], result.q[:, 4])  # joints by their body's name
    stored = json.loads(pq.read_schema(folder / "run.parquet").metadata[b"uvms"])
    assert stored == json.loads((folder / "run.json").read_text())


def test_a_comparison_reads_its_rows_and_the_runs_in_their_folders(result: Result, tmp_path: Path) -> None:
    save_run(result, tmp_path / run_folder(result.label))
    rows = [{"label": "nftsmc+do", "rms_x": 1.0}, {"label": "csmc", "rms_x": 2.0}]
    group = comparison_group(tmp_path, ["nftsmc+do", "csmc"])  # of the runs beside it
    write_json_checked(tmp_path / "table1.json", {"rows": rows, "paper": {"csmc": {"rms_x": 0.03}}}, group)
    comparison = load_comparison(tmp_path)
    assert comparison.rows == rows
    assert comparison.paper == {"csmc": {"rms_x": 0.03}}
    assert set(comparison.runs) == {"nftsmc+do"}  # csmc's folder is absent
    assert comparison.runs["nftsmc+do"].directory == tmp_path / "nftsmc_do"
    assert not comparison.single


def test_a_saved_comparison_reads_back(tmp_path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        comparison = compare(planar_paper(duration=1.0), ["csmc", "nftsmc+do"], seed=2)
    save_comparison(comparison, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "csmc",
        "nftsmc_do",
        "table1.json",
        "table1.json.sha256",
    ]
    record = load_comparison(tmp_path)
    assert record.rows == json.loads(json.dumps(json_safe(comparison.rows())))  # NaN as null
    assert record.paper == TABLE1
    assert set(record.runs) == {"csmc", "nftsmc+do"}
    assert record.runs["nftsmc+do"].seed == 2
    assert not record.single


def test_one_run_folder_is_a_comparison_of_one(result: Result, tmp_path: Path) -> None:
    save_run(result, tmp_path)
    comparison = load_comparison(tmp_path)
    assert comparison.single
    (row,) = comparison.rows
    assert row["label"] == "nftsmc+do"
    assert row["rms_x"] == result.measures()["rms_x"]
    assert row["paper_rms_x"] == 6.9189e-4  # Londhe et al., Table 1


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{not json", r"cannot read the run's description"),
        ('{"label": "x"}', r"not a run's description"),
        ("[1, 2]", r"not a run's description"),
    ],
)
def test_a_bad_run_json_is_refused_with_what_to_run(tmp_path: Path, content: str, message: str) -> None:
    write_checked(tmp_path / "run.json", lambda tmp: tmp.write_text(content))
    with pytest.raises(ValueError, match=message + r".*run `uvms simulate --out DIR` again"):
        read_run(tmp_path)


def test_run_folder_names_a_label_without_plus() -> None:
    assert run_folder("nftsmc+do") == "nftsmc_do"
    assert run_folder("csmc") == "csmc"


def test_json_safe_and_atomic_write(tmp_path: Path) -> None:
    assert json_safe({"a": (1.0, math.nan), "b": [math.inf, {"c": -math.inf}]}) == {
        "a": [1.0, None],
        "b": [None, {"c": None}],
    }
    target = tmp_path / "x.txt"
    target.write_text("before")

    def fail(tmp: Path) -> None:
        tmp.write_text("half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        atomic_write(target, fail)
    assert target.read_text() == "before"
    assert [p.name for p in tmp_path.iterdir()] == ["x.txt"]  # no temporary file left


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, r"cannot read the spatial comparison"),
        ("{not json", r"cannot read the spatial comparison"),
        ('{"rows": [{"rms": 1.0}], "scenario": {}}', r"not a spatial comparison"),
        ('{"rows": {}, "scenario": {}}', r"not a spatial comparison"),
        ('{"rows": [], "scenario": [1]}', r"not a spatial comparison"),
    ],
)
def test_a_bad_spatial_json_is_refused_with_what_to_run(
    tmp_path: Path, content: str | None, message: str
) -> None:
    """``spatial.json`` missing, not JSON, or not rows with labels: one error naming it and the command."""
    if content is not None:
        write_checked(tmp_path / "spatial.json", lambda tmp: tmp.write_text(content))
    with pytest.raises(
        ValueError, match=r"spatial\.json: " + message + r".*uvms compare --scenario spatial --out"
    ):
        load_comparison_rows(tmp_path)


def test_a_spatial_json_reads_back_its_rows_and_scenario(tmp_path: Path) -> None:
    """What ``save_spatial_comparison`` writes, ``load_comparison_rows`` reads; a null scenario is {}."""
    import warnings

    from uvms.comparison import compare_spatial
    from uvms.controllers import GainWarning
    from uvms.scenario import spatial

    sc = spatial(duration=0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        comparison = compare_spatial(sc, ["csmc"])
    save_spatial_comparison(comparison, tmp_path)
    rows, scenario = load_comparison_rows(tmp_path)
    assert rows == json.loads(json.dumps(json_safe(comparison.rows())))
    assert scenario == json.loads(json.dumps(sc.to_dict()))
    write_checked(
        tmp_path / "spatial.json",
        lambda tmp: tmp.write_text('{"rows": [{"label": "csmc"}], "scenario": null}'),
        comparison_group(tmp_path, ["csmc"]),
    )
    assert load_comparison_rows(tmp_path) == ([{"label": "csmc"}], {})
