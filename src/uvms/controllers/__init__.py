"""The controller registry.

Adding a controller is one file plus one entry here. The file holds its ``KEY``, its gains
dataclass with ``pack()`` (each gain described once with its rule and text, :mod:`uvms.fields`)
as ``GAINS``, its compiled ``surface(g, e, ė) -> (s, a, ∂s/∂ė)`` and, for a law with state or
one outside the sliding family's shape, its compiled ``step(g, x, a) -> (s, u, ∂s/∂ė, x')`` on
the axis' :class:`~uvms.controllers.base.AxisView` ``a``, with its ``OUTPUT`` (a task acceleration,
the default, or a task force) and ``RESTORING`` (see :mod:`uvms.controllers.base`); the entry is
its module in :data:`CONTROLLERS`.
Everything else follows from the registry: the scenario file's ``[gains.KEY]`` tables, the
labels, and the kernel's dispatch :func:`law` and :func:`surface` (written out by ``python -m
uvms.controllers.generate``; a test fails until it is). The contract test
(``tests/controllers/test_contract.py``) runs every registered controller. ``ctc``,
``stsmc`` and ``pid`` were added this way: ``git log -p -- src/uvms/controllers`` shows it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from uvms.controllers import csmc, ctc, nftsmc, ntsmc, pid, stsmc
from uvms.controllers.base import STATE_SLOTS, AxisView, GainWarning, declared_output, sat, sig
from uvms.controllers.csmc import CSMCGains
from uvms.controllers.ctc import CTCGains
from uvms.controllers.nftsmc import NFTSMCGains
from uvms.controllers.ntsmc import NTSMCGains
from uvms.controllers.pid import PIDGains

__all__ = [
    "CONTROLLERS",
    "REGISTRY",
    "STATE_SLOTS",
    "AxisView",
    "CSMCGains",
    "CTCGains",
    "ControllerSpec",
    "GainWarning",
    "NFTSMCGains",
    "NTSMCGains",
    "PIDGains",
    "controller_spec",
    "law",
    "sat",
    "sig",
    "surface",
]


@dataclass(frozen=True)
class ControllerSpec:
    """One registered controller: its short key, its gains type, its kernel index, its compiled law."""

    key: str
    gains: type
    index: int
    surface: Any
    """The controller's own compiled ``surface`` function (what :func:`surface` dispatches to)."""
    step: Any = None
    """Its own compiled ``step`` (what :func:`law` dispatches to), or None: the sliding family's
    :func:`~uvms.controllers.base.sliding` of its surface."""
    output: int = 0
    """What its law's ``u`` is: :data:`~uvms.controllers.base.ACCELERATION` or ``FORCE`` (its ``OUTPUT``)."""
    restoring: bool = False
    """Whether its law reads ``r̂_μ``, which the kernel then computes (its ``RESTORING``)."""


CONTROLLERS = (csmc, ntsmc, nftsmc, ctc, stsmc, pid)
"""The registered controllers' modules; a controller's kernel index is its place here."""

REGISTRY: dict[str, ControllerSpec] = {
    m.KEY: ControllerSpec(m.KEY, m.GAINS, index, m.surface, getattr(m, "step", None), *declared_output(m))
    for index, m in enumerate(CONTROLLERS)
}
"""Controller key → :class:`ControllerSpec`, in the order of :data:`CONTROLLERS`."""

from uvms.controllers._dispatch import law, surface  # noqa: E402 - it imports the modules above


def controller_spec(key: str) -> ControllerSpec:
    """The registered controller ``key``, or a ``ValueError`` listing the known ones."""
    try:
        return REGISTRY[key]
    except KeyError:
        raise ValueError(f"unknown controller {key!r}; known: {', '.join(REGISTRY)}") from None
