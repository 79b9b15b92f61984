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
from uvms.metrics import PAPER_METRICS
from uvms.paper import TABLE1
from uvms.scenario import Scenario
from uvms.simulation.closed_loop import parse_label

if TYPE_CHECKING:
    from uvms.observers import DOGains
    from uvms.scenario import SpatialScenario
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


@dataclass(frozen=True)
class Loop:
    """How the labels of one scenario type are resolved: each then runs on the one loop.

    Attributes
    ----------
    labels
        The labels :func:`compare` runs when given none (:func:`default_labels` of its kind).
    resolve
        ``resolve(scenario, label, seed=, gains=, **observer)``: the checked general run
        (:class:`~uvms.simulation.spatial.SpatialRun`; raises ``ValueError`` naming the setting),
        ``gains`` the controller's (or None), run by :func:`~uvms.simulation.spatial.run_spatial`.
    observer
        The observer settings the loop takes (keyword names of :func:`compare`).
    reference
        Published numbers by label, shown beside the rows as ``paper_<metric>``.
    table
        The name of the comparison's file (``table1.json``, ``spatial.json``; :mod:`uvms.io`).
    metrics
        The metrics of :data:`ROW_KEYS` its rows hold (:data:`uvms.metrics.PAPER_METRICS` on the
        paper's scenario); None: every one its runs measured.
    """

    labels: tuple[str, ...]
    resolve: Callable[..., Any]
    observer: tuple[str, ...]
    reference: Mapping[str, Mapping[str, float]]
    table: str
    metrics: tuple[str, ...] | None = None


def _resolve_planar(
    scenario: Scenario, label: str, *, seed: int, gains: Any, observer_gains: DOGains | None = None
) -> Any:
    from uvms.simulation.closed_loop import resolve
    from uvms.simulation.one_loop import spatial_run

    observer = parse_label(label)[1]
    return spatial_run(
        resolve(
            scenario,
            label,
            seed=seed,
            gains=gains,
            observer_gains=observer_gains if observer == "do" else None,
        )
    )


def _resolve_general(
    scenario: SpatialScenario,
    label: str,
    *,
    seed: int,
    gains: Any,
    observer_gamma: float | Sequence[float] | None = None,
    observer_gain: str | None = None,
    observer_gains: Mapping[str, Mapping[str, Any]] | None = None,
) -> Any:
    from uvms.simulation.spatial import resolve_spatial

    observer = parse_label(label)[1]
    return resolve_spatial(
        scenario,
        label,
        seed=seed,
        gains=gains,
        observer_gamma=observer_gamma if observer == "do" else None,
        observer_gain=observer_gain,
        observer_gains=(observer_gains or {}).get(observer) if observer != "do" else None,
    )


def _loops() -> dict[type, Loop]:
    from uvms.scenario import SpatialScenario

    return {
        Scenario: Loop(
            default_labels("paper"),
            _resolve_planar,
            ("observer_gains",),
            TABLE1,
            "table1.json",
            PAPER_METRICS,
        ),
        SpatialScenario: Loop(
            default_labels("spatial"),
            _resolve_general,
            ("observer_gamma", "observer_gain", "observer_gains"),
            {},
            "spatial.json",
        ),
    }


def loop_of(scenario: Any) -> Loop:
    """The :class:`Loop` of ``scenario``'s type; ``ValueError`` for an object that is no scenario."""
    loops = _loops()
    for kind in type(scenario).__mro__:
        if kind in loops:
            return loops[kind]
    raise ValueError(
        f"scenario = a {type(scenario).__name__}: must be a scenario ({', '.join(k.__name__ for k in loops)})"
    )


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
            shown = ROW_KEYS if loop.metrics is None else [k for k in ROW_KEYS if k in loop.metrics]
            row: dict[str, Any] = {"label": r.label, "controller": r.controller, "observer": r.observer}
            row.update({key: measures[key] for key in shown if key in measures})
            row["seed"] = r.seed
            row["completed"] = r.completed
            reference = loop.reference.get(r.label, {})
            row.update({f"paper_{k}": v for k, v in reference.items()})
            rows.append(row)
        return rows


def compare(
    scenario: Scenario | SpatialScenario,
    labels: Sequence[str] | None = None,
    *,
    seed: int = 0,
    gains: Mapping[str, Any] | None = None,
    progress: Callable[[str], None] | None = None,
    finished: Callable[[Result], None] | None = None,
    observer_gains: DOGains | Mapping[str, Mapping[str, Any]] | None = None,
    observer_gamma: float | Sequence[float] | None = None,
    observer_gain: str | None = None,
) -> Comparison:
    """Run each label on ``scenario`` with ``seed``; ``gains`` maps a controller key to its gains.

    ``labels``: default the scenario's (:func:`default_labels`: Table 1's labels on the planar
    scenario, every controller and ``nftsmc+do`` on a general one). The observer's settings are
    the scenario's kind's, for the labels with the observer: ``observer_gains`` (``DOGains``) on
    the planar scenario; ``observer_gamma`` (its Γ) and ``observer_gain`` (its form,
    :func:`~uvms.simulation.spatial.resolve_spatial`) on a general one, and ``observer_gains``
    there the other observers' settings by key and name (``{"eso": {"omega": 30.0}}``). A setting
    the scenario's kind has not is a ``ValueError`` naming it.

    All labels are resolved (checked) before the first run. After each run, ``finished(result)``
    (e.g. to store it at once) then ``progress(label)`` are called. On Ctrl-C the
    :class:`~uvms.errors.SimulationInterrupted` carries the finished runs (``finished``) as well
    as the interrupted one's partial result.
    """
    loop = loop_of(scenario)
    labels = loop.labels if labels is None else labels
    if not labels:
        raise ValueError("labels: give at least one label to compare")
    given = {
        name: value
        for name, value in (
            ("observer_gains", observer_gains),
            ("observer_gamma", observer_gamma),
            ("observer_gain", observer_gain),
        )
        if value is not None
    }
    for name in given:
        if name not in loop.observer:
            raise ValueError(
                f"{name}: not a setting of a {type(scenario).__name__}'s observer (it takes "
                f"{', '.join(loop.observer)})"
            )
    gains = gains or {}
    runs = [
        loop.resolve(scenario, label, seed=seed, gains=gains.get(parse_label(label)[0]), **given)
        for label in labels
    ]
    from uvms.simulation.spatial import run_spatial

    results: list[Result] = []
    for run in runs:
        try:
            result = run_spatial(run)
        except SimulationInterrupted as exc:
            exc.finished = tuple(results)  # what had finished is kept
            raise
        results.append(result)
        if finished is not None:
            finished(result)
        if progress is not None:
            progress(result.label)
    return Comparison(tuple(results))


SpatialComparison = Comparison
"""The comparison of a general scenario: the one :class:`Comparison` (the old name stays)."""


def compare_spatial(
    scenario: SpatialScenario,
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
