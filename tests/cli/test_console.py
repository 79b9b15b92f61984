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
