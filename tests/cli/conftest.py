"""The every-machine matrix: its slow cells on one machine by default, on all three with ``make matrix``.

``tests/cli/test_every_machine.py``; ``make matrix`` sets ``UVMS_MATRIX=all``.

CI holds 20 minutes on 2 cores; the slow cells of the three machines cost some 100 s compiled, and
the commands they run are the same code for each machine. The default run keeps every fast cell
(``scenario new|show|check``, ``--model``, ``release``, the refusals) on all three machines and the
slow ones (simulate, compare, report, animate, sweep + plot, tune, benchmark) on ``alpha5-fixed``,
the machine with a fixed base and direct actuation that no other test drives through every command.
"""

from __future__ import annotations

import os

import pytest

CI_MACHINE = "alpha5-fixed"
"""The machine whose slow matrix cells run by default."""


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if os.environ.get("UVMS_MATRIX") == "all":
        return

    def left_out(item: pytest.Item) -> bool:
        if "test_every_machine.py" not in item.nodeid or item.get_closest_marker("slow") is None:
            return False
        callspec = getattr(item, "callspec", None)
        machine = callspec.params.get("machine") if callspec is not None else None
        return machine is not None and machine != CI_MACHINE

    left = [item for item in items if left_out(item)]
    if left:
        config.hook.pytest_deselected(items=left)
        items[:] = [item for item in items if not left_out(item)]
