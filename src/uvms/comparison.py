"""One comparison: every label of a scenario on one seed, for any machine.

Every label runs with the same seed, so with the same nominal-model error and the same noise. How
a label is resolved and run comes from the scenario's type (:data:`LOOPS`, the one place); the
rows (:meth:`Comparison.rows`) are read from the results' accessors
(:class:`uvms.simulation.result.Result`) by one code path.

A row holds ``label``, ``controller``, ``observer``, every metric of :data:`ROW_KEYS` that the
run measured (the machine has the quantity: ``thrust_energy`` ``∫ Σ T_i² dt`` [N² s] only with
thrusters, ``max_roll_pitch_deg`` on a free base, ``rms_z`` on a task with a z axis, the per-axis
``iae_x`` ... everywhere; docs/metrics.md), ``seed``, ``completed``, and the published numbers of
the scenario's reference as ``paper_<metric>`` (the paper's Table 1 beside its own planar
scenario). ``rms`` is the RMS of the norm of the task's position error [m] on every machine.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from uvms.errors import SimulationInterrupted
from uvms.paper import TABLE1
from uvms.scenario import Scenario
from uvms.simulation.closed_loop import parse_label

if TYPE_CHECKING:
    from uvms.scenario import GeneralScenario
    from uvms.simulation.result import Result

PROPOSED = "nftsmc+do"
"""The paper's proposed controller: NFTSMC with the disturbance observer."""


def default_labels(kind: str) -> tuple[str, ...]:
    """The labels a comparison of scenario kind ``kind`` runs when given none (``compare``, ``sweep``).

    One rule for both kinds: the labels of the kind's published reference, if it has one, else
    every registered controller alone (:data:`uvms.controllers.REGISTRY`, in its order: the shipped
    ones, then the plug-ins registered so far) with :data:`PROPOSED` after NFTSMC.

    - ``"paper"`` (the paper's planar scenario): its reference is Table 1
      (:data:`uvms.paper.TABLE1`): ``csmc``, ``ntsmc``, ``nftsmc+do``, beside the paper's numbers;
    - ``"spatial"`` (a general scenario, any machine): no reference, so ``csmc``, ``ntsmc``,
      ``nftsmc``, ``nftsmc+do``, ``ctc``, ``stsmc``, ``pid`` and each plug-in.

    Read when asked, so a controller registered (:func:`uvms.controllers.register`) before is in.
    A ``ValueError`` names an unknown kind.
    """
    if kind not in ("paper", "spatial"):
        raise ValueError(f"kind = {kind!r}: must be 'paper' (the paper's planar scenario) or 'spatial'")
    if kind == "paper":
        return tuple(TABLE1)
    from uvms.controllers import REGISTRY

    labels: list[str] = []
    for key in REGISTRY:
        labels.append(key)
        if key == parse_label(PROPOSED)[0]:
            labels.append(PROPOSED)
    return tuple(labels)


def __getattr__(name: str) -> Any:
    """``SPATIAL_LABELS``: the old name of ``default_labels("spatial")``, its value when read."""
    if name == "SPATIAL_LABELS":
        return default_labels("spatial")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


AXES = ("x", "y", "z", "rx", "ry", "rz")
"""The task axes a per-axis metric may have (position, then a pose task's orientation rows)."""

PER_AXIS_KEYS = (
    "rms",
    "l2",
    "max",
    "iae",
    "rms_meas",
    "l2_meas",
    "max_meas",
    "reach_time",
    "settle_time",
    "observer_rms",
)
"""The per-axis metrics of a row (``rms_x``, ...), by the planar metric's name."""

ROW_KEYS = (
    "rms",
    *(f"{name}_{a}" for name in PER_AXIS_KEYS for a in AXES),
    "e_max",
    "rms_orientation_deg",
    "max_orientation_deg",
    "control_energy",
    "peak_tau",
    "hf_share",
    "chattering",
    "tau_rms",
    "force_gap",
    "thrust_energy",
    "saturation_share",
    "saturated",
    "effort_saturation_share",
    "max_roll_pitch_deg",
    "max_posture_deviation_deg",
    "max_joint_speed_ratio",
    "overspeed_share",
    "fastest_joint",
)
"""The metrics a row may hold, in order: the union of the planar and the general loop's rows."""


def follows_paper(scenario: Any) -> bool:
    """Whether ``scenario`` is the paper's protocol: its planar machine with the per-parameter draw.

    The paper's planar :class:`~uvms.scenario.Scenario`, or a general scenario (object or plain
    form) with ``uncertainty_draw = "planar"`` (:meth:`~uvms.scenario.Scenario.to_general`'s, which
    only the paper's machine takes). Its runs sit beside Table 1 (:data:`uvms.paper.TABLE1`), in
    ``table1.json``, and the paper's figures.
    """
    if isinstance(scenario, Scenario):
        return True
    if isinstance(scenario, Mapping):
        return scenario.get("uncertainty_draw") == "planar"
    return getattr(scenario, "uncertainty_draw", None) == "planar"


@dataclass(frozen=True)
class Loop:
    """What a comparison of one protocol shows: every label then runs on the one loop.

    Attributes
    ----------
    labels
        The labels :func:`compare` runs when given none (:func:`default_labels` of its kind).
    reference
        Published numbers by label, shown beside the rows as ``paper_<metric>``.
    table
        The name of the comparison's file (``table1.json``, ``spatial.json``; :mod:`uvms.io`).
    """

    labels: tuple[str, ...]
    reference: Mapping[str, Mapping[str, float]]
    table: str


def loop_of(scenario: Any) -> Loop:
    """The :class:`Loop` of ``scenario``'s protocol (:func:`follows_paper`: the paper's, else the general)."""
    if follows_paper(scenario):
        return Loop(default_labels("paper"), TABLE1, "table1.json")
    return Loop(default_labels("spatial"), {}, "spatial.json")


@dataclass(frozen=True)
class Comparison:
    """The runs of a comparison, in label order (any :class:`~uvms.simulation.result.Result`)."""

    results: tuple[Result, ...]

    def rows(self) -> list[dict[str, Any]]:
        """One row per run: label, controller, observer, its metrics of :data:`ROW_KEYS`, and the rest.

        Then ``seed``, ``completed``, and the scenario's published numbers (``paper_<metric>``)
        where it has them.
        """
        rows = []
        for r in self.results:
            measures = r.measures()
            loop = loop_of(r.scenario)
            row: dict[str, Any] = {"label": r.label, "controller": r.controller, "observer": r.observer}
            row.update({key: measures[key] for key in ROW_KEYS if key in measures})
            row["seed"] = r.seed
            row["completed"] = r.completed
            reference = loop.reference.get(r.label, {})
            row.update({f"paper_{k}": v for k, v in reference.items()})
            rows.append(row)
        return rows


def compare(
    scenario: Scenario | GeneralScenario,
    labels: Sequence[str] | None = None,
    *,
    seed: int = 0,
    gains: Mapping[str, Any] | None = None,
    progress: Callable[[str], None] | None = None,
    finished: Callable[[Result], None] | None = None,
    observer_gains: Any = None,
    observer_gamma: float | Sequence[float] | None = None,
    observer_gain: str | None = None,
) -> Comparison:
    """Run each label on ``scenario`` with ``seed``; ``gains`` maps a controller key to its gains.

    ``scenario``: a general scenario, or the paper's planar one (run as its
    :meth:`~uvms.scenario.Scenario.to_general`). ``labels``: default the scenario's
    (:func:`default_labels`: Table 1's labels on the paper's protocol, :func:`follows_paper`; every
    controller and ``nftsmc+do`` otherwise). ``gains[key]`` is a controller's gains by name or
    its gains object (``CSMCGains(K=3.0)``). ``observer_gains``: the observers' settings by key
    and name (``{"eso": {"omega": 30.0}}``), or one observer's gains object (``DOGains(...)``, the
    settings of the labels with that observer); ``observer_gamma`` (the disturbance observer's Γ)
    and ``observer_gain`` (its form) are the old names of two of ``do``'s settings
    (:func:`~uvms.simulation.general.resolve_general`).

    All labels are resolved (checked) before the first run. After each run, ``finished(result)``
    (e.g. to store it at once) then ``progress(label)`` are called. On Ctrl-C the
    :class:`~uvms.errors.SimulationInterrupted` carries the finished runs (``finished``) as well
    as the interrupted one's partial result.
    """
    from uvms.simulation.general import resolve_general, run_general

    loop = loop_of(scenario)
    labels = loop.labels if labels is None else labels
    if not labels:
        raise ValueError("labels: give at least one label to compare")
    general = scenario.to_general() if isinstance(scenario, Scenario) else scenario
    settings = _observer_settings(observer_gains)
    gains = gains or {}
    runs = []
    for label in labels:
        controller, observer = parse_label(label)
        do = observer == "do"
        runs.append(
            resolve_general(
                general,
                label,
                seed=seed,
                gains=gains.get(controller),
                observer_gamma=observer_gamma if do else None,
                observer_gain=observer_gain if do else None,
                observer_gains=settings.get(observer),
            )
        )
    results: list[Result] = []
    for run in runs:
        try:
            result = run_general(run)
        except SimulationInterrupted as exc:
            exc.finished = tuple(results)  # what had finished is kept
            raise
        results.append(result)
        if finished is not None:
            finished(result)
        if progress is not None:
            progress(result.label)
    return Comparison(tuple(results))


def _observer_settings(observer_gains: Any) -> Mapping[str, Any]:
    """``observer_gains`` by observer key: a mapping as it is, one observer's gains object under its key."""
    if observer_gains is None or isinstance(observer_gains, Mapping):
        return observer_gains or {}
    from uvms.observers import REGISTRY

    for key, entry in REGISTRY.items():
        if entry.gains is not None and isinstance(observer_gains, entry.gains):
            return {key: observer_gains}
    raise ValueError(
        f"observer_gains = a {type(observer_gains).__name__}: must map observer keys to settings "
        f"({', '.join(REGISTRY)}), or be one observer's gains object"
    )


SpatialComparison = Comparison
"""The comparison of a general scenario: the one :class:`Comparison` (the old name stays)."""


def compare_spatial(
    scenario: GeneralScenario,
    labels: Sequence[str] | None = None,
    *,
    seed: int = 0,
    gains: Mapping[str, Mapping[str, Any]] | None = None,
    progress: Callable[[str], None] | None = None,
    observer_gamma: float | Sequence[float] | None = None,
    observer_gain: str | None = None,
) -> Comparison:
    """:func:`compare` on a general scenario (the old name stays; ``labels`` None: :func:`default_labels`)."""
    return compare(
        scenario,
        labels,
        seed=seed,
        gains=gains,
        progress=progress,
        observer_gamma=observer_gamma,
        observer_gain=observer_gain,
    )
