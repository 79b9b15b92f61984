"""The observer registry: its generated dispatch is current, ``none`` is a real entry, labels attach any."""

from __future__ import annotations

import numpy as np
import pytest

from uvms import observers
from uvms.simulation.labels import parse_label
from uvms.simulation.spatial_kernel import CONFIG, WORK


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
