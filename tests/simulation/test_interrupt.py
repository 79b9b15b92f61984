"""Ctrl-C stops a compiled run within about a second and keeps what it computed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from uvms.errors import SimulationInterrupted
from uvms.model.plant import pack
from uvms.scenario import paper
from uvms.simulation.closed_loop import noise_state, nominal_params, pack_config, resolve, simulate
from uvms.simulation.interrupt import call_interruptibly, stop_flag
from uvms.simulation.kernel import run
from uvms.simulation.log import LOG
from uvms.simulation.outcome import OUTCOME, STATUS_INTERRUPTED, STATUS_OK


def test_a_raised_stop_flag_ends_the_compiled_kernel_as_interrupted_at_once() -> None:
    spec = resolve(paper(duration=1.0), "csmc", seed=0)
    log = np.zeros(100, LOG)
    out = np.zeros(1, OUTCOME)[0]
    P, Pn, C = pack(spec.scenario.params), pack(nominal_params(spec.scenario, 0)), pack_config(spec)
    flag = stop_flag()
    flag[0] = 1
    status = run(P, Pn, C, noise_state(0), log, np.zeros(0), out, flag)
    assert status == STATUS_INTERRUPTED == out["status"]
    assert (out["errors"]["t_end"], out["rows"]) == (0.0, 0)
    flag[0] = 0
    assert run(P, Pn, C, noise_state(0), log, np.zeros(0), out, flag) == STATUS_OK == out["status"]
    assert out["errors"]["t_end"] == pytest.approx(1.0)
    assert out["rows"] == 100


def test_sigint_sets_the_flag_and_the_call_returns_what_the_kernel_computed() -> None:
    def kernel(n: int, stop: np.ndarray) -> int:  # a stand-in that polls like the compiled one
        for i in range(n):
            if stop[0]:
                return i
            time.sleep(0.001)
        return n

    threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT)).start()
    t0 = time.perf_counter()
    steps, interrupted = call_interruptibly(kernel, stop_flag(), 100_000)
    assert interrupted
    assert 0 < steps < 100_000
    assert time.perf_counter() - t0 < 2.0


def test_an_exception_in_the_kernel_reaches_the_caller() -> None:
    def kernel(stop: np.ndarray) -> int:
        raise ZeroDivisionError("inside")

    with pytest.raises(ZeroDivisionError, match="inside"):
        call_interruptibly(kernel, stop_flag())


def test_simulate_keeps_the_partial_run_on_sigint() -> None:
    simulate(paper(duration=0.1), "csmc")  # compiled (or loaded) before the clock starts
    threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    with pytest.raises(SimulationInterrupted) as caught:
        simulate(paper(duration=2000.0), "csmc")
    result = caught.value.result
    assert not result.completed
    assert 0 < result.t_end < 2000
    assert len(result.log) == pytest.approx(result.t_end / 0.01, abs=2)
    assert np.isfinite(result.metrics.rms_x)


def test_cli_simulate_stops_within_a_second_and_writes_the_partial_run(tmp_path: Path) -> None:
    simulate(paper(duration=0.1), "csmc")  # warm the compile cache (one kernel for every label)
    out = tmp_path / "run"
    child = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "from uvms.cli import app; app()",
            "simulate",
            "--duration",
            "1e4",
            "--out",
            str(out),
        ],
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.perf_counter() + 120
    while not out.exists():  # --out is made just before the run starts (after the imports)
        assert child.poll() is None, child.communicate()[1]
        assert time.perf_counter() < deadline, "the command never started its run"
        time.sleep(0.05)
    time.sleep(3.0)  # the kernels load from the cache and the run goes some simulated seconds
    sent = time.perf_counter()
    child.send_signal(signal.SIGINT)
    _, stderr = child.communicate(timeout=30)
    latency = time.perf_counter() - sent
    assert child.returncode == 130, stderr
    assert latency < 1.5, latency
    assert "interrupted at t =" in stderr
    assert "written to" in stderr
    assert "Traceback" not in stderr
    info = json.loads((out / "run.json").read_text())
    assert info["completed"] is False


def test_release_keeps_the_partial_log_on_sigint() -> None:
    from uvms.simulation import release

    release(duration=0.1)  # compiled (or loaded) before the clock starts
    threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    t0 = time.perf_counter()
    with pytest.raises(SimulationInterrupted) as caught:
        release(duration=1e5)
    assert time.perf_counter() - t0 < 5.0
    assert 0 < caught.value.time < 1e5
    assert len(caught.value.result.t) > 1
