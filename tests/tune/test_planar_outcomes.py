"""The batch of resolved runs gives each run exactly what ``simulate`` gives it alone."""

from __future__ import annotations

import warnings

from uvms.controllers import CSMCGains, GainWarning, NFTSMCGains
from uvms.observers import DOGains
from uvms.scenario import paper
from uvms.simulation.closed_loop import resolve, simulate
from uvms.tune.measure import planar_outcomes


def test_each_run_of_a_batch_is_the_run_simulate_makes() -> None:
    scenario = paper(duration=0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        cases = [
            ("csmc", CSMCGains(K=3.0, lam=(0.5, 2.0)), None, 11),
            ("nftsmc+do", NFTSMCGains(Phi=0.1), DOGains(Gamma=(120.0, 300.0)), 11),
            ("csmc", CSMCGains(), None, 12),
        ]
        runs = [resolve(scenario, label, seed=s, gains=g, observer_gains=o) for label, g, o, s in cases]
        outcomes = planar_outcomes(runs)
        alone = [simulate(scenario, label, seed=s, gains=g, observer_gains=o) for label, g, o, s in cases]
    for outcome, result in zip(outcomes, alone, strict=True):
        assert outcome.completed is True
        assert outcome.metrics == result.metrics  # bit for bit: the same kernel on the same inputs
        assert outcome.t_end == result.t_end
    assert outcomes[0].metrics != outcomes[2].metrics  # another seed, another run


def test_a_diverged_run_is_marked_and_the_others_are_not() -> None:
    bounded = paper(duration=0.3).replace(divergence_bound=1e-6)
    runs = [resolve(bounded, "csmc", seed=1), resolve(paper(duration=0.3), "csmc", seed=1)]
    first, second = planar_outcomes(runs)
    assert first.completed is False
    assert first.t_end < 0.3
    assert second.completed is True
