"""What every run's result gives the layers above: one protocol, whatever loop computed it.

The planar :class:`~uvms.simulation.closed_loop.Result` and the general
:class:`~uvms.simulation.spatial.SpatialResult` each implement these few accessors; the
comparison (:mod:`uvms.comparison`), the store (:mod:`uvms.io`) and the commands read a run only
through them, by one code path.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    import pandas as pd


class ScenarioLike(Protocol):
    """What a result's scenario gives its readers: its plain form."""

    def to_dict(self) -> dict[str, Any]: ...  # noqa: D102


class RunResult(Protocol):
    """One run's result.

    ``measures()`` holds the metrics by the union names (``rms``, ``rms_x`` ..., ``iae_x`` ...,
    ``thrust_energy`` ...; docs/metrics.md), each where the machine has the quantity;
    ``log_frame()`` the decimated log by the one log schema (:data:`uvms.simulation.log.SCHEMA`);
    ``description()`` everything about the run but its log, as ``run.json`` holds it (the store
    adds the package versions).
    """

    @property
    def label(self) -> str: ...  # noqa: D102
    @property
    def controller(self) -> str: ...  # noqa: D102
    @property
    def observer(self) -> str: ...  # noqa: D102
    @property
    def seed(self) -> int: ...  # noqa: D102
    @property
    def completed(self) -> bool: ...  # noqa: D102
    @property
    def t_end(self) -> float: ...  # noqa: D102
    @property
    def scenario(self) -> Any: ...  # noqa: D102
    @property
    def log(self) -> Any: ...  # noqa: D102  (its rows: len(log))

    def measures(self) -> dict[str, Any]: ...  # noqa: D102
    def log_frame(self) -> pd.DataFrame: ...  # noqa: D102
    def description(self) -> dict[str, Any]: ...  # noqa: D102
