"""The general loop's batch: every run bit for bit ``run_general``'s, on any thread count, any models.

The batch (:mod:`uvms.simulation.batch`) stacks the runs' tables padded to common shapes and runs
each on private copies in a ``prange`` loop. Its oracle is the single run, which the rest of the
suite checks against physics and Pinocchio: the same runs one by one through ``run_general`` must
give the same floats (not approximately), whichever thread runs them and however many there are.
"""

from __future__ import annotations

import threading
import time
import warnings
from collections.abc import Iterator

import numba
import numpy as np
import pytest

from uvms.controllers import GainWarning
from uvms.errors import SimulationDiverged
from uvms.scenario import spatial
from uvms.simulation import kernel as SK
from uvms.simulation.batch import log_rows, pack_batch, simulate_batch
from uvms.simulation.general import GeneralRun, SpatialResult, resolve_general, run_general
from uvms.simulation.interrupt import stop_flag


@pytest.fixture(autouse=True)
def _quiet_gains() -> Iterator[None]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        yield


def _alone(run: GeneralRun) -> SpatialResult:
    """``run_general``'s result, a diverged run's too."""
    try:
        return run_general(run)
    except SimulationDiverged as exc:
        return exc.result  # type: ignore[no-any-return]


def _mixed() -> list[GeneralRun]:
    """Runs of two machines of different shapes, and one run that diverges.

    BlueROV2 Heavy + Alpha: 5 bodies, nv = 10; RexROV: 7 bodies, nv = 12; several seeds (each
    perturbs the controller's model differently), labels and tasks.
    """
    rov = spatial(duration=0.4, uncertainty=0.3)
    rex = spatial(model="rexrov", dt=0.0002, duration=0.06)
    pose = spatial(duration=0.3, task_dim=6, joint_disturbance=0.0)
    # 3 kN on the vehicle, 60 times what its thrusters can push: |v| > 5 m/s within 0.1 s
    wild = spatial(duration=2.0, divergence_bound=5.0, disturbance=(3000.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    return [
        resolve_general(rov, "nftsmc+do", seed=0),
        resolve_general(rex, "csmc", seed=1),
        resolve_general(rov, "ctc", seed=2),
        resolve_general(wild, "csmc", seed=0),
        resolve_general(rex, "nftsmc+do", seed=3),
        resolve_general(pose, "nftsmc+do", seed=4),
    ]


@pytest.fixture(scope="module")
def mixed() -> list[GeneralRun]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return _mixed()


@pytest.fixture(scope="module")
def alone(mixed: list[GeneralRun]) -> list[SpatialResult]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return [_alone(run) for run in mixed]


def _same(a: SpatialResult, b: SpatialResult) -> None:
    assert a.status == b.status
    # the same floats, NaN (a metric the run has not: no observer, no reaching) where the other has NaN
    assert repr(a.metrics) == repr(b.metrics)  # every field's float repr: exact, and nan == nan
    assert a.t_end == b.t_end
    np.testing.assert_array_equal(a.q_end, b.q_end)
    np.testing.assert_array_equal(a.v_end, b.v_end)
    assert a.log.dtype == b.log.dtype
    np.testing.assert_array_equal(a.log, b.log)


def test_the_padded_tables_hold_each_runs_own_shapes(mixed: list[GeneralRun]) -> None:
    inputs = pack_batch(mixed)
    assert inputs is not None
    assert list(inputs.sizes["nb"]) == [5, 7, 5, 5, 7, 5]
    assert inputs.bodies.shape == (6, 7)  # padded to the RexROV's 7 bodies
    assert list(inputs.info["nv"]) == [10, 12, 10, 10, 12, 10]
    # each seed's controller model is its own: run 0 (uncertainty 0.3) differs from the plant
    assert not np.array_equal(inputs.m_bodies[0, :5]["I"], inputs.bodies[0, :5]["I"])


def test_a_batch_of_two_machines_gives_each_run_of_run_spatial_bit_for_bit(
    mixed: list[GeneralRun], alone: list[SpatialResult]
) -> None:
    batch = simulate_batch(mixed)
    assert [r.status for r in alone] == ["completed"] * 3 + ["diverged"] + ["completed"] * 2
    assert list(batch.status) == [SK.STATUS[r.status] for r in alone]
    for a, b in zip(alone, batch.results, strict=True):
        assert b is not None
        _same(a, b)
    assert batch.traces.shape == (6, 0)  # no trace unless asked


def test_the_result_does_not_depend_on_the_thread_count(mixed: list[GeneralRun]) -> None:
    assert numba.config.NUMBA_NUM_THREADS >= 2, "needs 2 threads (NUMBA_NUM_THREADS)"  # type: ignore[attr-defined]
    before = numba.get_num_threads()
    try:
        one = simulate_batch(mixed, trace=True, threads=1)
        two = simulate_batch(mixed, trace=True, threads=2)
    finally:
        numba.set_num_threads(before)
    np.testing.assert_array_equal(one.status, two.status)
    np.testing.assert_array_equal(one.traces, two.traces)
    for a, b in zip(one.results, two.results, strict=True):
        assert a is not None
        assert b is not None
        _same(a, b)


def test_the_trace_is_the_norm_of_each_log_rows_error_and_nan_after_the_end(
    mixed: list[GeneralRun], alone: list[SpatialResult]
) -> None:
    batch = simulate_batch(mixed, keep_logs=False, trace=True)
    assert batch.traces.shape == (6, max(log_rows(r) for r in mixed))
    for i, a in enumerate(alone):
        norm = np.sqrt((a.error**2).sum(axis=1))  # the sweep's trace, as numpy computes it
        np.testing.assert_array_equal(batch.traces[i, : norm.size], norm)
        assert np.isnan(batch.traces[i, norm.size :]).all()
        result = batch.results[i]
        assert result is not None
        assert result.log.size == 0  # no log kept: the metrics and end state are all there
        assert repr(result.metrics) == repr(a.metrics)  # exact, and nan == nan
    assert np.isnan(batch.traces[3, -1])  # the diverged run's trace ends early: NaN after it


def test_a_raised_flag_stops_the_running_run_at_once_and_keeps_the_finished() -> None:
    short = resolve_general(spatial(duration=0.2), "csmc", seed=0)
    long = resolve_general(spatial(duration=600.0), "csmc", seed=0)  # 300,000 steps, >= 2 s
    flag = stop_flag()
    raised: list[float] = []

    def ctrl_c() -> None:
        raised.append(time.monotonic())
        flag[0] = 1

    timer = threading.Timer(1.0, ctrl_c)  # after the packing (ms) and the short run (ms)
    timer.start()
    try:
        batch = simulate_batch([short, long], keep_logs=False, trace=True, threads=1, stop=flag)
    finally:
        timer.cancel()
    latency = time.monotonic() - raised[0]
    assert latency < 1.0, latency
    assert list(batch.status) == [SK.STATUS["completed"], SK.STATUS["interrupted"]]
    first, second = batch.results
    assert first is not None
    assert second is not None
    assert repr(first.metrics) == repr(_alone(short).metrics)  # the finished run is whole
    assert second.status == "interrupted"
    assert 0.0 < second.t_end < 600.0


def test_a_flag_raised_before_the_batch_packs_nothing_and_interrupts_every_run() -> None:
    flag = stop_flag()
    flag[0] = 1
    runs = [resolve_general(spatial(duration=0.2), "csmc", seed=s) for s in range(2)]
    batch = simulate_batch(runs, stop=flag)
    assert batch.results == (None, None)
    assert list(batch.status) == [SK.STATUS["interrupted"]] * 2


def test_a_bad_thread_count_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match=r"threads = -1: must be an integer >= 0"):
        simulate_batch([], threads=-1)
