"""Ctrl-C stops a compiled run within about a second and keeps what it computed.

The one loop on a planar and a spatial machine, from Python (:func:`_sigint_after`, a real SIGINT to this
process) and from the command line (:func:`_interrupt_cli`, a real SIGINT to a child process).
"""

from __future__ import annotations

import json
import math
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
from uvms.scenario import planar_paper, spatial
from uvms.simulation import kernel as SK
from uvms.simulation.closed_loop import noise_state, resolve, simulate
from uvms.simulation.general import kernel_tables, pack_general, simulate_general
from uvms.simulation.interrupt import call_interruptibly, stop_flag
from uvms.simulation.one_loop import general_run_of


def _sigint_after(seconds: float) -> list[float]:
    """Send SIGINT to this process in ``seconds``; the list gets the ``perf_counter`` it was sent at."""
    sent: list[float] = []

    def fire() -> None:
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    threading.Timer(seconds, fire).start()
    return sent


WARM_START = """
import os, signal, sys, warnings
signal.signal(signal.SIGINT, signal.default_int_handler)  # as a terminal has it, even in a background job
warm = os.environ.pop("UVMS_TEST_WARM", "")
if warm:  # load the kernel before the command runs, so that the signal lands inside the run
    warnings.simplefilter("ignore")
    exec(warm)
    warnings.resetwarnings()
from uvms.cli import app
app()
"""
"""What the child runs: ``uvms`` with SIGINT handled as a terminal has it, after ``$UVMS_TEST_WARM``."""

WARM_PLANAR = (
    "from uvms.scenario import planar_paper; from uvms.simulation.closed_loop import simulate; "
    "simulate(planar_paper(duration=0.1), 'csmc')"
)
WARM_SPATIAL = (
    "from uvms.scenario import spatial; from uvms.simulation.general import pack_general, simulate_general; "
    "simulate_general(spatial(duration=0.1), 'csmc')"
)


def _interrupt_cli(args: list[str], out: Path, warm: str, wait: float = 2.0) -> tuple[int, str, float]:
    """Run ``uvms ARGS`` and send it SIGINT ``wait`` s into its run; its code, stderr and latency [s].

    Returned: the exit code, the stderr written after the signal, and the time from the signal to
    the last line of it (the command's report).

    The child first runs ``warm`` (Python that loads the kernels from the cache), then the command,
    which makes its ``--out`` folder ``out`` just before its run starts. The latency leaves out the
    interpreter's exit after the report (about 1.3 s of Numba's and NumPy's teardown under a load
    of 6 on two cores, with or without an interrupt).
    """
    env = dict(os.environ, UVMS_TEST_WARM=warm)
    child = subprocess.Popen(
        [sys.executable, "-c", WARM_START, *args], stderr=subprocess.PIPE, text=True, env=env
    )
    lines: list[tuple[float, str]] = []
    assert child.stderr is not None
    pipe = child.stderr
    reader = threading.Thread(target=lambda: lines.extend((time.perf_counter(), x) for x in pipe))
    reader.start()
    sent = math.inf
    try:
        deadline = time.perf_counter() + 600  # a cold compile on a loaded machine
        while not out.exists():
            assert child.poll() is None, lines
            assert time.perf_counter() < deadline, "the command never got ready"
            time.sleep(0.05)
        time.sleep(wait)
        assert child.poll() is None, lines
        sent = time.perf_counter()
        child.send_signal(signal.SIGINT)
        child.wait(timeout=60)
    finally:
        if child.poll() is None:  # never leave a run behind
            child.kill()
            child.wait()
        reader.join()
        pipe.close()
    after = [(t, x) for t, x in lines if t >= sent]
    latency = after[-1][0] - sent if after else math.inf
    return child.returncode, "".join(x for _, x in after), latency


def test_a_raised_stop_flag_ends_the_compiled_kernel_as_interrupted_at_once() -> None:
    """The general kernel (the one loop, on the paper's plant) looks at the flag before its first step."""
    run = general_run_of(resolve(planar_paper(duration=1.0), "csmc", seed=0))
    C, true, model = pack_general(run)
    log = np.zeros(100, SK.LOG)
    out = np.zeros(1, SK.OUT)

    tables = kernel_tables(true, model)

    def call(flag: np.ndarray) -> int:
        return int(SK.run(*tables, C, np.zeros(1, SK.WORK), noise_state(0), log, out, C[0]["n_ctrl"], flag))

    flag = stop_flag()
    flag[0] = 1
    assert call(flag) == SK.STATUS["interrupted"] == out[0]["status"]
    assert (out[0]["t_end"], out[0]["rows"]) == (0.0, 0)
    flag[0] = 0
    assert call(flag) == SK.STATUS["completed"] == out[0]["status"]
    assert out[0]["t_end"] == pytest.approx(1.0)
    assert out[0]["rows"] == 100


def test_sigint_sets_the_flag_and_the_call_returns_what_the_kernel_computed() -> None:
    def kernel(n: int, stop: np.ndarray) -> int:  # a stand-in that polls like the compiled one
        for i in range(n):
            if stop[0]:
                return i
            time.sleep(0.001)
        return n

    _sigint_after(0.2)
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
    simulate(planar_paper(duration=0.1), "csmc")  # compiled (or loaded) before the clock starts
    sent = _sigint_after(0.5)
    with pytest.raises(SimulationInterrupted) as caught:
        simulate(planar_paper(duration=2000.0), "csmc")
    assert time.perf_counter() - sent[0] < 1.0
    result = caught.value.result
    assert not result.completed
    assert 0 < result.t_end < 2000
    assert len(result.log) == pytest.approx(result.t_end / 0.01, abs=2)
    assert np.isfinite(result.metrics.rms_axes).all()


def test_cli_simulate_stops_within_a_second_and_writes_the_partial_run(tmp_path: Path) -> None:
    simulate(planar_paper(duration=0.1), "csmc")  # warm the compile cache (one kernel for every label)
    out = tmp_path / "run"
    args = ["simulate", "--duration", "1e4", "--out", str(out)]
    code, stderr, latency = _interrupt_cli(args, out, WARM_PLANAR)
    assert code == 130, stderr
    assert latency < 1.5, latency
    assert "interrupted at t =" in stderr
    assert "written to" in stderr
    assert "Traceback" not in stderr
    info = json.loads((out / "run.json").read_text())
    assert info["completed"] is False


def test_release_keeps_the_partial_log_on_sigint() -> None:
    from uvms.simulation import release

    release(duration=0.1)  # compiled (or loaded) before the clock starts
    _sigint_after(0.5)
    t0 = time.perf_counter()
    with pytest.raises(SimulationInterrupted) as caught:
        release(duration=1e5)
    assert time.perf_counter() - t0 < 5.0
    assert 0 < caught.value.time < 1e5
    assert len(caught.value.result.t) > 1


# --- the spatial loop ----------------------------------------------------------------------------


@pytest.mark.filterwarnings("ignore::uvms.controllers.GainWarning")
def test_simulate_spatial_keeps_the_partial_run_on_sigint() -> None:
    simulate_general(spatial(duration=0.1), "nftsmc+do")  # compiled (or loaded) before the clock starts
    sent = _sigint_after(0.5)
    with pytest.raises(SimulationInterrupted) as caught:
        simulate_general(spatial(duration=2000.0, log_period=0.05), "nftsmc+do")
    latency = time.perf_counter() - sent[0]
    assert latency < 1.0, latency
    result = caught.value.result
    assert result.status == "interrupted"
    assert not result.completed
    assert not result.metrics.completed
    assert 0 < result.t_end < 2000
    assert caught.value.time == result.t_end
    assert len(result.log) == pytest.approx(result.t_end / 0.05, abs=2)  # the rows computed are kept
    assert result.t[-1] <= result.t_end
    assert np.all(np.isfinite(result.q_end))
    assert np.isfinite(result.metrics.rms)
    assert result.metrics.rms > 0.0


def test_cli_spatial_compare_stops_within_a_second_in_one_line(tmp_path: Path) -> None:
    out = tmp_path / "spatial"
    command = ["compare", "--scenario", "spatial", "--labels", "csmc"]
    args = [*command, "--duration", "3000", "-q", "--out", str(out)]
    # 5 s in: the general run's set-up after --out (the models' tables, the path) took over 2 s
    # under a load of 8 on two cores, and a Ctrl-C then ends it before its run (rightly, in a line)
    code, stderr, latency = _interrupt_cli(args, out, WARM_SPATIAL, wait=5.0)
    assert code == 130, stderr
    assert latency < 1.0, latency
    assert len(stderr.splitlines()) == 1, stderr  # not a traceback: one line
    assert "interrupted at t =" in stderr, stderr
    t = float(stderr.split("interrupted at t =")[1].split()[0])
    assert 0.0 < t < 3000.0  # inside the run, not while it loaded
