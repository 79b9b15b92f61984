"""Sweeps: specification, seeding, the result store, resume, and the local and Dask backends."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numba
import numpy as np
import pandas as pd
import pytest

import uvms
from tests.sweeps.conftest import Cluster, free_port
from uvms.simulation.closed_loop import simulate
from uvms.sweeps import FIELDS, SweepError, SweepSpec, parse_values, runner
from uvms.sweeps.loops import point_gains, point_observer_settings
from uvms.sweeps.runner import run_sweep

SMALL = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, seeds=2, duration=2.0)  # 12 runs of 2 s


def test_ranges() -> None:
    assert parse_values("u", "0.2:0.8:7") == pytest.approx((0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8))
    assert parse_values("u", "0.5") == (0.5,)
    assert parse_values("u", "1,2,5") == (1.0, 2.0, 5.0)
    assert parse_values("u", "0.3:0.3:1") == (0.3,)
    for bad in ("0.8:0.2:0", "a:b:c", "0.2:0.8:x", "0.2:0.8:2.5", "1:2:1", "", "1,,2", "nan"):
        with pytest.raises(ValueError, match="u = "):
            parse_values("u", bad)


def test_unknown_field_lists_the_valid_ones() -> None:
    with pytest.raises(
        ValueError, match="unknown sweep field 'uncertanty'; valid fields: uncertainty, current_speed"
    ):
        SweepSpec(grid={"uncertanty": (0.2,)})
    assert {"uncertainty", "current_speed", "disturbance_scale", "noise_std", "K", "Phi", "Gamma"} <= set(
        FIELDS
    )


def test_invalid_grid_values_are_refused_before_any_work() -> None:
    with pytest.raises(ValueError, match="uncertainty"):
        SweepSpec(grid={"uncertainty": (0.2, 1.5)})
    with pytest.raises(ValueError, match=r"CSMCGains\.K = -1\.0"):
        SweepSpec(grid={"K": (-1.0,)})
    with pytest.raises(ValueError, match="unknown controller"):
        SweepSpec(labels=("lqr",))


def test_run_numbering_and_seeds() -> None:
    spec = SweepSpec(grid={"uncertainty": (0.2, 0.5), "K": (1.0, 2.0, 3.0)}, seeds=4)
    assert spec.n_runs == 6 * 3 * 4
    assert [spec.locate(r) for r in range(spec.n_runs)] == [
        (p, lab, j) for p in range(6) for lab in range(3) for j in range(4)
    ]
    assert all(spec.run_index(*spec.locate(r)) == r for r in range(spec.n_runs))
    seeds = [spec.run_seed(j) for j in range(4)]
    assert len(set(seeds)) == 4
    assert SweepSpec(grid={"uncertainty": (0.9,)}, seeds=4).run_seed(2) == seeds[2]  # same for every point
    assert SweepSpec(base_seed=1).run_seed(0) != SweepSpec(base_seed=0).run_seed(0)


def test_a_first_seed_runs_a_later_seed_index_of_the_same_sweep() -> None:
    whole = SweepSpec(seeds=5, base_seed=7)
    for k in range(5):
        part = SweepSpec(seeds=1, base_seed=7, first_seed=k)
        assert part.run_seed(0) == whole.run_seed(k)
        assert part.run_columns(0)["seed"] == whole.run_seed(k)
        assert SweepSpec.from_dict(part.to_dict()) == part
    assert "first_seed" not in whole.to_dict()  # a store of before keeps its identity
    stored, requested = SweepSpec(seeds=1, first_seed=2), SweepSpec(seeds=1)
    assert stored.differences(requested) == ["first_seed: requested 0, the stored sweep has 2"]
    assert requested.differences(stored) == ["first_seed: requested 2, the stored sweep has 0"]
    with pytest.raises(ValueError, match="first_seed = -1: must be an integer >= 0"):
        SweepSpec(first_seed=-1)


def test_fields_reach_the_scenario_and_the_gains() -> None:
    spec = SweepSpec(
        grid={"current_speed": (0.5,), "disturbance_scale": (2.0,), "noise_std": (0.02,), "K": (3.0,)}
    )
    point = spec.points()[0]
    sc = spec.scenario_at(point)
    vx, vy, vz = sc.current_velocity  # the paper's horizontal current, in the general scenario
    assert (np.hypot(vx, vy), vz) == (pytest.approx(0.5), 0.0)
    assert vy / vx == pytest.approx(2.0)  # the paper's direction
    assert (*sc.disturbance, *sc.joint_disturbance) == pytest.approx((16.0, 12.0, 0, 0, 0, 1.2, 0.6, 0.4))
    assert sc.noise.coordinate_std == pytest.approx((0.02, 0.02, np.radians(0.4), 0.0, 0.0))
    assert point_gains(point, "nftsmc+do", spec.base_gains)["K"] == 3.0
    assert point_observer_settings("nftsmc+do", spec.base_gains, {"Gamma": 9.0}) == {"Gamma": 9.0}


def test_a_sweep_run_is_the_single_run_of_its_seed() -> None:
    result = run_sweep(SMALL)
    table = result.table
    assert len(table) == SMALL.n_runs
    assert table["completed"].all()
    for r in (0, 5, 11):
        p, lab, j = SMALL.locate(r)
        single = simulate(SMALL.scenario_at(SMALL.points()[p]), SMALL.labels[lab], seed=SMALL.run_seed(j))
        row = table.iloc[r]
        m = single.measures()
        assert (row["rms"], row["rms_x"], row["rms_y"], row["l2_x"]) == (
            m["rms"],
            m["rms_x"],
            m["rms_y"],
            m["l2_x"],
        )
        # The trace is the true error norm at each second.
        e = np.linalg.norm(single.error[::100], axis=1)
        np.testing.assert_allclose(result.traces[r], e[: result.traces.shape[1]], rtol=1e-12)


def test_table_independent_of_chunks_and_threads() -> None:
    reference = run_sweep(SMALL, chunk_size=100).table
    pd.testing.assert_frame_equal(run_sweep(SMALL, chunk_size=5).table, reference, check_exact=True)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one_thread = run_sweep(SMALL, chunk_size=3).table
    finally:
        numba.set_num_threads(before)
    pd.testing.assert_frame_equal(one_thread, reference, check_exact=True)


def test_result_store(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    result = uvms.sweep({"uncertainty": "0.2:0.6:2"}, seeds=2, duration=2.0, out=out)
    table = pd.read_parquet(out / "runs.parquet")
    pd.testing.assert_frame_equal(table, result.table)
    assert {"uncertainty", "label", "seed", "rms_x", "rms_y", "l2_x", "l2_y", "settle_time_x"} <= set(
        table.columns
    )
    traces = pd.read_parquet(out / "traces.parquet")
    assert traces["run"].tolist() == list(range(12))
    assert traces.shape[1] == 1 + 2
    info = json.loads((out / "sweep.json").read_text())
    assert SweepSpec.from_dict(info["spec"]) == SMALL
    assert info["runs"] == 12
    assert info["seeds"]["1"] == SMALL.run_seed(1)
    assert "numba" in info["versions"]


def test_interrupted_sweep_resumes_to_the_same_table(tmp_path: Path) -> None:
    reference = run_sweep(SMALL).table
    out = tmp_path / "sweep"
    calls = []

    def interrupt(done: int, total: int) -> None:
        calls.append(done)
        if done >= 6:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(SMALL, out, chunk_size=3, progress=interrupt)
    kept = sorted((out / "chunks").glob("runs-*.parquet"))
    assert len(kept) == 2  # the two finished chunks, nothing else
    assert not (out / "runs.parquet").exists()
    seen: list[int] = []
    resumed = run_sweep(SMALL, out, chunk_size=4, resume=True, progress=lambda done, total: seen.append(done))
    assert seen[0] == 6  # the finished runs are not run again
    pd.testing.assert_frame_equal(resumed.table, reference, check_exact=True)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "runs.parquet"), reference, check_exact=True)


def test_store_refusals(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    run_sweep(SMALL, out)
    with pytest.raises(SweepError, match=r"is not empty; .*--resume"):
        run_sweep(SMALL, out)
    other = SweepSpec(grid={"uncertainty": (0.2, 0.7)}, seeds=2, duration=2.0)
    with pytest.raises(SweepError, match=r"different sweep.*grid: requested \{uncertainty = \[0.2, 0.7\]\}"):
        run_sweep(other, out, resume=True)
    stranger = tmp_path / "photos"
    stranger.mkdir()
    (stranger / "cat.jpg").write_bytes(b"...")
    with pytest.raises(SweepError, match="is not empty"):
        run_sweep(SMALL, stranger)
    with pytest.raises(SweepError, match="not a sweep directory"):
        run_sweep(SMALL, stranger, resume=True)
    assert sorted(p.name for p in stranger.iterdir()) == ["cat.jpg"]


def test_unreachable_scheduler_fails_fast_and_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    t0 = time.monotonic()
    address = f"tcp://127.0.0.1:{free_port()}"
    with pytest.raises(SweepError, match=r"cannot reach the Dask scheduler at .* within 0\.25 s"):
        run_sweep(SMALL, out, backend="dask", scheduler=address, scheduler_timeout=0.25)
    assert time.monotonic() - t0 < 5.0  # the timeout asked for, plus Dask's start-up
    assert not out.exists()


def test_the_scheduler_timeout_defaults_to_10_s_and_is_checked(monkeypatch: pytest.MonkeyPatch) -> None:
    assert runner.SCHEDULER_TIMEOUT == 10.0
    asked: list[float] = []

    class Asked(Exception):
        pass

    def client(_scheduler: str, _workers: int | None, timeout: float, _worker_timeout: float) -> None:
        asked.append(timeout)
        raise Asked

    from uvms.sweeps import cluster

    monkeypatch.setattr(cluster, "connect", client)
    with pytest.raises(Asked):
        run_sweep(SMALL, backend="dask", scheduler="tcp://127.0.0.1:9")
    with pytest.raises(Asked):
        run_sweep(SMALL, backend="dask", scheduler="tcp://127.0.0.1:9", scheduler_timeout=2.5)
    assert asked == [10.0, 2.5]
    for bad in (0, -1.0, math.inf, math.nan, True, "5"):
        rule = r"scheduler_timeout = .*: must be a finite number of seconds > 0"
        with pytest.raises(SweepError, match=rule):
            run_sweep(SMALL, backend="dask", scheduler="tcp://127.0.0.1:9", scheduler_timeout=bad)


@pytest.mark.slow
def test_dask_cluster_gives_the_local_table(shared_cluster: Cluster, tmp_path: Path) -> None:
    reference = run_sweep(SMALL).table
    result = run_sweep(
        SMALL, tmp_path / "sweep", backend="dask", scheduler=shared_cluster.address, chunk_size=2
    )
    pd.testing.assert_frame_equal(result.table, reference, check_exact=True)


@pytest.mark.slow
def test_local_dask_cluster(tmp_path: Path) -> None:
    result = run_sweep(SMALL, backend="dask", workers=2, chunk_size=4)
    pd.testing.assert_frame_equal(result.table, run_sweep(SMALL).table, check_exact=True)
