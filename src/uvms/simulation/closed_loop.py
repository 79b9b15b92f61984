"""Run a controller (and observer) against a scenario: ``simulate(scenario, "nftsmc+do", seed=0)``.

One face for every scenario: a general one runs by :func:`~uvms.simulation.general.simulate_general`;
a planar one resolves the label and the planar gains, which the general face then resolves on the
converted scenario (:mod:`uvms.simulation.one_loop`) and runs on the one closed loop, the general
kernel on ``paper-planar`` (its paper run is the C yardstick's bit for bit,
``tests/simulation/test_yardstick.py``): every scenario's run gives the one
:class:`~uvms.simulation.result.Result`, its measures the one :class:`uvms.metrics.Metrics`. The general face
takes its defaults from the machine (:mod:`uvms.simulation.defaults`), so on ``paper-planar`` it
runs the planar face's run without being given the paper's gains.

**Seeds.** A run's seed ``s`` makes ``SeedSequence(s)``, whose first child draws the nominal
model ``params.perturbed(uncertainty)`` and whose second seeds the sensor noise. The same seed thus
gives every controller the same model error and the same noise: a fair comparison. A run is
repeatable bit for bit from its seed.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms.controllers import controller_spec
from uvms.observers import observer_gains_type, observer_spec
from uvms.params import UncertaintyWeights, UVMSParams
from uvms.rng import seed_state
from uvms.scenario import GeneralScenario, Scenario
from uvms.simulation.labels import make_label as make_label  # re-exported: the public names stay
from uvms.simulation.labels import parse_label as parse_label
from uvms.simulation.result import Result

Array = npt.NDArray[np.float64]
PAPER_LABELS = ("csmc", "ntsmc", "nftsmc+do")
"""The paper's comparison: CSMC, NTSMC, and the proposed NFTSMC with the disturbance observer."""


@dataclass(frozen=True)
class RunSpec:
    """A fully resolved run: what :func:`simulate` packs for the kernel."""

    scenario: Scenario
    controller: str
    observer: str
    gains: Any
    observer_gains: Any
    seed: int

    @property
    def label(self) -> str:
        """``controller`` or ``controller+observer``."""
        return make_label(self.controller, self.observer)


def resolve(
    scenario: Scenario,
    label: str,
    *,
    seed: int = 0,
    gains: Any | None = None,
    observer_gains: Any = None,
) -> RunSpec:
    """Check the label, the gains and the seed, and fill in the defaults."""
    if not isinstance(scenario, Scenario):
        raise ValueError(
            f"scenario = a {type(scenario).__name__}: must be a Scenario (the planar one; "
            "uvms.simulate also takes a GeneralScenario)"
        )
    controller, observer = parse_label(label)
    spec = controller_spec(controller)
    gains = spec.gains() if gains is None else gains
    if not isinstance(gains, spec.gains):
        raise ValueError(f"gains = {gains!r}: controller {controller!r} takes {spec.gains.__name__}")
    obs_type = observer_gains_type(observer)
    resolved: Any = None
    if obs_type is None:
        if observer_gains is not None:
            raise ValueError(f"observer_gains given for a label without an observer ({label!r})")
    else:
        resolved = obs_type() if observer_gains is None else observer_gains
        if not isinstance(resolved, obs_type):
            raise ValueError(
                f"observer_gains = {resolved!r}: observer {observer!r} takes {obs_type.__name__}"
            )
    module = observer_spec(observer).module
    if resolved is not None and hasattr(module, "check_settings"):  # a rule that needs T_c, now
        values = {f.name: getattr(resolved, f.name) for f in dataclasses.fields(resolved)}
        module.check_settings(values, 2, scenario.control_period, "observer_gains")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed = {seed!r}: must be an integer >= 0")
    return RunSpec(scenario, controller, observer, gains, resolved, int(seed))


def nominal_params(scenario: Scenario, seed: int) -> UVMSParams:
    """The controller's model for ``seed``: the plant's parameters perturbed by the uncertainty.

    By the scenario's ``uncertainty_model`` (``uniform`` when absent) and ``uncertainty_weights``.
    """
    model_seq, _ = np.random.SeedSequence(seed).spawn(2)
    return scenario.params.perturbed(
        scenario.uncertainty,
        rng=np.random.default_rng(model_seq),
        model=scenario.uncertainty_model or "uniform",
        weights=None
        if scenario.uncertainty_weights is None
        else UncertaintyWeights(*scenario.uncertainty_weights),
    )


def noise_state(seed: int) -> npt.NDArray[np.uint64]:
    """The generator state of the sensor noise for ``seed``."""
    _, noise_seq = np.random.SeedSequence(seed).spawn(2)
    return seed_state(noise_seq)


def simulate(
    scenario: Scenario | GeneralScenario,
    label: str = "nftsmc+do",
    *,
    seed: int = 0,
    gains: Any | None = None,
    observer_gains: Any = None,
    **general: Any,
) -> Any:
    """Simulate ``label`` (e.g. ``"csmc"``, ``"nftsmc+do"``) on ``scenario`` with ``seed``: the one face.

    A general scenario runs as :func:`~uvms.simulation.general.simulate_general` runs it (``gains``
    a mapping of gain names, and its other keywords ``general``); a planar :class:`Scenario` is
    converted once (:meth:`~uvms.scenario.Scenario.to_general`), its gains objects
    (``CSMCGains``..., :class:`~uvms.observers.DOGains`) turned into the general arguments
    (:func:`~uvms.simulation.one_loop.general_arguments`), and the run resolved and run by the
    general face (:func:`run_spec`): on ``paper-planar`` the two give the same run bit for bit,
    the same :class:`~uvms.simulation.result.Result` (whose ``scenario`` is the planar one given).

    Raises :class:`~uvms.errors.SimulationDiverged` (carrying the partial result) if the
    state leaves the scenario's bounds, and :class:`~uvms.errors.SimulationInterrupted` (a
    ``KeyboardInterrupt``, carrying the partial result too) within about a millisecond of Ctrl-C.
    """
    from uvms.simulation.general import run_general

    return run_general(
        resolve_run(scenario, label, seed=seed, gains=gains, observer_gains=observer_gains, **general)
    )


def resolve_run(
    scenario: Scenario | GeneralScenario,
    label: str,
    *,
    seed: int = 0,
    gains: Any | None = None,
    observer_gains: Any = None,
    **general: Any,
) -> Any:
    """The general run (:class:`~uvms.simulation.general.GeneralRun`) :func:`simulate` runs, resolved.

    A general scenario's by :func:`~uvms.simulation.general.resolve_general`, a planar one's by
    :func:`resolve` and :func:`~uvms.simulation.one_loop.general_run_of`.
    """
    if isinstance(scenario, GeneralScenario):
        from uvms.simulation.general import resolve_general

        if not (
            observer_gains is None
            or isinstance(observer_gains, Mapping)
            or dataclasses.is_dataclass(observer_gains)
        ):
            raise ValueError(
                f"observer_gains = {observer_gains!r}: a general scenario takes the observer's settings "
                "by name, one number or task_dim per axis ({'Gamma': 150.0}; "
                "uvms.simulation.general.resolve_general), or its gains object (DOGains(...))"
            )
        return resolve_general(
            scenario, label, seed=seed, gains=gains, observer_gains=observer_gains, **general
        )
    from uvms.simulation.one_loop import general_run_of

    return general_run_of(_resolve_planar(scenario, label, seed, gains, observer_gains, general))


def _resolve_planar(
    scenario: Scenario,
    label: str,
    seed: int,
    gains: Any | None,
    observer_gains: Any,
    general: dict[str, Any],
) -> RunSpec:
    if general:
        raise ValueError(
            f"{next(iter(general))}: not a setting of a planar Scenario's run (it takes gains and "
            "observer_gains)"
        )
    return resolve(scenario, label, seed=seed, gains=gains, observer_gains=observer_gains)


def run_spec(spec: RunSpec) -> Result:
    """Simulate a resolved run through the one loop: the one :class:`~uvms.simulation.result.Result`.

    The run mapped by :func:`uvms.simulation.one_loop.general_run_of` (the scenario by
    :meth:`~uvms.scenario.Scenario.to_general`, kept as the run's ``source``) and run by
    :func:`~uvms.simulation.general.run_general`: on ``paper-planar`` the general kernel runs the
    planar kernel's run bit for bit, every setting included (docs/one-loop.md). Raises as
    :func:`simulate` says.
    """
    from uvms.simulation.general import run_general
    from uvms.simulation.one_loop import general_run_of

    return run_general(general_run_of(spec))
