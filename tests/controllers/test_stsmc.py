"""Super-twisting (``stsmc``): its law against closed forms, its gains' rules, and short closed-loop runs."""

from __future__ import annotations

import math

import pytest

from uvms.controllers import REGISTRY, GainWarning, law
from uvms.controllers.base import ZERO_STATE, axis_view
from uvms.controllers.csmc import CSMCGains
from uvms.controllers.stsmc import STSMCGains
from uvms.scenario import paper, spatial
from uvms.simulation.closed_loop import simulate
from uvms.simulation.general import simulate_general

STSMC = REGISTRY["stsmc"].index
TC = 1e-3


def _row(gains: object) -> tuple[float, ...]:
    return tuple(float(v) for v in gains.pack()[0])  # type: ignore[attr-defined]


def test_the_law_and_its_integral_by_hand() -> None:
    """On a fixed error with s > 0: ``v = μ̈_d + λ ė + k₁ √s + z_n`` and ``z_n = n T_c k₂`` (Euler)."""
    gains = STSMCGains(L=0.8, c1=4.0, c2=3.0, lam=2.0)
    g = _row(gains)
    k1, k2 = 4.0 * math.sqrt(0.8), 3.0 * 0.8
    assert g[3:5] == pytest.approx((k1, k2), rel=1e-15)
    e, ed, dd = 0.03, -0.01, 0.2
    s_hand = ed + 2.0 * e
    x = ZERO_STATE
    for n in range(200):
        s, v, ds, x_next = law(STSMC, g, x, axis_view(e, ed, dd, TC))
        assert s == pytest.approx(s_hand, rel=1e-15)
        assert ds == 1.0
        assert x[0] == pytest.approx(n * TC * k2, rel=1e-12, abs=1e-15)
        assert v == pytest.approx(dd + 2.0 * ed + k1 * math.sqrt(s_hand) + x[0], rel=1e-14)
        assert x_next[1:] == (0.0, 0.0, 0.0)
        x = x_next
    # the mirror image: the law is odd in (e, ė, μ̈_d, z)
    s, v, _, x_next = law(STSMC, g, (-x[0], 0.0, 0.0, 0.0), axis_view(-e, -ed, -dd, TC))
    assert s == pytest.approx(-s_hand, rel=1e-15)
    assert v == pytest.approx(-(dd + 2.0 * ed + k1 * math.sqrt(s_hand) + x[0]), rel=1e-14)
    assert x_next[0] == pytest.approx(-(x[0] + TC * k2), rel=1e-14)


def _double_integrator(index: int, g: tuple[float, ...], d: float, T: float) -> tuple[float, float, float]:
    """One task axis with an exact model and a constant disturbance d [m/s²]: ``ë = −v − d``, μ̈_d = 0.

    Explicit Euler at T_c from e = 0.1 m at rest; returns the final (e, s, z).
    """
    e, ed, x = 0.1, 0.0, ZERO_STATE
    s = math.nan
    for _ in range(round(T / TC)):
        s, v, _, x = law(index, g, x, axis_view(e, ed, 0.0, TC))
        e, ed = e + TC * ed, ed + TC * (-v - d)
    return e, s, x[0]


def test_the_integral_recovers_a_constant_disturbance_where_the_boundary_layer_leaves_an_error() -> None:
    """Super-twisting ends on ``s = 0`` with ``z = −d``; CSMC ends in its layer at ``s = Φ d / K``."""
    d = 0.7
    e, s, z = _double_integrator(STSMC, _row(STSMCGains()), d, 8.0)
    assert z == pytest.approx(-d, abs=5e-3)
    assert abs(s) < 2e-4
    assert abs(e) < 5e-4
    e_c, s_c, _ = _double_integrator(REGISTRY["csmc"].index, _row(CSMCGains()), d, 8.0)
    assert s_c == pytest.approx(-0.05 * d / 2.0, rel=0.02)  # in the layer: K s/Φ = −d
    assert abs(e) < abs(e_c) / 20.0


def test_gains_that_break_the_conditions_are_refused_or_warned() -> None:
    with pytest.raises(ValueError, match=r"STSMCGains\.c2 = 1\.0: must be greater than 1"):
        STSMCGains(c2=1.0)
    with pytest.raises(ValueError, match=r"STSMCGains\.L"):
        STSMCGains(L=(0.5, 0.0))
    with pytest.warns(
        GainWarning, match=r"c1 = 1\.5 < sqrt\(4 \(c2 \+ 1\)/\(c2 - 1\)\) = 9\.165 at c2 = 1\.1"
    ):
        STSMCGains(c1=1.5, c2=1.1)  # Levant's recommended tuning: allowed, the condition is sufficient
    STSMCGains()  # the defaults meet the condition (warnings are errors in the test run)


@pytest.mark.parametrize("label", ["stsmc", "stsmc+do"])
def test_it_completes_the_paper_scenario_and_the_spatial_ones(label: str) -> None:
    r = simulate(paper(duration=0.5), label, seed=0)
    assert r.completed
    assert r.metrics.rms_x < 0.01  # [m]: it starts on the path
    sp = simulate_general(spatial(duration=0.5), label, seed=0)
    assert sp.completed
    assert sp.metrics.rms < 0.05  # [m]
    if label == "stsmc":
        # The pose task: it completes. Without the observer no label tracks its start well (CSMC's
        # RMS over the first 2 s is 0.49 m on seed 0, this one's 0.34 m); with it only nftsmc+do
        # survives that start (csmc+do and ctc+do diverge at 0.33 s on seed 0, stsmc+do at 0.36 s).
        assert simulate_general(spatial(task_dim=6, duration=0.5), label, seed=0).completed
