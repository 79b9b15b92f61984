"""The fault suite: a lean part in every test run, the whole with ``make faults`` (``UVMS_FAULTS=all``).

Cases marked ``faults`` are left out of the default run (they start many processes); the table of
every fault tried is printed at the end of a run that tried any.
"""

from __future__ import annotations

import os
import time
import warnings
from collections.abc import Iterator

import pytest

from tests.faults.framework import RESULTS, table
from uvms.controllers import GainWarning

_STARTED: list[float] = []


def pytest_sessionstart(session: pytest.Session) -> None:
    _STARTED.append(time.monotonic())


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if os.environ.get("UVMS_FAULTS") == "all":
        return
    left = [item for item in items if item.get_closest_marker("faults") is not None]
    if left:
        config.hook.pytest_deselected(items=left)
        items[:] = [item for item in items if item.get_closest_marker("faults") is None]


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    if not RESULTS:
        return
    terminalreporter.section("faults tried")
    for line in table(RESULTS):
        terminalreporter.write_line(line)
    if _STARTED:
        terminalreporter.write_line(f"wall time: {time.monotonic() - _STARTED[0]:.0f} s")


@pytest.fixture(autouse=True)
def _paper_gamma() -> Iterator[None]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        yield
