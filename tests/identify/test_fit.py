"""Identification recovers the parameters that made synthetic logs, and its uncertainty means what it says."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from tests.identify.helpers import SETTINGS, small_model, space, synthetic_log
from uvms.identify import Parameter, ParameterError, SpecSpace, identify
from uvms.models import ModelError
from uvms.simulation.prescribed import JointSpeedWarning

TRUE = {"bodies.vehicle.cob[0]": 0.01, "bodies.vehicle.linear_damping[4]": 0.6}
PARAMS = [
    Parameter("bodies.vehicle.cob[0]", -0.02, 0.03, 0.0),
    Parameter("bodies.vehicle.linear_damping[4]", 0.1, 2.0, 1.2),
]


def truth() -> SpecSpace:
    """The small model with the true values, which the logs are made on."""
    return SpecSpace(SpecSpace(small_model()).build(TRUE))


def logs(noise: float = 0.0, seed: int = 0, n: int = 3) -> list:
    spec = truth().spec
    return [synthetic_log(spec, f"log{k}", 1.3 * k, noise=noise, seed=seed * 100 + k) for k in range(n)]


def test_noise_free_logs_give_back_the_true_values() -> None:
    data = logs()
    res = identify(space(), PARAMS, data[:2], data[2:], settings=SETTINGS, workers=1)
    for path, value in TRUE.items():
        assert res.fitted[path] == pytest.approx(value, abs=1e-8)
    assert res.cost < 1e-12 < res.start_cost
    # the held-out log, replayed with the fitted values, is the measured one
    assert res.test[0].pitch_rmse < 1e-6
    assert res.train_start[0].pitch_rmse > 0.1  # the start values were wrong


def test_noisy_fits_scatter_as_the_covariance_says() -> None:
    """Over noise seeds, the estimates' spread matches the reported σ; each is within 4σ of the truth."""
    sigma = 0.2  # deg, white, on pitch and roll
    fits, reported = [], []
    for seed in range(8):
        res = identify(space(), PARAMS, logs(sigma, seed, n=2), settings=SETTINGS, workers=1)
        x = np.array([res.fitted[p] for p in TRUE])
        s = np.array([res.sigma[p] for p in TRUE])
        assert np.all(np.abs(x - np.array(list(TRUE.values()))) < 4 * s)
        assert res.residual_sigma == pytest.approx(sigma, rel=0.1)  # s² estimates the noise
        fits.append(x)
        reported.append(s)
    spread = np.std(fits, axis=0, ddof=1)
    ratio = spread / np.mean(reported, axis=0)
    # 8 draws: the sample std is within a factor ~1.7 of the true one at 95 %
    assert np.all((ratio > 0.45) & (ratio < 1.8)), ratio


def test_restarts_report_their_spread_and_the_seed() -> None:
    data = logs()
    res = identify(space(), PARAMS, data[:2], settings=SETTINGS, workers=1, restarts=2, seed=7)
    assert len(res.restarts) == 3
    assert res.spread is not None
    for path, value in TRUE.items():
        assert res.fitted[path] == pytest.approx(value, abs=1e-6)
        assert res.spread[path] < 1e-5  # every restart found the one minimum
    again = identify(space(), PARAMS, data[:2], settings=SETTINGS, workers=1, restarts=2, seed=7)
    assert [r["start"] for r in again.restarts] == [r["start"] for r in res.restarts]


def test_the_stored_result_holds_the_fit(tmp_path) -> None:  # type: ignore[no-untyped-def]
    data = logs()
    res = identify(
        space(), PARAMS, data[:2], data[2:], settings=SETTINGS, workers=1, extra={"model": "small"}
    )
    stored = json.loads(res.save(tmp_path / "identify.json").read_text())
    assert stored["split"] == {"train": ["log0", "log1"], "test": ["log2"]}
    entry = stored["fitted"]["bodies.vehicle.cob[0]"]
    assert entry["value"] == pytest.approx(0.01, abs=1e-8)
    assert (entry["start"], entry["lower"], entry["upper"]) == (0.0, -0.02, 0.03)
    assert stored["model"] == "small"
    assert stored["seed"] == 0
    assert "numpy" in stored["versions"]
    assert stored["summary"]["test_median_pitch_rmse_deg"] < 1e-6
    assert [e["name"] for e in stored["test"]] == ["log2"]


def test_the_fitted_machine_is_rebuilt_through_the_specs_validation() -> None:
    with pytest.raises(ModelError, match=r"bodies.vehicle.volume.*volume = -1.0"):
        space().build({"bodies.vehicle.volume": -1.0})
    built = space().build({"bodies.vehicle.added_mass[4]": 0.5, "bodies.vehicle.inertia.iyy": 0.4})
    assert built.body("vehicle").added_mass[4] == 0.5
    assert built.body("vehicle").inertia.iyy == 0.4
    assert space().value("water.density") == 1000.0


@pytest.mark.parametrize(
    ("parameter", "message"),
    [
        (Parameter("bodies.vehicle.cobb[0]", -1.0, 1.0), r"Body has no field 'cobb'; did you mean 'cob'\?"),
        (
            Parameter("bodies.vehicl.cob[0]", -1.0, 1.0),
            r"the model has no body 'vehicl'; did you mean 'vehicle'\?",
        ),
        (Parameter("bodies.vehicle.cob[3]", -1.0, 1.0), r"index \[3\] is out of range for cob \(3 entries\)"),
        (Parameter("bodies.vehicle.cob", -1.0, 1.0), r"cob is 3 numbers; index it down to one number"),
        (Parameter("water.drag_points", 0.0, 8.0), r"drag_points is an integer"),
    ],
)
def test_a_parameter_the_model_does_not_have_is_refused_before_any_work(
    parameter: Parameter, message: str
) -> None:
    with pytest.raises(ParameterError, match=message):
        identify(space(), [parameter], logs(n=1), settings=SETTINGS, workers=1, max_nfev=1)


def test_bounds_that_exclude_the_start_are_refused() -> None:
    with pytest.raises(ParameterError, match=r"start 0.5 is outside its bounds \[-0.02, 0.02\]"):
        Parameter("bodies.vehicle.cob[0]", -0.02, 0.02, 0.5)
    # the model's own value as the start: cob[2] = -0.1 is outside [0, 1]
    with pytest.raises(ParameterError, match=r"start -0.1 is outside its bounds \[0, 1\]"):
        identify(
            space(), [Parameter("bodies.vehicle.cob[2]", 0.0, 1.0)], logs(n=1), settings=SETTINGS, workers=1
        )
    with pytest.raises(ParameterError, match=r"lower must be < upper"):
        Parameter("bodies.vehicle.cob[0]", 0.02, -0.02)


def test_a_test_log_that_is_also_a_training_log_is_refused() -> None:
    data = logs(n=2)
    with pytest.raises(ValueError, match=r"test: log 'log1' is also a training log \(1 such\)"):
        identify(space(), PARAMS, data, data[1:], settings=SETTINGS, workers=1)
    with pytest.raises(ValueError, match=r"train: log 'log0' is given twice"):
        identify(space(), PARAMS, [data[0], data[0]], settings=SETTINGS, workers=1)


def test_pool_and_single_process_agree() -> None:
    """Two worker processes give the same floats as one: the evaluation is deterministic."""
    data = logs()
    one = identify(space(), PARAMS, data[:2], settings=SETTINGS, workers=1, max_nfev=3)
    two = identify(space(), PARAMS, data[:2], settings=SETTINGS, workers=2, max_nfev=3)
    assert one.fitted == two.fitted
    assert math.isclose(one.cost, two.cost, rel_tol=0, abs_tol=0)


def test_joints_faster_than_rated_are_warned_once_per_fit() -> None:
    """The link swings at up to ~1 rad/s: rated at 0.1 rad/s, one warning names the logs and the worst."""
    spec = small_model()
    link = spec.body("link")
    assert link.joint is not None
    rated = SpecSpace(
        replace(spec, bodies=(spec.bodies[0], replace(link, joint=replace(link.joint, velocity=0.1))))
    )
    with pytest.warns(
        JointSpeedWarning, match=r"^3 of 3 logs move a joint faster than its rated speed"
    ) as caught:
        identify(rated, PARAMS, logs(), settings=SETTINGS, workers=1, max_nfev=1)
    assert len(caught) == 1


def test_the_by_log_covariance_agrees_with_the_plain_one_on_white_noise() -> None:
    """With independent residuals both estimate one covariance: over 6 logs they agree within a factor ~2."""
    res = identify(space(), PARAMS, logs(0.2, 5, n=6), settings=SETTINGS, workers=1)
    assert res.sigma_log is not None
    for path in TRUE:
        assert 0.4 < res.sigma_log[path] / res.sigma[path] < 2.5


def test_the_by_log_covariance_sees_an_error_shared_by_a_whole_log() -> None:
    """A constant offset per log (correlated within it) leaves σ small but makes σ_log larger."""
    rng = np.random.default_rng(3)
    shifted = [
        replace(log, pitch=log.pitch + rng.normal(0.0, 0.5) + 0.05 * rng.standard_normal(log.t.size))
        for log in logs(n=6)
    ]
    res = identify(space(), PARAMS, shifted, settings=SETTINGS, workers=1)
    assert res.sigma_log is not None
    assert res.sigma_log["bodies.vehicle.cob[0]"] > 3 * res.sigma["bodies.vehicle.cob[0]"]


@pytest.mark.parametrize("workers", [1, 2])
def test_a_search_that_reaches_an_invalid_model_says_where_in_whole_lines(workers: int) -> None:
    """A model the spec refuses (a negative I_y) stops the fit with its values and the spec's lines.

    Also from a worker process: the error crosses the process boundary whole, not letter by letter.
    """
    bad = Parameter("bodies.vehicle.inertia.iyy", -1.0, 1.0, -0.5)
    with pytest.raises(ModelError) as caught:
        identify(space(), [bad], logs(n=2), settings=SETTINGS, workers=workers, max_nfev=1)
    first, *rest = caught.value.messages
    assert first.startswith(
        "the search reached a model that is not valid (bodies.vehicle.inertia.iyy = -0.5)"
    )
    assert rest
    assert all(len(line) > 20 for line in rest)
    assert "inertia" in rest[0]
