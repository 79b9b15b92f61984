"""Every stored file damaged in every way: never used, refused in one line, rebuilt where it can be.

For each kind of result (a sweep of either machine, a run folder of either machine, a benchmark, a
tuning study) every file it stores and reads again is flipped, truncated, deleted, duplicated, and
swapped with the same file of another result (its checksum record with it). The reader must refuse
it with one line naming the file (:class:`uvms.atomic.StoredFileError`, or the store's own error);
where the data can be rebuilt from verified parts (a sweep's summary from its chunks, a study's
outcome from its journal), ``resume`` must give files identical to the untouched ones.

The lean part (planar sweep and planar run) runs in every test run; the rest with ``make faults``.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

import uvms
from tests.faults.framework import (
    CORRUPTIONS,
    LOST,
    RECOVERED_IDENTICAL,
    REFUSED,
    TRACEBACK,
    digest,
    one_line,
    record,
    swap_in,
)
from uvms.io import load_log, load_sweep, read_general_run, read_run, save_run, save_spatial_run
from uvms.sweeps import SweepError, SweepSpec
from uvms.sweeps.runner import run_sweep

PLANAR = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, labels=("csmc",), seeds=2, duration=1.0)
SPATIAL = SweepSpec(
    grid={"current_direction": (0.0, 90.0)},
    labels=("csmc",),
    seeds=1,
    duration=1.0,
    trace_period=0.5,
    scenario="spatial",
)
SUMMARY = ("runs.parquet", "traces.parquet")


@dataclass(frozen=True)
class Kind:
    """One kind of result: how to make it, read it and (maybe) rebuild it."""

    command: str
    machine: str
    files: tuple[str, ...]
    make: Callable[[Path, int], None]
    """Write the result into a folder; the int varies it (a seed), for the swapped part."""
    read: Callable[[Path], Any]
    rebuild: Callable[[Path], None] | None
    """What ``--resume`` does; None where nothing can be rebuilt (a rerun with --force writes it)."""
    compared: tuple[str, ...]
    """The files that "identical" compares after a rebuild."""
    lean: bool = False


def _sweep(spec: SweepSpec) -> Callable[[Path, int], None]:
    def make(out: Path, seed: int) -> None:
        run_sweep(dataclasses.replace(spec, base_seed=seed), out, chunk_size=2)

    return make


def _resume(spec: SweepSpec) -> Callable[[Path], None]:
    def rebuild(out: Path) -> None:
        run_sweep(spec, out, chunk_size=2, resume=True, notice=lambda _m: None)

    return rebuild


def _run(spatial: bool) -> Callable[[Path, int], None]:
    def make(out: Path, seed: int) -> None:
        if spatial:
            from uvms.scenario import spatial as spatial_scenario
            from uvms.simulation.general import simulate_general

            out.mkdir(parents=True)
            save_spatial_run(simulate_general(spatial_scenario(duration=0.5), "csmc", seed=seed), out)
        else:
            from uvms.scenario import paper
            from uvms.simulation.closed_loop import simulate

            out.mkdir(parents=True)
            save_run(simulate(paper(duration=0.5), "csmc", seed=seed), out)

    return make


def _compare(spatial: bool) -> Callable[[Path, int], None]:
    """A comparison folder of one label (its table, ``table1.json`` or ``spatial.json``, and its run)."""

    def make(out: Path, seed: int) -> None:
        if spatial:
            from uvms.comparison import compare_spatial
            from uvms.io import save_spatial_comparison
            from uvms.scenario import spatial as spatial_scenario

            out.mkdir(parents=True)
            save_spatial_comparison(compare_spatial(spatial_scenario(duration=0.5), ["csmc"], seed=seed), out)
        else:
            from uvms.comparison import compare
            from uvms.io import save_comparison
            from uvms.scenario import paper

            out.mkdir(parents=True)
            save_comparison(compare(paper(duration=0.5), ["csmc"], seed=seed), out)

    return make


def _read_comparison(folder: Path) -> Any:
    from uvms.io import load_comparison

    return load_comparison(folder)


def _read_spatial_comparison(folder: Path) -> Any:
    from uvms.io import load_comparison_rows

    return load_comparison_rows(folder)


def _read_planar_run(folder: Path) -> Any:
    return read_run(folder), load_log(folder)


TINY_TUNE: dict[str, Any] = {
    "labels": ["csmc"],
    "trials": 3,
    "train_seeds": 1,
    "test_seeds": 1,
    "duration": 0.2,
}


def _tune_scenario(spatial: bool) -> dict[str, Any]:
    """The study's base: the paper's scenario (the default) or the spatial one, with no budget.

    Three trials of 0.2 s on the spatial machine meet no budget drawn from the default gains (a
    ``BudgetUnmet``, rightly); the store is what these cases damage.
    """
    from uvms.scenario import spatial as spatial_scenario

    return {"scenario": spatial_scenario(), "budget_from": None} if spatial else {}


def _tune(spatial: bool) -> Callable[[Path, int], None]:
    def make(out: Path, seed: int) -> None:
        uvms.tune(**TINY_TUNE, **_tune_scenario(spatial), seed=seed, out=out)

    return make


def _read_tune(spatial: bool) -> Callable[[Path], Any]:
    def read(out: Path) -> Any:
        from uvms.benchmark.tuned import read_tuned
        from uvms.tune.machine import machine_of
        from uvms.tune.result import load_tune

        machine = machine_of(_tune_scenario(spatial)["scenario"]) if spatial else None
        return load_tune(out), read_tuned(out, machine)

    return read


def _tune_resume(spatial: bool) -> Callable[[Path], None]:
    def rebuild(out: Path) -> None:
        import warnings

        from uvms.tune.store import TuneNotice

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", TuneNotice)  # the journal moved aside: reported, expected
            uvms.tune(**TINY_TUNE, **_tune_scenario(spatial), seed=0, out=out, resume=True)

    return rebuild


def _benchmark(spatial: bool) -> Callable[[Path, int], None]:
    def make(out: Path, seed: int) -> None:
        from uvms.benchmark import BenchmarkSpec, run_benchmark
        from uvms.benchmark.store import save_benchmark
        from uvms.benchmark.suite import GENERAL_VERSION

        suite = {"suite_version": GENERAL_VERSION, "duration": 1.0} if spatial else {}
        result = run_benchmark(BenchmarkSpec(labels=("csmc",), seeds=1 + seed, quick=True, **suite))
        out.mkdir(parents=True, exist_ok=True)
        save_benchmark(result.document, result.table, out)

    return make


def _read_benchmark(out: Path) -> Any:
    from uvms.benchmark import load
    from uvms.benchmark.store import read_runs

    return load(out / "benchmark.json"), read_runs(out)


KINDS = [
    Kind(
        "sweep",
        "planar",
        ("sweep.json", *SUMMARY),
        _sweep(PLANAR),
        load_sweep,
        _resume(PLANAR),
        SUMMARY,
        lean=True,
    ),
    Kind(
        "sweep", "spatial", ("sweep.json", *SUMMARY), _sweep(SPATIAL), load_sweep, _resume(SPATIAL), SUMMARY
    ),
    Kind(
        "simulate", "planar", ("run.json", "run.parquet"), _run(False), _read_planar_run, None, (), lean=True
    ),
    Kind("simulate", "spatial", ("run.json", "run.parquet"), _run(True), read_general_run, None, ()),
    Kind("compare", "planar", ("table1.json",), _compare(False), _read_comparison, None, (), lean=True),
    Kind("compare", "spatial", ("spatial.json",), _compare(True), _read_spatial_comparison, None, ()),
    *(
        Kind(
            "tune",
            machine,
            ("study.json", "study.journal", "tune.json"),
            _tune(spatial),
            _read_tune(spatial),
            _tune_resume(spatial),
            (),
        )
        for machine, spatial in (("planar", False), ("spatial", True))
    ),
    *(
        Kind(
            "benchmark",
            machine,
            ("benchmark.json", "runs.parquet"),
            _benchmark(spatial),
            _read_benchmark,
            None,
            (),
        )
        for machine, spatial in (("planar", False), ("spatial", True))
    ),
]
CASES = [
    pytest.param(
        kind,
        name,
        how,
        id=f"{kind.command}-{kind.machine}-{name}-{how}".replace(" ", "_"),
        marks=() if kind.lean and how in ("flipped byte", "swapped") else pytest.mark.faults,
    )
    for kind in KINDS
    for name in kind.files
    for how in (*CORRUPTIONS, "swapped")
]


@pytest.fixture(scope="module")
def made(tmp_path_factory: pytest.TempPathFactory) -> Callable[[Kind, int], Path]:
    """The pristine result of a kind (seed 0) and its sibling (seed 1), each made once."""
    cache: dict[tuple[str, str, int], Path] = {}

    def get(kind: Kind, seed: int) -> Path:
        key = (kind.command, kind.machine, seed)
        if key not in cache:
            out = tmp_path_factory.mktemp(f"{kind.command}-{kind.machine}-{seed}") / "result"
            kind.make(out, seed)
            cache[key] = out
        return cache[key]

    return get


@pytest.mark.parametrize(("kind", "name", "how"), CASES)
def test_a_damaged_stored_file_is_never_used(
    made: Callable[[Kind, int], Path], tmp_path: Path, kind: Kind, name: str, how: str
) -> None:
    pristine = made(kind, 0)
    out = tmp_path / "result"
    shutil.copytree(pristine, out)
    if how == "swapped":
        swap_in(made(kind, 1) / name, out / name)
    else:
        CORRUPTIONS[how](out / name)
    fault = f"{name} {how}"
    if name not in ("study.journal", "study.json"):  # read by the resume below
        try:
            kind.read(out)
        except (ValueError, SweepError) as exc:
            message = str(exc)
            if not one_line(message) or not any(f in message for f in kind.files):
                record(kind.command, kind.machine, fault, TRACEBACK, message)
        except Exception as exc:  # anything else would reach the user as a traceback
            record(kind.command, kind.machine, fault, TRACEBACK, f"{type(exc).__name__}: {exc}")
        else:
            record(kind.command, kind.machine, fault, LOST, "the reader used the damaged file")
    if kind.rebuild is None or name == "sweep.json":
        record(kind.command, kind.machine, fault, REFUSED)
        return
    try:
        kind.rebuild(out)
    except (ValueError, SweepError) as exc:
        record(kind.command, kind.machine, fault, REFUSED if one_line(str(exc)) else TRACEBACK, str(exc))
        return
    if name == "study.json":
        record(kind.command, kind.machine, fault, LOST, "a damaged study.json was resumed")
    kind.read(out)  # whole again
    same = all(digest(out / f) == digest(pristine / f) for f in kind.compared)
    if kind.command == "tune":
        same = _tune_outcome(out) == _tune_outcome(pristine)
    if same:
        record(kind.command, kind.machine, fault, RECOVERED_IDENTICAL)
    else:
        record(kind.command, kind.machine, fault, LOST, "rebuilt, not identical")


def _tune_outcome(out: Path) -> Any:
    data = json.loads((out / "tune.json").read_text())
    data.pop("wall_s", None)  # the one field that is time, not outcome
    return data
