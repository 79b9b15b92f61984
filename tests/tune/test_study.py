"""Tiny studies on short runs: reproducible, resumable, judged on held-out seeds, budgets enforced."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import optuna
import pytest
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend
from optuna.trial import TrialState

import uvms
import uvms.tune.study
from uvms.controllers import CSMCGains, NFTSMCGains
from uvms.observers import DOGains, ESOGains
from uvms.scenario import paper
from uvms.simulation.closed_loop import simulate
from uvms.tune import BudgetUnmet, TuneError
from uvms.tune.result import split_gains

DURATION = 0.2
"""Seconds of each run: the studies here test the machinery, not the gains they find."""

TINY: dict[str, Any] = {
    "labels": ["csmc", "nftsmc+do"],
    "trials": 12,  # past TPE's 10 random start-up trials
    "train_seeds": 2,
    "test_seeds": 2,
    "seed": 5,
    "duration": DURATION,
}


def _gains(result: dict[str, Any]) -> dict[str, Any]:
    return {label: (r["gains"], [t["params"] for t in r["trials"]]) for label, r in result["labels"].items()}


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("tune") / "a"
    return out, uvms.tune(**TINY, out=out)


def test_the_same_seed_and_trials_give_the_same_gains(
    study: tuple[Path, dict[str, Any]], tmp_path: Path
) -> None:
    _, first = study
    again = uvms.tune(**TINY, out=tmp_path / "b")
    assert _gains(again) == _gains(first)
    assert json.dumps(again["labels"], sort_keys=True) == json.dumps(first["labels"], sort_keys=True)
    other = uvms.tune(**{**TINY, "seed": 6})
    assert _gains(other) != _gains(first)


def test_tune_json_holds_the_outcome(study: tuple[Path, dict[str, Any]]) -> None:
    out, _result = study
    stored = json.loads((out / "tune.json").read_text())
    assert set(stored) >= {"labels", "budget", "seed", "versions", "train_seeds", "test_seeds"}
    assert stored["seed"] == 5
    assert len(stored["test_seeds"]) == 2
    assert not set(stored["train_seeds"]) & set(stored["test_seeds"])
    for label, row in stored["labels"].items():
        assert len(row["trials"]) == 12
        assert {"gains", "test_rms", "control_energy", "hf_share", "within_budget", "budget_miss"} <= set(row)
        cls = CSMCGains if label == "csmc" else NFTSMCGains
        cls(**split_gains(row["gains"])[0])  # the dataclass's own fields, as in a scenario file
    own, theirs = split_gains(stored["labels"]["nftsmc+do"]["gains"])
    assert set(own) == {"K", "Phi", "alpha", "beta", "gamma", "p", "q"}
    assert theirs is not None
    gamma = stored["labels"]["nftsmc+do"]["tuned"]["observer.Gamma"]
    assert theirs == {"Gamma": [gamma, gamma], "form": "diagonal"}  # the paper machine's do, by name
    DOGains(**theirs)
    assert split_gains(stored["labels"]["csmc"]["gains"])[1] is None


def test_the_chosen_trial_is_the_best_feasible_one(study: tuple[Path, dict[str, Any]]) -> None:
    _, result = study
    for row in result["labels"].values():
        feasible = [t for t in row["trials"] if t["feasible"]]
        assert feasible, "trial 0 of the reference label at least is within its own budget"
        best = min(feasible, key=lambda t: (t["rms"], t["number"]))
        assert row["trial"] == best["number"]
        assert row["train_rms"] == best["rms"]
        assert row["tuned"] == best["params"]
        assert row["feasible_trials"] == len(feasible)


def test_the_reference_at_its_default_gains_sets_the_limits(study: tuple[Path, dict[str, Any]]) -> None:
    _, result = study
    budget = result["budget"]
    assert budget["reference"] == "nftsmc+do"
    assert budget["from_reference"] == ["control_energy", "hf_share"]  # no thrusters: no thrust energy
    base = result["labels"]["nftsmc+do"]["trials"][0]  # trial 0: the default gains, same seeds
    assert base["params"] == {"K": 2.0, "Phi": 0.05, "alpha": 5.4, "beta": 8.0, "observer.Gamma": 200.0}
    assert budget["limits"]["control_energy"] == base["control_energy"]
    assert base["feasible"] is True


def test_the_held_out_measures_are_those_of_simulate_on_the_test_seeds(
    study: tuple[Path, dict[str, Any]],
) -> None:
    _, result = study
    scenario = paper(duration=DURATION)
    for label, row in result["labels"].items():
        cls = CSMCGains if label == "csmc" else NFTSMCGains
        own, theirs = split_gains(row["gains"])
        obs = None if theirs is None else DOGains(**theirs)
        runs = [
            simulate(scenario, label, seed=s, gains=cls(**own), observer_gains=obs).metrics
            for s in result["test_seeds"]
        ]
        rms = math.fsum(math.hypot(m.rms_x, m.rms_y) for m in runs) / len(runs)
        energy = math.fsum(m.control_energy for m in runs) / len(runs)
        assert row["test_rms"] == pytest.approx(rms, rel=1e-12)
        assert row["control_energy"] == pytest.approx(energy, rel=1e-12)
        limit = result["budget"]["limits"]["control_energy"]
        assert row["within_budget"] is (energy <= limit) or "hf_share" in row["budget_miss"]
        if energy > limit:
            assert row["budget_miss"]["control_energy"] == pytest.approx(energy / limit - 1.0)


def test_an_interrupted_study_resumes_without_repeating_a_finished_trial(
    study: tuple[Path, dict[str, Any]], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _, whole = study
    real = uvms.tune.study.evaluate
    calls: list[int] = []
    stop = [True]

    def stop_at_the_fifth(scenario: Any, trials: Any, seeds: Any, client: Any = None) -> Any:
        calls.append(len(trials))
        if stop[0] and len(calls) == 5:
            raise KeyboardInterrupt  # as Ctrl-C in the batch kernel raises it (outcomes)
        return real(scenario, trials, seeds, client)

    monkeypatch.setattr(uvms.tune.study, "evaluate", stop_at_the_fifth)
    out = tmp_path / "c"
    with pytest.raises(KeyboardInterrupt):
        uvms.tune(**TINY, out=out)
    assert not (out / "tune.json").exists()
    assert not (out / ".uvms.lock").exists()
    storage = JournalStorage(JournalFileBackend(str(out / "study.journal")))
    for label in TINY["labels"]:
        states = [t.state for t in optuna.load_study(study_name=label, storage=storage).trials]
        assert states == [TrialState.COMPLETE] * 4 + [TrialState.RUNNING]  # asked, not told
    calls.clear()
    stop[0] = False
    with pytest.raises(TuneError, match="already holds a tuning study; give --resume"):
        uvms.tune(**TINY, out=out)
    resumed = uvms.tune(**TINY, out=out, resume=True)
    assert calls == [2] * 8  # trials 4 to 11 of both labels, one batch each: none of 0-3 again
    assert _gains(resumed) == _gains(whole)


def test_a_ctrl_c_while_the_journal_is_written_comes_once_the_write_is_whole() -> None:
    import os
    import signal

    done = []

    def write() -> None:
        with uvms.tune.study._ctrl_c_held():
            os.kill(os.getpid(), signal.SIGINT)
            done.append("the write went on")

    before = signal.getsignal(signal.SIGINT)  # an earlier test may have left uvms's own handler
    with pytest.raises(KeyboardInterrupt):
        write()
    assert done == ["the write went on"]
    assert signal.getsignal(signal.SIGINT) is before


@pytest.mark.parametrize("recorded", [0, 1])
def test_a_trial_interrupted_while_its_gains_were_recorded_resumes_with_the_same_gains(
    study: tuple[Path, dict[str, Any]], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, recorded: int
) -> None:
    """Ctrl-C between the journal's record of trial 4 and those of its gains (``recorded`` of them).

    The study stops with that trial RUNNING and short of parameters; resumed, it draws the missing
    ones as the uninterrupted ask did and ends with the whole study's gains (it ended in
    ``KeyError`` before: the fault suite's tune case).
    """
    _, whole = study
    real = JournalStorage.set_trial_param
    seen = [0]

    def stop_in_trial_4(self: JournalStorage, trial_id: int, *args: Any) -> None:
        if self.get_trial_number_from_id(trial_id) == 4 and seen[0] >= 0:
            if seen[0] == recorded:
                seen[0] = -1
                raise KeyboardInterrupt
            seen[0] += 1
        real(self, trial_id, *args)

    monkeypatch.setattr(JournalStorage, "set_trial_param", stop_in_trial_4)
    out = tmp_path / "c"
    with pytest.raises(KeyboardInterrupt):
        uvms.tune(**TINY, out=out)
    storage = JournalStorage(JournalFileBackend(str(out / "study.journal")))
    trial_4 = optuna.load_study(study_name=TINY["labels"][0], storage=storage).trials[4]
    assert trial_4.state == TrialState.RUNNING
    assert len(trial_4.params) == recorded
    resumed = uvms.tune(**TINY, out=out, resume=True)
    assert _gains(resumed) == _gains(whole)


def test_resume_checks_the_study_and_goes_on_to_more_trials(
    study: tuple[Path, dict[str, Any]], tmp_path: Path
) -> None:
    _, whole = study
    out = tmp_path / "d"
    uvms.tune(**{**TINY, "trials": 6}, out=out)
    with pytest.raises(
        TuneError, match=r"--resume of another study; seed: requested 6, the stored study has 5"
    ):
        uvms.tune(**{**TINY, "seed": 6}, out=out, resume=True)
    more = uvms.tune(**TINY, out=out, resume=True)
    assert _gains(more) == _gains(whole)


def test_a_folder_with_other_files_is_refused(tmp_path: Path) -> None:
    (tmp_path / "run.json").write_text("{}")
    with pytest.raises(TuneError, match=r"holds other files \(run.json\)"):
        uvms.tune(**TINY, out=tmp_path)


def test_a_budget_no_label_meets_is_reported_with_the_best_achieved(tmp_path: Path) -> None:
    with pytest.raises(BudgetUnmet) as caught:
        uvms.tune(**{**TINY, "trials": 3}, max_control_energy=1e-9, out=tmp_path)
    message = str(caught.value)
    assert "control_energy <= 1e-09" in message
    assert "no label met it" in message
    result = caught.value.result
    for label, row in result["labels"].items():
        assert f"{label}: control_energy" in message
        assert row["within_budget"] is False
        assert row["budget_miss"]["control_energy"] > 0
        best = min(row["trials"], key=lambda t: t["control_energy"])
        assert row["trial"] == best["number"]  # the least over the limit
    assert json.loads((tmp_path / "tune.json").read_text())["budget"]["met_by"] == []


def test_no_budget_leaves_the_search_unconstrained() -> None:
    result = uvms.tune(**{**TINY, "labels": ["csmc"], "trials": 3}, budget_from=None)
    row = result["labels"]["csmc"]
    assert result["budget"]["limits"] == {}
    assert row["within_budget"] is True
    assert row["trial"] == min(row["trials"], key=lambda t: t["rms"])["number"]


def test_a_study_of_an_eso_label_records_the_bandwidth_its_runs_had(tmp_path: Path) -> None:
    """ω_o is searched by the observer registry's route and kept by name in tune.json (planar)."""
    result = uvms.tune(
        ["csmc+eso"], trials=2, train_seeds=1, test_seeds=1, seed=5, duration=DURATION, budget_from=None
    )
    row = result["labels"]["csmc+eso"]
    _, theirs = split_gains(row["gains"])
    assert theirs == {"omega": [row["tuned"]["observer.omega"]] * 2}  # both axes, by name
    assert row["trials"][0]["params"]["observer.omega"] == 20.0  # trial 0: ESOGains' default
    params = row["trials"][1]["params"]  # the sampler's
    assert 2.0 <= params["observer.omega"] <= math.pi / (2 * paper().control_period)
    assert params["observer.omega"] != 20.0
    (seed,) = result["train_seeds"]
    gains = CSMCGains(K=params["K"], Phi=params["Phi"], lam=params["lam"])
    run = simulate(
        paper(duration=DURATION),
        "csmc+eso",
        seed=seed,
        gains=gains,
        observer_gains=ESOGains(omega=params["observer.omega"]),
    ).metrics
    assert row["trials"][1]["rms"] == pytest.approx(math.hypot(run.rms_x, run.rms_y), rel=1e-12)
