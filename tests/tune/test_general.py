"""Tuning on a general scenario (any machine): the same study, its runs through the general loop.

The outcome is checked against an outside path: the held-out measures in ``tune.json`` must be
those of :func:`uvms.simulation.general.simulate_general` run directly with the recorded gains and
seed, and a resumed study must run only the trials it had not run.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Any

import pytest

import uvms
import uvms.tune.study
from uvms.scenario import spatial
from uvms.simulation.general import simulate_general
from uvms.tune import Budget, BudgetUnmet, TuneSpec, load_tune
from uvms.tune.result import split_gains

DURATION = 2.0
"""Seconds of each run: enough for the helix to load every axis, short enough for a test."""

TINY: dict[str, Any] = {
    "labels": ["csmc", "nftsmc+do", "csmc+eso"],
    "trials": 2,
    "train_seeds": 1,
    "test_seeds": 1,
    "seed": 3,
    "duration": DURATION,
}
PLANT = {"kind": "general", "model": "bluerov2-heavy-alpha", "task_dim": 3}


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("tune-general") / "a"
    return out, uvms.tune(**TINY, scenario=spatial(), out=out)


def _direct(label: str, gains: dict[str, Any], seed: int) -> Any:
    own, theirs = split_gains(gains)  # the observer's settings by name: Γ and its form, or ω_o
    return simulate_general(spatial(duration=DURATION), label, seed=seed, gains=own, observer_gains=theirs)


def test_tune_json_is_what_direct_runs_of_its_gains_give(study: tuple[Path, dict[str, Any]]) -> None:
    out, _ = study
    stored = load_tune(out)  # verified against its checksum record
    assert stored["plant"] == PLANT
    assert stored["observer_gain"] == "diagonal"
    (seed,) = stored["test_seeds"]
    for label, row in stored["labels"].items():
        for entry in (row, row["default"]):
            run = _direct(label, entry["gains"], seed)
            m = run.metrics  # one seed: the mean is the run's own
            assert entry["test_rms"] == math.hypot(*m.rms_axes)  # the norm over x, y, z
            assert entry["test_rms"] == pytest.approx(m.rms, rel=1e-14)
            assert entry["test_rms_z"] == m.rms_axes[2]
            assert entry["thrust_energy"] == m.thrust_energy
            assert entry["saturation_share"] == m.saturation_share
            assert entry["control_energy"] == m.control_energy
            assert entry["hf_share"] == m.hf_share
            assert entry["chattering"] == m.chattering  # per second, the run's own (uvms.metrics)
        # the default row is the general loop's own defaults, not a copy of something else
        assert row["default"]["test_rms"] == math.hypot(
            *simulate_general(spatial(duration=DURATION), label, seed=seed).metrics.rms_axes
        )
    own, theirs = split_gains(stored["labels"]["nftsmc+do"]["gains"])
    assert len(own["K"]) == 3  # one value per task axis
    assert theirs is not None
    assert len(theirs["Gamma"]) == 3
    assert set(theirs) == {"Gamma", "form"}  # the keys outside readers know (uvms benchmark --tuned)
    _, eso = split_gains(stored["labels"]["csmc+eso"]["gains"])
    omega = stored["labels"]["csmc+eso"]["tuned"]["observer.omega"]
    assert eso == {"omega": [omega] * 3}  # the tuned bandwidth, by name, on every axis


def test_a_tried_bandwidth_is_the_one_its_runs_had(study: tuple[Path, dict[str, Any]]) -> None:
    _, result = study
    (seed,) = result["train_seeds"]
    trial = result["labels"]["csmc+eso"]["trials"][1]  # the sampler's, not the base's 20 rad/s
    params = trial["params"]
    assert params["observer.omega"] != 20.0
    assert 2.0 <= params["observer.omega"] <= math.pi / (2 * spatial().control_period)
    gains = {name: value for name, value in params.items() if "." not in name}  # every axis alike
    run = simulate_general(
        spatial(duration=DURATION),
        "csmc+eso",
        seed=seed,
        gains=gains,
        observer_gains={"omega": params["observer.omega"]},
    )
    assert run.run.observer_values["omega"] == (params["observer.omega"],) * 3
    assert trial["rms"] == pytest.approx(math.hypot(*run.metrics.rms_axes), rel=1e-14)


def test_the_observer_gain_keeps_its_ratios_between_axes() -> None:
    spec = TuneSpec(labels=("nftsmc+do",), trials=1, scenario=spatial(duration=1.0))
    space = spec.spaces["nftsmc+do"]
    gamma = next(r for r in space.ranges if r.param == "observer.Gamma")
    assert gamma.base == pytest.approx((1.0 * 15.0 * 25.0) ** (1 / 3))  # the geometric mean of (1, 15, 25)
    assert (gamma.low, gamma.high) == pytest.approx((gamma.base / 10, gamma.base * 10))
    gains, observer = space.gains_at({**space.base_params(), "K": 3.0, "observer.Gamma": 2 * gamma.base})
    assert gains["K"] == (3.0, 3.0, 3.0)  # a base equal on every axis: the value on every axis
    assert observer["Gamma"] == pytest.approx((2.0, 30.0, 50.0), rel=1e-12)  # its ratios kept
    assert observer["form"] == "diagonal"
    base, _ = space.gains_at(space.base_params())
    assert base["Phi"] == (0.05, 0.05, 0.05)  # uvms.scenario.SPATIAL_GAINS, not the planar defaults


def test_the_bandwidths_default_range_is_the_band_the_samples_carry() -> None:
    """ω_o from 2 rad/s to π / (2 T_c) (uvms.observers.eso.tune_ranges), on every axis."""
    spec = TuneSpec(labels=("csmc+eso",), trials=1, scenario=spatial(duration=1.0))
    space = spec.spaces["csmc+eso"]
    omega = next(r for r in space.ranges if r.param == "observer.omega")
    assert (omega.low, omega.high, omega.base) == (2.0, math.pi / (2 * 0.01), 20.0)
    uneven = TuneSpec(
        labels=("csmc+eso",),
        trials=1,
        scenario=spatial(duration=1.0),
        observer_settings={"eso": {"omega": [10.0, 20.0, 40.0]}},
    ).spaces["csmc+eso"]
    (r,) = (r for r in uneven.ranges if r.observer)
    for end in (r.low, r.high):  # the axes keep their ratios, and every one stays in the band
        _, at = uneven.gains_at({**uneven.base_params(), r.param: end})
        assert min(at["omega"]) == pytest.approx(2.0) or max(at["omega"]) == pytest.approx(math.pi / 0.02)
        assert 2.0 - 1e-12 <= min(at["omega"]) <= max(at["omega"]) <= math.pi / 0.02 + 1e-12


def test_a_budget_on_a_metric_the_machine_lacks_is_refused() -> None:
    thrusters = TuneSpec(labels=("csmc",), trials=1, scenario=spatial(), budget=Budget(max_thrust_energy=5.0))
    assert thrusters.budget_metrics() == ("control_energy", "hf_share", "thrust_energy")
    direct = spatial(model="alpha5-fixed")
    assert direct.actuation == "direct"
    with pytest.raises(
        ValueError,
        match=r"max_thrust_energy = 5\.0: the runs of this machine have no metric 'thrust_energy' "
        r"\(its budget metrics: control_energy, hf_share\)",
    ):
        TuneSpec(labels=("csmc",), trials=1, scenario=direct, budget=Budget(max_thrust_energy=5.0))


def test_a_thrust_budget_no_label_meets_is_reported_with_the_best_trials_thrust_energy(
    tmp_path: Path,
) -> None:
    """The report of an unmet budget names every budget metric of the best trial, thrust_energy too.

    It ended in ``KeyError: 'thrust_energy'``: the trials' records held the paper's two budget
    metrics only (the fault suite's spatial tune cases found it).
    """
    with pytest.raises(BudgetUnmet) as caught:
        uvms.tune(**{**TINY, "labels": ["csmc"], "trials": 1, "duration": 0.5}, scenario=spatial(),
                  max_thrust_energy=1e-9, out=tmp_path)  # fmt: skip
    message = str(caught.value)
    assert "thrust_energy <= 1e-09" in message
    trial = caught.value.result["labels"]["csmc"]["trials"][0]
    assert trial["thrust_energy"] > 1e-9
    assert f"csmc: control_energy {trial['control_energy']:.6g}" in message
    assert f"thrust_energy {trial['thrust_energy']:.6g}" in message


def test_a_range_the_general_gains_refuse_is_refused() -> None:
    with pytest.raises(ValueError, match=r"--range gamma=0\.5:2 \(nftsmc\)"):
        TuneSpec(labels=("nftsmc",), trials=1, scenario=spatial(), ranges={"gamma": (0.5, 2.0)})


def test_resume_runs_only_the_trials_not_run(
    study: tuple[Path, dict[str, Any]], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out, first = study
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    ran: list[tuple[str, Any]] = []
    real = uvms.tune.study.evaluate

    def counting(scenario: Any, trials: Any, seeds: Any, client: Any = None) -> Any:
        ran.extend((t.label, t.gains) for t in trials)
        return real(scenario, trials, seeds, client)

    monkeypatch.setattr(uvms.tune.study, "evaluate", counting)
    again = uvms.tune(**{**TINY, "trials": 3}, scenario=spatial(), out=copy, resume=True)
    assert sorted(label for label, _ in ran) == sorted(TINY["labels"])  # trial 2 of each, nothing else
    for label, row in again["labels"].items():
        assert len(row["trials"]) == 3
        assert row["trials"][:2] == first["labels"][label]["trials"]  # the finished ones, kept as they were
