"""Guards before work: a run whose log would not fit the memory budget is refused before allocating."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.scenario import paper
from uvms.simulation import kernel as SK
from uvms.simulation.budget import MemoryBudgetError, check_memory, format_bytes, memory_budget
from uvms.simulation.closed_loop import simulate
from uvms.simulation.passive import release


@pytest.mark.parametrize(
    ("text", "expected"), [("1234", 1234), ("512MiB", 512 * 2**20), ("2 GiB", 2 * 2**30), ("1.5KB", 1500)]
)
def test_the_budget_setting_reads_bytes_and_units(
    monkeypatch: pytest.MonkeyPatch, text: str, expected: int
) -> None:
    monkeypatch.setenv("UVMS_MEMORY_BUDGET", text)
    assert memory_budget() == expected


def test_a_malformed_budget_names_the_setting(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("UVMS_MEMORY_BUDGET", "lots")
    with pytest.raises(ValueError, match=r"UVMS_MEMORY_BUDGET = 'lots'"):
        memory_budget()


def test_the_default_budget_is_half_the_available_memory(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("UVMS_MEMORY_BUDGET", raising=False)
    monkeypatch.setattr("uvms.simulation.budget.available_memory", lambda: 10 * 2**30)
    assert memory_budget() == 5 * 2**30
    check_memory(5 * 2**30, "exactly the budget", "-")
    with pytest.raises(MemoryBudgetError, match="half the available"):
        check_memory(5 * 2**30 + 1, "one byte more", "-")


def test_a_run_whose_log_exceeds_the_budget_is_refused_with_the_estimate(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("UVMS_MEMORY_BUDGET", "1MiB")
    scenario = paper(duration=100.0)  # 10,000 log rows at 100 Hz
    # the one kernel's log rows (no planar copy any more)
    estimate = format_bytes(10_000 * SK.LOG.itemsize)
    with pytest.raises(MemoryBudgetError, match=rf"10,000 rows .* would need {estimate}, .*log_period"):
        simulate(scenario, "csmc")
    with pytest.raises(MemoryBudgetError, match="the log of 100,001 rows"):
        release(duration=1000.0, dt=1e-3, log_dt=0.01)


def test_the_cli_refuses_an_absurd_duration_in_one_line() -> None:
    result = CliRunner().invoke(app, ["simulate", "--duration", "1e9", "--quiet"])
    assert result.exit_code == 1
    assert "Traceback" not in result.output
    assert result.output.count("error:") == 1
    assert "93.9 TiB" in result.output  # 1e11 rows of the one kernel's 1,032 bytes
