"""What a general file leaves out is what a run from Python leaves out: its machine's defaults.

``uvms compare --model NAME`` runs the file ``uvms scenario new --model NAME`` writes, which
leaves every gain at its default out; :func:`uvms.comparison.compare` given no gains takes the
machine's (:mod:`uvms.simulation.defaults`: the paper's on ``paper-planar``). The two must be one
run, on every machine: the paper's machine is the one whose defaults differ from the general ones.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from uvms.cli._source import model_config
from uvms.comparison import compare
from uvms.simulation.defaults import machine_defaults
from uvms.simulation.general import default_gains

LABELS = ["csmc", "stsmc", "nftsmc+do"]


@pytest.mark.parametrize("model", ["paper-planar", "alpha5-fixed", "bluerov2-heavy-alpha"])
def test_the_file_of_a_machine_runs_what_python_runs_without_gains(model: str) -> None:
    config = model_config(model)
    scenario = config.scenario.replace(duration=1.0)
    machine = machine_defaults(scenario.spec().name)
    m = scenario.task_dim
    for key, gains in config.gains.items():  # each gain the machine has a default of is it
        for name, value in default_gains(key, m, machine).items():
            assert np.allclose(gains[name], value), (key, name)
    assert config.observer_gamma == tuple(machine.observer_gamma[:m])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from_file = compare(
            scenario,
            LABELS,
            seed=2,
            gains={key: dict(g) for key, g in config.gains.items()},
            observer_gamma=config.observer_gamma,
            observer_gain=config.observer_gain,
        )
        from_python = compare(scenario, LABELS, seed=2)
    for a, b in zip(from_file.results, from_python.results, strict=True):
        assert np.array_equal(a.log, b.log), a.label


def test_the_papers_machine_has_the_papers_observer_in_its_file() -> None:
    """Γ = 200 kg/s per axis, the diagonal form: Table 1's observer, not the vehicle's (1, 15) kg/s."""
    config = model_config("paper-planar")
    assert config.observer_gain == "diagonal"
    assert config.observer_gamma == (200.0, 200.0)
    assert dict(config.gains["csmc"])["lam"] == 1.0  # the paper's λ, where the vehicle's is 2
