"""A study's specification: checked before any trial runs; training and test seeds never meet."""

from __future__ import annotations

import numpy as np
import pytest

from uvms.scenario import paper
from uvms.tune import Budget, TuneSpec
from uvms.tune.budget import BUDGET_METRICS, excess
from uvms.tune.spec import run_seed


def _spec(**kw: object) -> TuneSpec:
    return TuneSpec(**{"labels": ("csmc", "nftsmc+do"), "trials": 5, **kw})  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("field", "value"),
    [("trials", 0), ("trials", -3), ("train_seeds", 0), ("test_seeds", 0), ("seed", -1), ("trials", 2.5)],
)
def test_a_bad_count_is_refused_naming_the_field_and_the_value(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=rf"^{field} = {value!r}: must be an integer >= "):
        _spec(**{field: value})


def test_labels_are_checked() -> None:
    with pytest.raises(ValueError, match="unknown controller 'lqr'"):
        _spec(labels=("lqr",))
    with pytest.raises(ValueError, match="distinct labels"):
        _spec(labels=("csmc", "csmc"))


def test_training_and_test_seeds_are_disjoint_and_do_not_depend_on_each_other() -> None:
    spec = _spec(train_seeds=20, test_seeds=20, seed=7)
    train, test = spec.train_seed_list(), spec.test_seed_list()
    assert len(set(train)) == 20
    assert len(set(test)) == 20
    assert not set(train) & set(test)
    # more test seeds extend the list and leave the training seeds as they were
    other = _spec(train_seeds=3, test_seeds=25, seed=7)
    assert other.train_seed_list() == train[:3]
    assert other.test_seed_list()[:20] == test
    # each is SeedSequence(seed, spawn_key=(branch, index))'s first word, halved to 63 bits
    word = np.random.SeedSequence(7, spawn_key=(1, 4)).generate_state(1, np.uint64)[0]
    assert test[4] == run_seed(7, 1, 4) == int(word >> np.uint64(1))
    assert _spec(seed=8).train_seed_list() != _spec(seed=7).train_seed_list()


def test_the_sampler_seed_depends_on_seed_label_and_number_only() -> None:
    a, b = _spec(seed=3), _spec(seed=3, trials=50, train_seeds=9)
    assert a.sampler_seed("csmc", 4) == b.sampler_seed("csmc", 4)
    assert len({a.sampler_seed(label, n) for label in a.labels for n in range(10)}) == 20
    assert a.sampler_seed("csmc", 4) != _spec(seed=4).sampler_seed("csmc", 4)


def test_the_identity_leaves_out_the_number_of_trials_only() -> None:
    assert _spec(trials=3).identity() == _spec(trials=30).identity()
    assert _spec().identity() != _spec(seed=1).identity()
    assert _spec().identity() != _spec(scenario=paper(duration=10.0)).identity()
    assert _spec().identity() != _spec(ranges={"K": (1.0, 3.0)}).identity()
    assert _spec().identity() != _spec(budget=Budget(max_control_energy=5.0)).identity()
    # the paper's study is the one study of its general scenario: it names its machine as every study
    identity = _spec().identity()
    assert set(identity) == {
        "labels",
        "train_seeds",
        "test_seeds",
        "seed",
        "scenario",
        "base_gains",
        "ranges",
        "budget",
        "plant",
        "budget_metrics",
        "observer_gain",
    }
    assert identity["plant"] == {"kind": "general", "model": "paper-planar", "task_dim": 2}
    assert identity["scenario"]["model"] == "paper-planar"
    assert set(_spec().identity()["budget"]) == {"max_control_energy", "max_hf_share", "reference"}
    assert _spec().budget_metrics() == ("control_energy", "hf_share")  # direct actuation: no thrust


def test_budget_limits_take_the_users_and_else_the_references() -> None:
    reference = dict.fromkeys(BUDGET_METRICS, 0.5)
    assert Budget().limits(reference) == reference
    given = Budget(max_control_energy=100.0).limits(reference)
    assert given["control_energy"] == 100.0
    assert Budget(max_control_energy=100.0, reference=None).limits(None) == {"control_energy": 100.0}
    assert Budget(reference=None).limits(None) == {}
    assert Budget(reference=None).needs_reference() is False


@pytest.mark.parametrize(
    ("kw", "words"),
    [
        ({"max_control_energy": 0.0}, "max_control_energy = 0.0: must be a finite number > 0"),
        ({"max_control_energy": float("nan")}, "max_control_energy = nan"),
        ({"reference": "foo"}, "unknown controller 'foo'"),
    ],
)
def test_a_bad_budget_is_refused(kw: dict[str, object], words: str) -> None:
    with pytest.raises(ValueError, match=words):
        Budget(**kw)  # type: ignore[arg-type]


def test_a_share_limit_is_a_fraction() -> None:
    with pytest.raises(ValueError, match=r"max_hf_share = 1.5: must be a number in \(0, 1\]"):
        Budget(max_hf_share=1.5)
    assert Budget(max_hf_share=0.2).given() == {"hf_share": 0.2}


def test_excess_is_relative_to_the_limit() -> None:
    assert excess({"control_energy": 110.0}, {"control_energy": 100.0}) == {
        "control_energy": pytest.approx(0.1)
    }
    assert excess({"control_energy": 90.0}, {"control_energy": 100.0})["control_energy"] == pytest.approx(
        -0.1
    )
    assert excess({"hf_share": 0.2}, {"hf_share": 0.0}) == {"hf_share": 0.2}
    assert excess({"control_energy": float("inf")}, {"control_energy": 1.0})["control_energy"] > 1e6
