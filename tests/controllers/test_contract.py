"""Every registered controller runs through one contract; then each one's own rules."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest

from uvms import PlanarUVMS
from uvms.controllers import REGISTRY, STATE_SLOTS, GainWarning, law, sat, sig, surface
from uvms.controllers.base import FORCE, GAIN_SLOTS, ZERO_STATE, axis_view
from uvms.controllers.csmc import CSMCGains
from uvms.controllers.nftsmc import NFTSMCGains
from uvms.controllers.ntsmc import NTSMCGains
from uvms.scenario import planar_paper
from uvms.simulation.closed_loop import simulate
from uvms.simulation.log import columns_of


def _defaults(spec):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return spec.gains()


@pytest.mark.parametrize("key", REGISTRY)
def test_dispatch_reaches_the_controllers_own_surface(key: str) -> None:
    spec = REGISTRY[key]
    g = _defaults(spec).pack()
    assert g.shape == (2, GAIN_SLOTS)
    rng = np.random.default_rng(1)
    for e, ed in [(0.0, 0.0), (1e-9, -1e-9), *rng.normal(scale=0.3, size=(20, 2))]:
        got = surface(spec.index, g[0], float(e), float(ed))
        assert got == spec.surface(g[0], float(e), float(ed))
        assert all(math.isfinite(v) for v in got)
    assert sorted(s.index for s in REGISTRY.values()) == list(range(len(REGISTRY)))


@pytest.mark.parametrize("key", [k for k, s in REGISTRY.items() if s.step is None])
def test_the_law_of_a_memoryless_controller_is_its_surface_and_the_switching_term(key: str) -> None:
    """Without ``step``: ``v = μ̈_d + a + K sat(s, Φ)`` from its own surface, the state untouched."""
    spec = REGISTRY[key]
    g = tuple(float(v) for v in _defaults(spec).pack()[0])
    rng = np.random.default_rng(4)
    for e, ed, dd, *x in rng.normal(scale=0.3, size=(20, 3 + STATE_SLOTS)):
        s, a, ds = spec.surface(g, e, ed)
        state = tuple(x)
        assert law(spec.index, g, state, axis_view(e, ed, dd)) == (s, dd + a + g[0] * sat(s, g[1]), ds, state)


@pytest.mark.parametrize("key", REGISTRY)
def test_the_law_starts_from_zero_state_and_gives_the_surface(key: str) -> None:
    """Every law's ``s`` and ``∂s/∂ė`` are its surface's (the observer and the metrics read them)."""
    spec = REGISTRY[key]
    g = tuple(float(v) for v in _defaults(spec).pack()[0])
    assert len(ZERO_STATE) == STATE_SLOTS
    for e, ed in np.random.default_rng(5).normal(scale=0.3, size=(10, 2)):
        s, v, ds, x = law(spec.index, g, ZERO_STATE, axis_view(e, ed))
        assert (s, ds) == (spec.surface(g, e, ed)[0], spec.surface(g, e, ed)[2])
        assert math.isfinite(v)
        assert len(x) == STATE_SLOTS


@pytest.mark.parametrize("key", REGISTRY)
def test_zero_error_on_the_surface_gives_zero_feedback(key: str) -> None:
    """At e = ė = 0: s = 0 and a = 0, and ∂s/∂ė is the surface's slope there (finite differences)."""
    spec = REGISTRY[key]
    g = _defaults(spec).pack()[0]
    s, a, ds = surface(spec.index, g, 0.0, 0.0)
    assert (s, a) == (0.0, 0.0)
    h = 1e-9
    fd = (surface(spec.index, g, 0.0, h)[0] - surface(spec.index, g, 0.0, -h)[0]) / (2 * h)
    assert ds == pytest.approx(fd, abs=1e-4)


@pytest.mark.parametrize("key", REGISTRY)
def test_surface_is_odd(key: str) -> None:
    spec = REGISTRY[key]
    g = _defaults(spec).pack()[0]
    for e, ed in np.random.default_rng(2).normal(scale=0.5, size=(20, 2)):
        s, a, ds = surface(spec.index, g, e, ed)
        s2, a2, ds2 = surface(spec.index, g, -e, -ed)
        assert s2 == pytest.approx(-s, rel=1e-14, abs=1e-300)
        assert a2 == pytest.approx(-a, rel=1e-14, abs=1e-300)
        assert ds2 == pytest.approx(ds, rel=1e-14)
        assert ds >= 0.0


@pytest.mark.parametrize("key", REGISTRY)
def test_surface_derivative_matches_finite_differences(key: str) -> None:
    """The third output is ∂s/∂ė (what the observer's coupling term uses)."""
    spec = REGISTRY[key]
    g = _defaults(spec).pack()[0]
    for e, ed in np.random.default_rng(3).normal(scale=0.5, size=(10, 2)):
        h = 1e-7
        fd = (surface(spec.index, g, e, ed + h)[0] - surface(spec.index, g, e, ed - h)[0]) / (2 * h)
        assert surface(spec.index, g, e, ed)[2] == pytest.approx(fd, rel=1e-6)


@pytest.mark.parametrize("key", REGISTRY)
def test_command_on_the_path_is_exactly_the_model_feed_forward(key: str) -> None:
    """At t = 0 on the path, at rest, with an exact model and no noise: τ = Jᵀ (Λ μ̈_d + N_μ).

    A force law's (``pid``) is ``τ = Jᵀ u₀``, its own force at e = 0: no model feed-forward.
    """
    scenario = planar_paper(
        noise="off", uncertainty=0.0, current=(0.0, 0.0), disturbance=(0.0,) * 5, duration=0.05
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        result = simulate(scenario, key)
    q0, dq0 = scenario.initial_state()
    model = PlanarUVMS(scenario.params)
    ts = model.task_space(q0, dq0)
    mu_dd = scenario.trajectory.evaluate(0.0)[0, 4:6]
    expected = ts.J.T @ (ts.Lambda @ mu_dd + ts.N_mu)
    if REGISTRY[key].output == FORCE:  # on the path at rest its law's force is K_d c_d μ̇_d (+ r̂ = 0)
        g = result.run.gains
        expected = ts.J.T @ (g[:2, 3] * g[:2, 6] * scenario.trajectory.evaluate(0.0)[0, 2:4])
    frame = result.log_frame()
    logged = frame[columns_of(frame.columns, "tau_cmd")].to_numpy()[0]  # x, y, yaw, then the joints
    assert result.column("tau_X")[0] == logged[0]  # an old planar name still answers
    for name in ("e_x", "e_y", "s_x", "s_y"):  # on the path, at rest: no error, no sliding variable
        assert result.column(name)[0] == 0.0, name
    np.testing.assert_allclose(logged, expected, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(model.end_effector(q0), scenario.trajectory.evaluate(0.0)[0, :2], atol=1e-12)


def test_sig_is_odd_and_finite_for_negative_arguments() -> None:
    for a in (0.3, 1.0 / 3.0, 5.0 / 3.0, 1.4, 2.0):
        for x in (1e-12, 0.3, 2.0, 1e6):
            assert sig(-x, a) == -sig(x, a)
            assert sig(x, a) == pytest.approx(x**a)
            assert math.isfinite(sig(-x, a))
        assert sig(0.0, a) == 0.0


def test_sat_is_the_boundary_layer_of_eq_13() -> None:
    phi = 0.05
    assert sat(0.2, phi) == 1.0
    assert sat(-0.2, phi) == -1.0
    assert sat(0.01, phi) == pytest.approx(0.2)
    assert sat(-0.025, phi) == pytest.approx(-0.5)
    assert sat(phi, phi) == 1.0


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: NFTSMCGains(p=4), r"NFTSMCGains\.p = 4: must be a positive odd integer"),
        (lambda: NFTSMCGains(q=-3), r"NFTSMCGains\.q = -3: must be a positive odd integer"),
        (lambda: NFTSMCGains(p=7, q=3), r"1 < p/q < 2"),
        (lambda: NFTSMCGains(p=3, q=3), r"1 < p/q < 2"),
        (lambda: NFTSMCGains(gamma=1.0), r"NFTSMCGains\.gamma = 1\.0: must be greater than 1"),
        (lambda: NFTSMCGains(alpha=0.0), r"NFTSMCGains\.alpha = 0\.0"),
        (lambda: NFTSMCGains(beta=(8.0, -1.0)), r"NFTSMCGains\.beta"),
        (lambda: NFTSMCGains(K=math.nan), r"NFTSMCGains\.K = nan"),
        (lambda: NTSMCGains(Phi=0), r"NTSMCGains\.Phi = 0"),
        (lambda: NTSMCGains(p=5.0), r"NTSMCGains\.p = 5\.0"),  # type: ignore[arg-type]
        (lambda: CSMCGains(lam=-1), r"CSMCGains\.lam = -1"),
        (lambda: CSMCGains(K=(1.0, 2.0, 3.0)), r"CSMCGains\.K"),  # type: ignore[arg-type]
    ],
)
def test_gains_that_break_a_rule_are_refused(make, match: str) -> None:  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        with pytest.raises(ValueError, match=match):
            make()


def test_gamma_below_p_over_q_warns_but_is_allowed() -> None:
    with pytest.warns(GainWarning, match=r"gamma = 1\.4 <= p/q = 5/3"):
        g = NFTSMCGains()
    assert g.gamma == 1.4
    with warnings.catch_warnings():
        warnings.simplefilter("error", GainWarning)
        NFTSMCGains(gamma=1.8)  # γ > p/q: no warning


def test_quiet_gains_silences_the_gain_warnings_alone_and_only_inside() -> None:
    from uvms.controllers import quiet_gains

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with quiet_gains():
            NFTSMCGains()  # γ = 1.4 <= p/q: said outside, not here
            warnings.warn("another warning", UserWarning, stacklevel=1)
        NFTSMCGains()
    said = [(w.category, str(w.message)) for w in caught]
    assert said[0] == (UserWarning, "another warning")
    assert len(said) == 2
    assert said[1][0] is GainWarning


def test_gain_messages_takes_each_gain_warning_once_and_lets_the_others_pass() -> None:
    from uvms.controllers import gain_messages

    with warnings.catch_warnings(record=True) as outside:
        warnings.simplefilter("always")
        with gain_messages() as said:
            NFTSMCGains()
            NFTSMCGains()  # the same message again
            warnings.warn("another warning", UserWarning, stacklevel=1)
        assert len(said) == 1
        assert "gamma = 1.4 <= p/q = 5/3" in said[0]
        assert [(w.category, str(w.message)) for w in outside] == [(UserWarning, "another warning")]

        def diverging() -> None:
            NFTSMCGains()
            warnings.warn("said before the end", UserWarning, stacklevel=1)
            raise RuntimeError("diverged")

        with (
            pytest.raises(RuntimeError, match="diverged"),
            gain_messages() as kept,
        ):  # the exception passes through
            diverging()
        assert len(kept) == 1
        assert str(outside[-1].message) == "said before the end"


def test_scalar_gains_mean_both_axes() -> None:
    g = replace(CSMCGains(), K=3.0)
    assert g.K == (3.0, 3.0)
    np.testing.assert_array_equal(g.pack()[:, 0], [3.0, 3.0])


def test_the_dispatch_module_is_generated_from_the_registry() -> None:
    """``_dispatch.py`` is what ``python -m uvms.controllers.generate`` writes for the shipped controllers."""
    from uvms.controllers.generate import TARGET, dispatch_source

    assert TARGET.read_text(encoding="utf-8") == dispatch_source(), (
        "run `python -m uvms.controllers.generate` after changing uvms.controllers.SHIPPED"
    )


def test_an_unknown_kernel_index_is_nan_not_another_controller() -> None:
    g = CSMCGains().pack()[0]
    assert all(math.isnan(v) for v in surface(len(REGISTRY), g, 0.1, 0.2))
    assert all(math.isnan(v) for v in surface(-1, g, 0.1, 0.2))
    for index in (len(REGISTRY), -1):
        s, v, ds, x = law(index, g, ZERO_STATE, axis_view(0.1, 0.2))
        assert all(math.isnan(u) for u in (s, v, ds))
        assert x == ZERO_STATE


def test_ctc_is_the_pd_law_of_computed_torque() -> None:
    """S = ė + (k_p/k_d) e, a = k_d ė + k_p e: with K = 0 the command is Λ̂(μ̈_d + k_d ė + k_p e) + N̂_μ."""
    from uvms.controllers.ctc import CTCGains

    g = CTCGains(kp=(4.0, 9.0), kd=(4.0, 6.0)).pack()
    assert g[0, 0] == 0.0  # no switching term
    s, a, ds = surface(REGISTRY["ctc"].index, g[1], 0.3, -0.2)
    assert (s, a, ds) == pytest.approx((-0.2 + 9.0 / 6.0 * 0.3, 6.0 * -0.2 + 9.0 * 0.3, 1.0))
