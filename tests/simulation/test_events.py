"""Scenario events in the closed loop: a payload and a thruster loss, each from its control period on.

Short runs (0.3 s, a log row per control period) of the default machine: nothing changes before
the event (every log row bit for bit a run's without it), something after; a payload from the first
period is the plant with the payload built in; a lost thruster gives no thrust, told or not, and
told the allocation commands it none and gives the others its share.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import uvms
from uvms.model.multibody.tables import compile_spec
from uvms.models.payload import with_payload
from uvms.scenario import Payload, ThrusterLoss, spatial
from uvms.simulation import kernel as SK
from uvms.simulation.batch import simulate_batch
from uvms.simulation.general import new_log, pack_general, resolve_general, run_general, run_kernel

LABEL = "csmc+do"
PAYLOAD = Payload(0.1, 0.5, 1.94e-4)  # the 0.5 kg with 3 N of wet weight, at the end-effector


def scenario(*events: Any) -> Any:
    return spatial(duration=0.3, log_period=0.01, events=events or None)


def log(*events: Any) -> np.ndarray:
    return uvms.simulate(scenario(*events), LABEL, seed=1).log


def before_and_after(rows: np.ndarray, t_e: float) -> tuple[np.ndarray, np.ndarray]:
    return rows[rows["t"] < t_e - 1e-12], rows[rows["t"] >= t_e - 1e-12]


@pytest.fixture(scope="module")
def bare() -> np.ndarray:
    return log()


def test_a_payload_from_the_first_period_is_the_plant_with_the_payload_built_in() -> None:
    sc = scenario(Payload(0.004, 0.5, 1.94e-4, offset=(0.0, 0.0, 0.03)))
    run = resolve_general(sc, LABEL, seed=1)
    C, true, model = pack_general(run)
    assert C[0]["payload_k"] == 0
    out = np.zeros(1, SK.OUT)
    evented = new_log(sc)
    assert run_kernel(C, true, model, 1, evented, out) == 0
    # The same run with the carried machine as its plant from the start, and no event.
    carried = compile_spec(with_payload(sc.spec(), "end_effector", 0.5, 1.94e-4, (0.0, 0.0, 0.03)), "core")
    C[0]["payload_k"] = -1
    built_in = new_log(sc)
    assert run_kernel(C, carried, model, 1, built_in, np.zeros(1, SK.OUT)) == 0
    assert evented.tobytes() == built_in.tobytes()


def test_a_payload_changes_nothing_before_its_time_and_the_plant_after(bare: np.ndarray) -> None:
    rows = log(PAYLOAD)
    first, then = before_and_after(rows, PAYLOAD.time)
    same, _ = before_and_after(bare, PAYLOAD.time)
    assert len(first) == 10
    assert first.tobytes() == same.tobytes()
    _, without = before_and_after(bare, PAYLOAD.time)
    # 3 N more down at the end-effector, unknown to the controller: the plant sinks against it.
    assert np.abs(then["q"] - without["q"]).max() > 1e-6
    depth = then["q"][-1, 2] - without["q"][-1, 2]
    assert depth > 0.0, "z is down (NED): the payload pulls the machine down"


@pytest.mark.parametrize("told", [False, True])
def test_a_lost_thruster_gives_nothing_after_its_time(bare: np.ndarray, told: bool) -> None:
    loss = ThrusterLoss(0.1, "T1", told=told)
    rows = log(loss)
    first, then = before_and_after(rows, loss.time)
    same, without = before_and_after(bare, loss.time)
    assert first.tobytes() == same.tobytes()
    assert np.all(then["thrust"][:, 0] == 0.0), "the plant gets no thrust from T1"
    assert np.all(without["thrust"][:, 0] != 0.0), "it did give some without the loss"
    if told:
        assert np.all(then["thrust_cmd"][:, 0] == 0.0), "told: the allocation commands it none"
    else:
        assert np.all(then["thrust_cmd"][:, 0] != 0.0), "untold: the allocation keeps commanding it"


def test_told_the_other_thrusters_take_over() -> None:
    untold = log(ThrusterLoss(0.1, 0, told=False))
    told = log(ThrusterLoss(0.1, 0, told=True))
    _, a = before_and_after(untold, 0.1)
    _, b = before_and_after(told, 0.1)
    assert np.abs(a["thrust"][:, 1:4] - b["thrust"][:, 1:4]).max() > 1e-3, "the horizontal ones differ"
    # Told, the others give the commanded base wrench while none is at a limit (T1's column is out).
    C, _, _ = pack_general(resolve_general(scenario(ThrusterLoss(0.1, 0, told=True)), LABEL, seed=1))
    lo, hi = C[0]["lo_lost"][1:8], C[0]["hi_lost"][1:8]
    T = b["thrust_cmd"][:, :8]
    inside = np.all((lo < T[:, 1:]) & (T[:, 1:] < hi), axis=1)
    assert inside.sum() >= 10
    wrench = (spatial().spec().allocation_matrix() @ T.T).T
    np.testing.assert_allclose(wrench[inside], b["tau_cmd"][inside, :6], atol=1e-9)


def test_a_batch_gives_each_evented_run_bit_for_bit() -> None:
    """The batch stacks each run's tables (a payload's two sets of bodies too) and shares them read-only."""
    events = (PAYLOAD, ThrusterLoss(0.1, 0, told=True), None)
    runs = [resolve_general(scenario(*([e] if e else [])), LABEL, seed=1) for e in events]
    batch = simulate_batch(runs, threads=2)
    for run, result in zip(runs, batch.results, strict=True):
        assert result is not None
        assert result.log.tobytes() == run_general(run).log.tobytes()
