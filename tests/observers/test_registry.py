"""The observer registry: its generated dispatch is current, ``none`` is a real entry, labels attach any."""

from __future__ import annotations

import numpy as np
import pytest

from uvms import observers
from uvms.simulation.kernel import CONFIG, WORK
from uvms.simulation.labels import parse_label


def test_the_dispatch_on_disk_is_the_registrys() -> None:
    from uvms.observers.generate import TARGET, dispatch_source

    assert TARGET.read_text(encoding="utf-8") == dispatch_source(), (
        "src/uvms/observers/_dispatch.py is stale: run python -m uvms.observers.generate"
    )


def test_every_module_has_the_interface_and_its_index_is_its_place() -> None:
    for index, module in enumerate(observers.OBSERVERS):
        spec = observers.REGISTRY[module.KEY]
        assert (spec.index, spec.module, spec.gains) == (index, module, module.GAINS)
        for name in ("GAINS", "init", "estimate", "step"):
            assert hasattr(module, name), f"{module.__name__}.{name}"
    assert tuple(observers.REGISTRY) == ("none", "do", "eso")


def test_none_estimates_zero_and_touches_no_state() -> None:
    """Through the kernel's dispatch, on a work record holding the other observers' states."""
    m, nv = 3, 4
    rng = np.random.default_rng(0)
    c = np.zeros(1, CONFIG)[0]["obs_gains"]
    wk = rng.normal(size=np.zeros(1, WORK)[0]["obs_state"].shape)  # a state another observer left
    before = wk.copy()
    index = observers.REGISTRY["none"].index
    Lam, J, Y = np.eye(m), np.eye(m, nv), np.eye(nv, m)
    mu, mu_dot, F, N = (rng.normal(size=m) for _ in range(4))
    tau_hat = np.ones(m)
    observers.init(index, c, wk, 0.01, mu, mu_dot, m, Lam, J, Y, nv)
    for _ in range(3):
        observers.estimate(index, c, wk, mu, mu_dot, m, Lam, tau_hat)
        assert tau_hat.tolist() == [0.0] * m
        observers.step(
            index, c, wk, 0.01, F, tau_hat, N, Lam, J, Y, mu, mu_dot, F, F, m, nv, np.zeros(m), np.zeros(nv)
        )
    assert wk.tobytes() == before.tobytes()


@pytest.mark.parametrize(
    ("label", "want"),
    [("csmc", ("csmc", "none")), ("csmc+eso", ("csmc", "eso")), ("stsmc+eso", ("stsmc", "eso")),
     ("nftsmc+do", ("nftsmc", "do")), ("ctc+none", ("ctc", "none"))],
)  # fmt: skip
def test_any_observer_attaches_to_any_controller(label: str, want: tuple[str, str]) -> None:
    assert parse_label(label) == want


def test_an_unknown_observer_is_named_with_the_known_ones() -> None:
    with pytest.raises(ValueError, match=r"^unknown observer 'kf'; known: none, do, eso$"):
        parse_label("csmc+kf")


def test_an_observers_settings_go_by_name_and_the_old_keywords_are_aliases() -> None:
    """``observer_gains`` names the gains type's fields; the old keywords pack the same rows."""
    from uvms.observers import do, eso
    from uvms.scenario import spatial
    from uvms.simulation.general import resolve_general

    sc = spatial()
    by_name = resolve_general(sc, "csmc+eso", observer_gains={"omega": [10.0, 20.0, 30.0]})
    alias = resolve_general(sc, "csmc+eso", observer_bandwidth=[10.0, 20.0, 30.0])
    assert by_name.observer_gains[:, eso.OMEGA].tolist() == [10.0, 20.0, 30.0]
    np.testing.assert_array_equal(by_name.observer_gains, alias.observer_gains)
    assert by_name.bandwidth.tolist() == [10.0, 20.0, 30.0]
    asked = {"Gamma": 3.0, "form": "rate", "coupling": False}
    run = resolve_general(sc, "csmc+do", observer_gains=asked)
    old = resolve_general(sc, "csmc+do", observer_gamma=3.0, observer_gain="rate", observer_coupling=False)
    np.testing.assert_array_equal(run.observer_gains, old.observer_gains)
    assert run.observer_gains[:, [do.GAMMA, do.COUPLING, do.FORM]].tolist() == [[3.0, 0.0, do.RATE]] * 3
    assert (run.gamma.tolist(), run.observer_gain, run.coupling) == ([3.0] * 3, "rate", False)
    default = resolve_general(sc, "csmc+do")  # the machine's defaults: the diagonal Γ, coupled
    assert default.observer_values == {"form": "diagonal", "coupling": True, "Gamma": (1.0, 15.0, 25.0)}
    assert not resolve_general(sc, "csmc").observer_gains.any()


@pytest.mark.parametrize(
    ("label", "asked", "message"),
    [
        ("csmc+do", {"gamma": 1.0}, r"^observer_gains\.do\.gamma: not a gain of DOGains \(it has"),
        ("csmc+do", {"form": "fast"}, r"^DOGains\.form = \"fast\": must be one of 'diagonal'"),
        ("csmc+do", {"Gamma": [1.0, 2.0]}, r"^observer_gains\.do\.Gamma = \[1\.0, 2\.0\]: must be one"),
        ("csmc", {"Gamma": 1.0}, r"^observer_gains\.none\.Gamma: the observer 'none' has no settings$"),
        ("csmc+eso", {"omega": 400.0}, r"^observer_gains\.eso\.omega\[0\] = 400 rad/s: must be below"),
    ],
)  # fmt: skip
def test_a_setting_the_observer_does_not_take_is_refused_in_one_line(
    label: str, asked: dict, message: str
) -> None:
    from uvms.scenario import spatial
    from uvms.simulation.general import resolve_general

    with pytest.raises(ValueError, match=message) as e:
        resolve_general(spatial(), label, observer_gains=asked)
    assert "\n" not in str(e.value)


def test_a_setting_given_by_name_and_by_its_old_keyword_is_refused() -> None:
    from uvms.scenario import spatial
    from uvms.simulation.general import resolve_general

    with pytest.raises(
        ValueError, match=r"^observer_bandwidth and observer_gains\.omega both given: give one$"
    ):
        resolve_general(spatial(), "csmc+eso", observer_gains={"omega": 10.0}, observer_bandwidth=10.0)


def test_a_sweeps_config_carries_another_observers_settings_to_its_runs() -> None:
    """A scenario file's ``[observer.eso]`` in a sweep's config: kept in its plain form, and run."""
    from uvms.scenario import spatial
    from uvms.sweeps.base import general_base_scenario, general_plain_config
    from uvms.sweeps.loops import _resolve_run, point_observer_settings

    config = {"scenario": spatial().to_dict(), "observer_gains": {"eso": {"omega": (10.0, 20.0, 30.0)}}}
    base = general_base_scenario(config, 1.0, None)
    plain = general_plain_config(config, base)
    assert plain["observer_gains"] == {"eso": {"omega": [10.0, 20.0, 30.0]}}
    assert point_observer_settings("csmc+eso", plain) == {"omega": [10.0, 20.0, 30.0]}
    assert point_observer_settings("csmc+do", plain) is None  # do's are observer_gamma, observer_gain
    assert _resolve_run(base, {}, "csmc+eso", 0, plain).bandwidth.tolist() == [10.0, 20.0, 30.0]
    assert _resolve_run(base, {}, "csmc+eso", 0, None).bandwidth.tolist() == [20.0] * 3
