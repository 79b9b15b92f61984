"""The console script: a Ctrl-C before a command begins is one line and exit code 130."""

from __future__ import annotations

import sys
import types

import pytest

from uvms import _console


def _interrupting_cli(monkeypatch: pytest.MonkeyPatch) -> None:
    fake = types.ModuleType("uvms.cli")

    def app() -> None:
        raise KeyboardInterrupt

    fake.app = app  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "uvms.cli", fake)


def test_ctrl_c_while_the_cli_loads_is_one_line_and_exit_130(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    _interrupting_cli(monkeypatch)
    with pytest.raises(SystemExit) as stop:
        _console.main()
    assert stop.value.code == _console.INTERRUPTED == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("error: interrupted")
    assert "Traceback" not in err


def test_the_console_script_runs_the_cli(monkeypatch: pytest.MonkeyPatch) -> None:
    ran: list[bool] = []
    fake = types.ModuleType("uvms.cli")
    fake.app = lambda: ran.append(True)  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "uvms.cli", fake)
    _console.main()
    assert ran == [True]


SCRIPT = """
import atexit, sys, threading, time, types
class Finalized:  # Python's finalization calls this; the quick exit skips it
    def __del__(self):
        print("finalized", flush=True)
kept = Finalized()
fake = types.ModuleType("uvms.cli")
def app():
    atexit.register(lambda: print("atexit ran", flush=True))
    if sys.argv[1] == "thread":  # a worker that must not be cut short
        threading.Thread(target=lambda: (time.sleep(0.3), print("thread done", flush=True))).start()
    print("working", flush=True)
    raise SystemExit(130)  # what a command's Ctrl-C ends in (its one line printed)
fake.app = app
sys.modules["uvms.cli"] = fake
from uvms._console import main  # as the console script does
main()
"""


@pytest.mark.parametrize("case", ["alone", "thread"])
def test_an_interrupted_command_exits_at_once_but_runs_its_atexit_handlers(case: str) -> None:
    """Exit 130 skips Python's finalization (seconds after a spatial run) only where nothing is cut.

    The ``atexit`` handlers run either way; a thread that is not a daemon is waited for (Python's
    own exit), so its output is there.
    """
    import subprocess

    ran = subprocess.run(
        [sys.executable, "-c", SCRIPT, case], capture_output=True, text=True, timeout=60, check=False
    )
    assert ran.returncode == 130, ran.stderr
    lines = ran.stdout.splitlines()
    assert lines[0] == "working"
    assert "atexit ran" in lines
    assert ("thread done" in lines) == (case == "thread")
    assert ("finalized" in lines) == (case == "thread")  # skipped: the process ended at once
    assert "Traceback" not in ran.stderr


def test_the_quick_exit_is_only_for_the_console_script(monkeypatch: pytest.MonkeyPatch) -> None:
    """Called from elsewhere (a test, a program), ``main`` raises ``SystemExit`` as before."""
    fake = types.ModuleType("uvms.cli")

    def app() -> None:
        raise SystemExit(130)

    fake.app = app  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "uvms.cli", fake)
    with pytest.raises(SystemExit) as stop:
        _console.main()
    assert stop.value.code == 130


def test_a_too_small_memory_limit_is_one_line_before_any_work() -> None:
    """``ulimit -v`` under the minimum: one line naming the limit and the setting, exit 1, no import.

    Below it Numba, LLVM or pyarrow fail to load or abort from C++ (``std::bad_alloc``, exit 134),
    which no line of ours can follow; ``UVMS_MIN_ADDRESS_SPACE=0`` lets the command try anyway.
    """
    import os
    import resource
    import subprocess

    limit = 400 * 2**20

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    script = "import sys; from uvms._console import main; sys.argv = ['uvms', '--version']; main()"
    env = {k: v for k, v in os.environ.items() if k != "UVMS_MIN_ADDRESS_SPACE"}
    ran = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, preexec_fn=cap, env=env, check=False
    )
    assert ran.returncode == 1, ran.stderr
    assert ran.stderr.splitlines() == [
        "error: the address-space limit (ulimit -v) is 400 MB, under the 1300 MB that uvms needs to load "
        "and run Numba, LLVM, OpenBLAS and pyarrow (below it they abort, crash or hang without a word); "
        "raise it, or set UVMS_MIN_ADDRESS_SPACE (MB) to try anyway"
    ]
    bad = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, preexec_fn=cap,
        env={**env, "UVMS_MIN_ADDRESS_SPACE": "lots"}, check=False,
    )  # fmt: skip
    assert bad.returncode == 1
    assert "UVMS_MIN_ADDRESS_SPACE = 'lots': must be a number of MB" in bad.stderr
    assert _console._address_space_problem() is None  # this test's own process: no limit


LANDS = """
import ctypes, signal, sys, time, types
fake = types.ModuleType("uvms.cli")
def app():
    if sys.argv[1] == "callback":  # where C calls back into Python (llvmlite's cache notice)
        ctypes.CFUNCTYPE(None)(lambda: signal.raise_signal(signal.SIGINT))()
    else:  # a descriptor's __set_name__ while a class is made (numba's types)
        class Descriptor:
            def __set_name__(self, owner, name):
                signal.raise_signal(signal.SIGINT)
        class Made:
            field = Descriptor()
    print("went on", flush=True)
    for _ in range(500):  # the Ctrl-C, asked again, lands here
        time.sleep(0.01)
    print("finished", flush=True)
fake.app = app
sys.modules["uvms.cli"] = fake
from uvms._console import main
main()
"""


@pytest.mark.parametrize("where", ["callback", "__set_name__"])
def test_a_ctrl_c_where_python_cannot_raise_it_comes_again_and_is_one_line(where: str) -> None:
    """A Ctrl-C in a ``ctypes`` callback or a ``__set_name__``: one line and exit 130, not lost.

    Raised in the callback, Python swallows it (``Exception ignored on calling ctypes callback
    function``) and the command goes on to the end; raised in ``__set_name__``, Python 3.11 makes
    it ``RuntimeError: Error calling __set_name__`` (both seen in CI, as a sweep loaded numba).
    """
    import subprocess

    ran = subprocess.run(
        [sys.executable, "-c", LANDS, where], capture_output=True, text=True, timeout=60, check=False
    )
    assert ran.stdout.splitlines() == ["went on"], ran.stdout + ran.stderr
    assert ran.returncode == 130, ran.stderr
    assert ran.stderr == _console.BEFORE


def test_a_ctrl_c_that_a_library_wrapped_in_its_own_error_is_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    fake = types.ModuleType("uvms.cli")

    def app() -> None:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise RuntimeError("Error calling __set_name__") from exc

    fake.app = app  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "uvms.cli", fake)
    with pytest.raises(SystemExit) as stop:
        _console.main()
    assert stop.value.code == 130
    assert capsys.readouterr().err == _console.WRAPPED


def test_an_error_of_its_own_is_not_taken_for_a_ctrl_c(monkeypatch: pytest.MonkeyPatch) -> None:
    fake = types.ModuleType("uvms.cli")

    def app() -> None:
        raise RuntimeError("not a Ctrl-C")

    fake.app = app  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "uvms.cli", fake)
    with pytest.raises(RuntimeError, match="not a Ctrl-C"):
        _console.main()
