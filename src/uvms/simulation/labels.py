"""Run labels: ``"controller"`` or ``"controller+observer"`` (``"nftsmc+do"``), parsed and made.

One home for both kernels' faces (:mod:`uvms.simulation.closed_loop`, :mod:`uvms.simulation.general`).
"""

from __future__ import annotations

from uvms.controllers import controller_spec
from uvms.observers import observer_gains_type

__all__ = ["make_label", "parse_label"]


def parse_label(label: str) -> tuple[str, str]:
    """``"nftsmc+do"`` → ``("nftsmc", "do")``; ``"csmc"`` → ``("csmc", "none")``. Checked."""
    if not isinstance(label, str) or not label:
        raise ValueError(f"label = {label!r}: must be 'controller' or 'controller+observer'")
    controller, _, observer = label.partition("+")
    controller_spec(controller)
    observer = observer or "none"
    observer_gains_type(observer)
    return controller, observer


def make_label(controller: str, observer: str = "none") -> str:
    """The label of a pair: the controller, then ``+observer`` if any."""
    return controller if observer == "none" else f"{controller}+{observer}"
