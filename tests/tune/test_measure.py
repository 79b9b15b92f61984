"""A study's runs go through the one loop's batch, and each measures what ``simulate`` measures alone."""

from __future__ import annotations

import math
import warnings

from uvms.controllers import CSMCGains, GainWarning, NFTSMCGains
from uvms.controllers.base import by_name
from uvms.observers import DOGains
from uvms.scenario import paper
from uvms.simulation.closed_loop import simulate
from uvms.tune.measure import Trial, general_run, outcomes


def test_each_paper_run_of_the_batch_measures_what_the_paper_face_measures() -> None:
    """A trial by name on the paper's general scenario is the planar face's run of the gains objects."""
    planar = paper(duration=0.3)
    cases = [
        (("csmc", CSMCGains(K=3.0, lam=(0.5, 2.0)), None), 11),
        (("nftsmc+do", NFTSMCGains(Phi=0.1), DOGains(Gamma=(120.0, 300.0))), 11),
        (("csmc", CSMCGains(), None), 12),
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        trials = [(Trial(lab, by_name(g), o and by_name(o)), s) for (lab, g, o), s in cases]
        done = outcomes([general_run(planar.to_general(), trial, seed) for trial, seed in trials])
        alone = [simulate(planar, lab, seed=s, gains=g, observer_gains=o) for (lab, g, o), s in cases]
    for outcome, result in zip(done, alone, strict=True):
        m = result.metrics  # the one Metrics, bit for bit: the same kernel on the same inputs
        assert outcome.completed is True
        assert outcome.t_end == result.t_end
        assert outcome.measures == {
            "rms": math.hypot(*m.rms_axes),
            "rms_x": m.rms_axes[0],
            "rms_y": m.rms_axes[1],
            "control_energy": m.control_energy,
            "hf_share": m.hf_share,
            "chattering": m.chattering,
        }  # no thrusters, no third axis: no thrust energy, saturation share or rms_z
    assert done[0].measures != done[2].measures  # another seed, another run


def test_a_diverged_run_is_marked_and_the_others_are_not() -> None:
    bounded = paper(duration=0.3, divergence_bound=1e-6).to_general()
    trial = Trial("csmc", {}, None)
    base = paper(duration=0.3).to_general()
    first, second = outcomes([general_run(bounded, trial, 1), general_run(base, trial, 1)])
    assert first.completed is False
    assert first.t_end < 0.3
    assert second.completed is True
