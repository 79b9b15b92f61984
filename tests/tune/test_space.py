"""The search space: default ranges a decade either side of the base gains, and every bad range refused."""

from __future__ import annotations

import math
from typing import Any

import pytest

from uvms.controllers import CSMCGains, NFTSMCGains
from uvms.observers import DOGains
from uvms.scenario import paper
from uvms.tune import FACTOR, Budget, TuneSpec, parse_range
from uvms.tune.space import LabelSpace

LABELS = ("csmc", "nftsmc+do")


def spaces(
    labels: tuple[str, ...], gains: dict[str, Any], observer: DOGains, ranges: dict[str, tuple[float, float]]
) -> dict[str, LabelSpace]:
    """The search spaces of a study of the paper's scenario (1 ms control period) from these bases."""
    spec = TuneSpec(
        labels,
        1,
        scenario=paper(duration=1.0),
        gains=gains,
        observer=observer,
        ranges=ranges,
        budget=Budget(),
    )
    return spec.spaces


def test_default_ranges_are_a_decade_around_every_per_axis_gain() -> None:
    found = spaces(LABELS, {}, DOGains(), {})
    csmc = {r.param: (r.low, r.high, r.base) for r in found["csmc"].ranges}
    assert csmc == {
        "K": (2.0 / FACTOR, 2.0 * FACTOR, 2.0),
        "Phi": (0.05 / FACTOR, 0.05 * FACTOR, 0.05),
        "lam": (1.0 / FACTOR, 1.0 * FACTOR, 1.0),
    }
    nftsmc = {r.param for r in found["nftsmc+do"].ranges}
    # the exponents p, q (integers), gamma (a scalar) and the observer's switch are not searched
    assert nftsmc == {"K", "Phi", "alpha", "beta", "observer.Gamma"}


def test_an_observers_settings_are_searched_by_the_same_route() -> None:
    """Eso's ω_o: a parameter like Γ; its module's range at a known control period, else a decade."""
    found = spaces(("csmc+eso",), {}, DOGains(), {})["csmc+eso"]
    omega = next(r for r in found.ranges if r.observer)
    assert (omega.param, omega.low, omega.high, omega.base) == ("observer.omega", 2.0, math.pi / 0.002, 20.0)
    _, observer = found.gains_at({**found.base_params(), "observer.omega": 50.0})
    assert observer["omega"] == (50.0, 50.0)
    unknown = spaces(("csmc+eso",), {}, DOGains(), {"omega": (5.0, 60.0)})["csmc+eso"]
    assert [(r.low, r.high) for r in unknown.ranges if r.observer] == [(5.0, 60.0)]  # the user's
    with pytest.raises(ValueError, match=r"--range Gamma: csmc\+eso has no gain 'Gamma'"):
        spaces(("csmc+eso",), {}, DOGains(), {"Gamma": (5.0, 60.0)})


def test_the_base_params_give_back_the_base_gains() -> None:
    found = spaces(LABELS, {}, DOGains(), {})
    for _label, space in found.items():
        gains, observer = space.gains_at(space.base_params())
        assert gains == space.gains
        assert observer == space.observer_gains
    paper_gains = CSMCGains()  # the paper's machine's defaults: the gains type's, by name, per axis
    assert found["csmc"].gains == {f: getattr(paper_gains, f) for f in ("K", "Phi", "lam")}


def test_a_tuned_value_is_the_axes_geometric_mean_their_ratio_and_the_rest_kept() -> None:
    space = spaces(("nftsmc+do",), {}, DOGains(Gamma=(150.0, 250.0)), {})["nftsmc+do"]
    gamma_base = next(r.base for r in space.ranges if r.name == "Gamma")
    assert gamma_base == pytest.approx(math.sqrt(150.0 * 250.0))  # the geometric mean of the axes
    params = {**space.base_params(), "K": 3.5, "observer.Gamma": 400.0}
    gains, observer = space.gains_at(params)
    assert gains["K"] == (3.5, 3.5)
    assert (gains["p"], gains["q"], gains["gamma"]) == (5, 3, 1.4)
    assert observer is not None
    ratio = math.sqrt(250.0 / 150.0)  # the base's x : y ratio is kept, their geometric mean is 400
    assert observer["Gamma"] == pytest.approx((400.0 / ratio, 400.0 * ratio), rel=1e-15)
    assert observer["coupling"] is DOGains().coupling  # the DOGains' other settings, kept


def test_a_user_range_replaces_the_default_for_the_labels_that_have_the_gain() -> None:
    found = spaces(LABELS, {}, DOGains(), {"K": (0.5, 20.0), "csmc.lam": (0.3, 3.0), "gamma": (1.05, 2.5)})
    assert next(r for r in found["csmc"].ranges if r.name == "K").low == 0.5
    assert next(r for r in found["nftsmc+do"].ranges if r.name == "K").high == 20.0
    assert next(r for r in found["csmc"].ranges if r.name == "lam").low == 0.3
    gamma = next(r for r in found["nftsmc+do"].ranges if r.name == "gamma")
    assert (gamma.low, gamma.high, gamma.per_axis) == (1.05, 2.5, False)
    assert "gamma" not in {r.name for r in found["csmc"].ranges}


def test_a_base_gain_outside_a_user_range_starts_at_the_nearest_bound() -> None:
    found = spaces(("csmc",), {"csmc": CSMCGains(K=2.0)}, DOGains(), {"K": (5.0, 10.0)})
    assert next(r for r in found["csmc"].ranges if r.name == "K").base == 5.0


@pytest.mark.parametrize(
    ("ranges", "words"),
    [
        ({"Kp": (1.0, 2.0)}, ["Kp", "has no gain", "K, Phi"]),
        ({"csmc.alpha": (1.0, 2.0)}, ["csmc has no gain 'alpha'", "lam"]),
        ({"ntsmc.K": (1.0, 2.0)}, ["'ntsmc' is not one of the labels"]),
        ({"K": (5.0, 1.0)}, ["K=5:1", "lower bound 5 is above the upper bound 1"]),
        ({"Phi": (0.0, 1.0)}, ["Phi", "lower bound 0.0", "> 0"]),
        ({"lam": (1.0, math.inf)}, ["lam", "upper bound inf"]),
        ({"p": (3.0, 7.0)}, ["p", "odd integer", "only real gains are tuned"]),
        ({"coupling": (1.0, 2.0)}, ["coupling", "only real gains are tuned"]),
        ({"gamma": (0.5, 2.0)}, ["gamma=0.5:2", "gamma", "0.5"]),
    ],
)
def test_a_bad_range_is_refused_naming_the_gain_and_the_value(
    ranges: dict[str, tuple[float, float]], words: list[str]
) -> None:
    with pytest.raises(ValueError, match=r"^--range ") as caught:
        spaces(LABELS, {}, DOGains(), ranges)
    for word in words:
        assert word in str(caught.value)


def test_parse_range() -> None:
    assert parse_range("K=0.5:20") == ("K", (0.5, 20.0))
    assert parse_range(" nftsmc+do.Gamma=50:2000") == ("nftsmc+do.Gamma", (50.0, 2000.0))
    for bad in ("K", "K=1", "K=a:b", "=1:2"):
        with pytest.raises(ValueError, match="GAIN=LOW:HIGH"):
            parse_range(bad)


def test_nftsmc_gains_take_a_tuned_gamma_within_its_rule() -> None:
    space = spaces(("nftsmc",), {"nftsmc": NFTSMCGains()}, DOGains(), {"gamma": (1.1, 2.0)})["nftsmc"]
    gains, observer = space.gains_at({**space.base_params(), "gamma": 1.9})
    assert gains["gamma"] == 1.9
    assert observer is None


def test_a_per_axis_gain_off_on_some_axes_scales_the_others_and_keeps_them_off() -> None:
    # a pose task's pid: Ki on the position rows, 0 on the orientation ones (math domain error before)
    from uvms.tune.space import axis_values_at, centre

    base = (80.0, 80.0, 20.0, 0.0, 0.0, 0.0)
    assert centre(base) == pytest.approx(math.exp((2 * math.log(80.0) + math.log(20.0)) / 3))
    scaled = axis_values_at(base, 2 * centre(base))
    assert scaled[:3] == pytest.approx((160.0, 160.0, 40.0))
    assert scaled[3:] == (0.0, 0.0, 0.0)
    assert centre((0.0, 0.0)) == 0.0
