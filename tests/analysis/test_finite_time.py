"""Finite-time analysis (EQUATIONS.md §3, eq. 14 and 16) against its integral, an ODE and the closed loop.

The closed form (16) is held against: the integral it comes from; a 30-digit evaluation of ₂F₁
(mpmath); the NTSMC limit α → ∞ with its first-order correction; exact scaling laws; an ODE
integration of the surface dynamics; and, most importantly, the package's own closed loop started on
the NFTSMC surface with an exact model, where the only departure from the ideal surface dynamics is
the control's zero-order hold, so the discrepancy must be a few control periods and halve with them.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from uvms.analysis import (
    ntsmc_settling_time,
    reaching_time_bound,
    settling_time,
    settling_time_integral,
    surface_velocity,
)
from uvms.controllers import GainWarning, NFTSMCGains
from uvms.controllers.nftsmc import surface
from uvms.scenario import paper
from uvms.simulation.closed_loop import Result, simulate

PAPER = (5.4, 8.0, 1.4, 5, 3)
"""The paper's (α, β, γ, p, q) (Section 4; NFTSMCGains' defaults)."""

GAIN_SETS = [
    pytest.param(PAPER, id="paper"),
    pytest.param((1.0, 2.0, 2.0, 5, 3), id="gamma>p/q"),
    pytest.param((0.3, 20.0, 1.7, 7, 5), id="p/q=7/5"),
    pytest.param((50.0, 1.0, 3.0, 9, 5), id="p/q=9/5"),
    pytest.param((0.05, 8.0, 1.1, 15, 11), id="gamma-near-1"),
]


# --- closed form against integral and references --------------------------------------------------


@pytest.mark.parametrize("gains", GAIN_SETS)
def test_closed_form_matches_the_integral(gains: tuple[float, float, float, int, int]) -> None:
    X = np.geomspace(1e-4, 10.0, 41)
    closed = np.array([settling_time(x, *gains) for x in X])
    integral = np.array([settling_time_integral(x, *gains) for x in X])
    np.testing.assert_allclose(closed, integral, rtol=1e-12, atol=0.0)


def test_closed_form_matches_a_30_digit_hypergeometric() -> None:
    """Independent reference: mpmath's ₂F₁ at 30 digits, including where scipy's hyp2f1 gives NaN."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 30

    def reference(X: float, alpha: float, beta: float, gamma: float, p: int, q: int) -> float:
        r = mp.mpf(q) / p
        b = mp.mpf(p - q) / (p * (mp.mpf(gamma) - 1))
        z = -(mp.mpf(X) ** (mp.mpf(gamma) - 1)) / alpha
        return float(
            mp.mpf(beta) ** (-r) * mp.mpf(p) / (p - q) * mp.mpf(X) ** (1 - r) * mp.hyp2f1(r, b, 1 + b, z)
        )

    cases = [
        (0.05, *PAPER),
        (0.2, *PAPER),
        (3.0, 1.0, 2.0, 2.0, 5, 3),
        (1.0, 1e-3, 8.0, 1.001, 5, 3),  # b = 400, z ≈ −1000: scipy's hyp2f1 returns NaN (fallback)
    ]
    for X, *gains in cases:
        ref = reference(X, *gains)  # type: ignore[arg-type]
        assert settling_time(X, *gains) == pytest.approx(ref, rel=1e-13)  # type: ignore[arg-type]
        assert settling_time_integral(X, *gains) == pytest.approx(ref, rel=1e-13)  # type: ignore[arg-type]


@pytest.mark.parametrize("X", [1e-4, 0.05, 10.0])
def test_ntsmc_time_is_the_integral_without_the_fast_term(X: float) -> None:
    """NTSMC's ``β^(−q/p) (p/(p−q)) X^(1−q/p)`` against the quadrature of (16) with α⁻¹ = 1e-300."""
    _, beta, gamma, p, q = PAPER
    assert ntsmc_settling_time(X, beta, p, q) == pytest.approx(
        settling_time_integral(X, 1e300, beta, gamma, p, q), rel=1e-13
    )


def test_zero_error_takes_no_time() -> None:
    assert settling_time(0.0, *PAPER) == 0.0
    assert settling_time_integral(0.0, *PAPER) == 0.0
    assert ntsmc_settling_time(0.0, 8.0, 5, 3) == 0.0
    assert surface_velocity(0.0, *PAPER) == 0.0


# --- limits and scaling ----------------------------------------------------------------------------


@pytest.mark.parametrize("X", [1e-3, 0.05, 2.0])
def test_ntsmc_is_the_limit_alpha_to_infinity(X: float) -> None:
    """``₂F₁(a, b; c; z) = 1 + (ab/c) z + O(z²)``: t_s/t_ntsmc − 1 → −(r b/(1+b)) X^(γ−1)/α."""
    _, beta, gamma, p, q = PAPER
    r, b = q / p, (p - q) / (p * (gamma - 1.0))
    t_ntsmc = ntsmc_settling_time(X, beta, p, q)
    for alpha in (1e4, 1e6, 1e8):
        first_order = -(r * b / (1.0 + b)) * X ** (gamma - 1.0) / alpha
        deficit = settling_time(X, alpha, beta, gamma, p, q) / t_ntsmc - 1.0
        assert deficit == pytest.approx(first_order, rel=1e-3)
    assert settling_time(X, 1e300, beta, gamma, p, q) == pytest.approx(t_ntsmc, rel=1e-15)


@pytest.mark.parametrize("gains", GAIN_SETS)
def test_settling_time_increases_with_X_and_beats_ntsmc(gains: tuple[float, float, float, int, int]) -> None:
    _, beta, _, p, q = gains
    X = np.geomspace(1e-6, 1e3, 200)
    t = np.array([settling_time(x, *gains) for x in X])
    assert np.all(np.diff(t) > 0)
    t_ntsmc = np.array([ntsmc_settling_time(x, beta, p, q) for x in X])
    assert np.all(t < t_ntsmc)  # the fast term only adds to |ė|


def test_time_from_infinity_is_finite_only_for_gamma_above_p_over_q() -> None:
    """The paper's condition γ > p/q (EQUATIONS.md §3) is what bounds t_s over all X.

    For large τ the integrand of (16) is ``β^(−r) α^r τ^(−γr)`` (r = q/p). If γr > 1 the time from
    infinity is the Beta integral ``t_∞ = β^(−r) α^b Γ(b) Γ(r−b) / ((γ−1) Γ(r))``, b = (1−r)/(γ−1), and
    ``t_∞ − t_s(X) → β^(−r) α^r X^(1−γr)/(γr−1)``; if γr < 1 (the paper's γ = 1.4 < 5/3) t_s grows
    without bound, as X^(1−γr).
    """
    alpha, beta, gamma, p, q = 5.4, 8.0, 2.0, 5, 3
    r = q / p
    b = (1.0 - r) / (gamma - 1.0)
    t_inf = beta ** (-r) * alpha**b * math.gamma(b) * math.gamma(r - b) / ((gamma - 1.0) * math.gamma(r))
    for X in (1e8, 1e12):
        tail = beta ** (-r) * alpha**r * X ** (1.0 - gamma * r) / (gamma * r - 1.0)
        assert t_inf - settling_time(X, alpha, beta, gamma, p, q) == pytest.approx(tail, rel=1e-6)
    alpha, beta, gamma, p, q = PAPER
    r = q / p
    k = 1.0 - gamma * r  # 0.16
    X1, X2 = 1e16, 1e24  # far enough that the linear term e is negligible (α / X^(γ−1) < 1e-6)
    growth = settling_time(X2, *PAPER) - settling_time(X1, *PAPER)
    assert growth == pytest.approx(beta ** (-r) * alpha**r * (X2**k - X1**k) / k, rel=1e-5)


@pytest.mark.parametrize("gains", GAIN_SETS)
def test_scaling_laws(gains: tuple[float, float, float, int, int]) -> None:
    """τ = kσ in (16): t_s(kX; α, β) = k^(1−q/p) t_s(X; α k^(1−γ), β); and t_s ∝ β^(−q/p)."""
    alpha, beta, gamma, p, q = gains
    r = q / p
    for X, k in ((0.05, 4.0), (0.3, 0.01), (2.0, 37.0)):
        lhs = settling_time(k * X, alpha, beta, gamma, p, q)
        rhs = k ** (1.0 - r) * settling_time(X, alpha * k ** (1.0 - gamma), beta, gamma, p, q)
        assert lhs == pytest.approx(rhs, rel=1e-12)
        lam = 3.7
        scaled = settling_time(X, alpha, lam * beta, gamma, p, q)
        assert scaled == pytest.approx(lam ** (-r) * settling_time(X, *gains), rel=1e-13)


# --- the surface velocity and the ODE check --------------------------------------------------------


@pytest.mark.parametrize("e", [-0.3, -1e-6, 1e-9, 0.05, 2.0])
def test_surface_velocity_puts_the_error_on_the_controllers_surface(e: float) -> None:
    """The controller's own s (uvms.controllers.nftsmc.surface, eq. 10) vanishes at (e, ė)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        g = NFTSMCGains()
    row = g.pack()[0]
    ed = surface_velocity(e, *PAPER)
    s, _, _ = surface(row, e, ed)
    assert abs(s) <= 1e-15 * max(1.0, abs(e))
    assert math.copysign(1.0, ed) == -math.copysign(1.0, e)
    assert surface_velocity(-e, *PAPER) == -ed


@pytest.mark.parametrize("X", [1e-3, 0.05, 0.2, 3.0])
@pytest.mark.parametrize("gains", [GAIN_SETS[0], GAIN_SETS[1], GAIN_SETS[2]])
def test_surface_dynamics_ode_reaches_zero_at_the_settling_time(
    X: float, gains: tuple[float, float, float, int, int]
) -> None:
    """ė = surface_velocity(e) from e(0) = X, stopped at e = 1e-12: t = t_s(X) − t_s(1e-12).

    The right-hand side is not Lipschitz at 0 (ė ∝ e^(q/p) near it), which limits DOP853 to ~1e-9
    relative here (measured: 2e-9 worst, 1e-11 for the paper's gains), whatever its tolerance.
    """
    stop = 1e-12

    def hit(t: float, y: np.ndarray) -> float:
        return float(y[0]) - stop

    hit.terminal = True  # type: ignore[attr-defined]
    t_s = settling_time(X, *gains)
    sol = solve_ivp(
        lambda t, y: [surface_velocity(float(y[0]), *gains)],
        (0.0, 2.0 * t_s),
        [X],
        method="DOP853",
        rtol=1e-12,
        atol=1e-16,
        events=hit,
    )
    assert sol.status == 1  # stopped by the event
    expected = t_s - settling_time(stop, *gains)
    assert sol.t_events[0][0] == pytest.approx(expected, rel=1e-8)


# --- reaching time (14) and input checks ------------------------------------------------------------


def test_reaching_time_bound() -> None:
    assert reaching_time_bound(0.1, 2.0) == pytest.approx(0.05)
    assert reaching_time_bound(-0.1, 2.0) == pytest.approx(0.05)
    assert reaching_time_bound(0.0, 2.0) == 0.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"X": -0.1}, r"X = -0\.1: the rule is X >= 0"),
        ({"X": math.inf}, r"X = inf: must be a finite"),
        ({"X": math.nan}, r"X = nan: must be a finite"),
        ({"X": "1"}, r"X = '1': must be a finite"),
        ({"alpha": 0.0}, r"alpha = 0\.0: the rule is alpha > 0"),
        ({"beta": -8.0}, r"beta = -8\.0: the rule is beta > 0"),
        ({"gamma": 1.0}, r"gamma = 1\.0: the rule is gamma > 1"),
        ({"p": 4}, r"p = 4: must be a positive odd integer"),
        ({"p": 5.0}, r"p = 5\.0: must be a positive odd integer"),
        ({"q": True}, r"q = True: must be a positive odd integer"),
        ({"q": -3}, r"q = -3: must be a positive odd integer"),
        ({"p": 3, "q": 3}, r"p/q = 3/3 = 1: the rule is 1 < p/q < 2"),
        ({"p": 7, "q": 3}, r"p/q = 7/3 = 2\.33333: the rule is 1 < p/q < 2"),
    ],
)
def test_bad_arguments_are_refused_by_name(kwargs: dict[str, object], match: str) -> None:
    args: dict[str, object] = dict(
        zip(("X", "alpha", "beta", "gamma", "p", "q"), (0.05, *PAPER), strict=True)
    )
    args.update(kwargs)
    for f in (settling_time, settling_time_integral):
        with pytest.raises(ValueError, match=match):
            f(**args)  # type: ignore[arg-type]
    if "alpha" not in kwargs and "gamma" not in kwargs:
        with pytest.raises(ValueError, match=match):
            ntsmc_settling_time(args["X"], args["beta"], args["p"], args["q"])  # type: ignore[arg-type]
    if "X" not in kwargs:
        with pytest.raises(ValueError, match=match):
            surface_velocity(0.05, *(args[k] for k in ("alpha", "beta", "gamma", "p", "q")))  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("s0", "K", "match"),
    [(math.nan, 2.0, r"s0 = nan"), (0.1, 0.0, r"K = 0\.0: the rule is K > 0"), (0.1, -1.0, r"K = -1\.0")],
)
def test_reaching_time_bound_refuses(s0: float, K: float, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        reaching_time_bound(s0, K)


def test_surface_velocity_refuses_a_non_finite_error() -> None:
    with pytest.raises(ValueError, match=r"e = inf: must be a finite"):
        surface_velocity(math.inf, *PAPER)


# --- the closed loop: the package's NFTSMC started on its surface -----------------------------------


@dataclass(frozen=True)
class Run:
    Tc: float
    t: np.ndarray
    e_x: np.ndarray
    e_y: np.ndarray
    s_x: np.ndarray


def _closed_loop(X: float, Tc: float) -> Run:
    """The paper's NFTSMC, exact model, no current, disturbance or noise, from e = X on s = 0.

    ``e = μ_d − μ`` with ``μ_d(0) = μ(0) + X``: ``initial_offset = (−X, 0)``. ``ė(0) = μ̇_d(0) − μ̇(0)``
    with ``μ̇_d(0) = 0`` (the paper path starts at rest), so ``μ̇(0) = −surface_velocity(X)``.
    ``dt = control_period = log_period = Tc``: every sample is logged.
    """
    alpha, beta, gamma, p, q = PAPER
    sc = paper(
        noise="off",
        uncertainty=0.0,
        current=(0.0, 0.0),
        disturbance=(0.0,) * 5,
        initial_offset=(-X, 0.0),
        initial_velocity=(-surface_velocity(X, *PAPER), 0.0),
        duration=settling_time(X, *PAPER) + 0.05,
        dt=Tc,
        control_period=Tc,
        log_period=Tc,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)  # the paper's γ = 1.4 <= p/q = 5/3, by design
        gains = NFTSMCGains()
        r: Result = simulate(sc, "nftsmc", seed=0, gains=gains)
    assert (gains.alpha[0], gains.beta[0], gains.gamma, gains.p, gains.q) == (alpha, beta, gamma, p, q)
    return Run(Tc, r.t, r.error[:, 0].copy(), r.error[:, 1].copy(), r.column("s_x").copy())


def _first_below(run: Run, threshold: float) -> float:
    """First time |e_x| < threshold, interpolated linearly between the logged control samples."""
    k = int(np.argmax(np.abs(run.e_x) < threshold))
    assert k > 0, "never fell below the threshold"
    e0, e1 = run.e_x[k - 1], run.e_x[k]
    return float(run.t[k - 1] + (run.t[k] - run.t[k - 1]) * (e0 - threshold) / (e0 - e1))


def _ideal(X: float, times: np.ndarray) -> np.ndarray:
    """e(t) on the ideal surface s = 0: the ODE ė = surface_velocity(e), e(0) = X."""
    sol = solve_ivp(
        lambda t, y: [surface_velocity(float(y[0]), *PAPER)],
        (0.0, float(times[-1])),
        [X],
        method="DOP853",
        rtol=1e-12,
        atol=1e-16,
        t_eval=times,
    )
    assert sol.success
    return np.asarray(sol.y[0])


OFFSET_RATE = 0.1
"""Bound [m/s] on the zero-order hold's surface offset per unit control period (see below)."""


@pytest.mark.parametrize("X", [0.05, 0.2])
def test_closed_loop_on_the_surface_settles_in_the_predicted_time(X: float) -> None:
    """The real closed loop follows (16) to within the zero-order hold's O(T_c) error.

    With the exact model and no disturbance the law (12) makes ṡ = 0 at every control sample; between
    samples the held command lags the ideal one by ~ ȧ T_c/2 (a the equivalent-control term, |ȧ| ≈
    12-15 m/s³ over the first half of the run), which the boundary layer balances at |s| ~ (Φ/K) |ȧ|
    T_c/2 ≈ 0.15 m/s · T_c: a surface offset first order in T_c (measured 0.078 m/s · T_c at X = 0.05 m,
    0.085 at X = 0.2 m, i.e. 8e-6 m at T_c = 1e-4 s). Hence:

    - the threshold is 1 % of X: its remaining ideal time (0.034 s = 340 T_c at X = 0.05 m) is long
      against T_c and it lies far above the offset. Thresholds near or below the offset are never
      crossed (1e-5 X = 5e-7 m is not): the error stalls near the offset, because inside the boundary
      layer the restoring rate (∂s/∂ė) K/Φ = β⁻¹ (p/q) |ė|^(p/q−1) K/Φ vanishes with ė;
    - the crossing time matches t_s(X) − t_s(threshold) within 3 T_c (measured 1.57 T_c at X = 0.05 m,
      0.64 T_c at X = 0.2 m), e_x(t) matches the ideal ODE within 0.1 m/s · T_c (measured 0.066) and
      |s_x| stays below 0.1 m/s · T_c;
    - all three discrepancies halve when T_c halves (dt = T_c): they come from the sampling. A model or
      set-up error does not shrink so: 2 % parameter uncertainty, a 0.1 N disturbance, a 1 % error in
      the initial velocity or a 0.01 m/s current each fail this test.
    """
    threshold = 1e-2 * X
    predicted = settling_time(X, *PAPER) - settling_time(threshold, *PAPER)
    times = np.array([0.25, 0.5, 0.75, 0.9]) * settling_time(X, *PAPER)

    def discrepancies(run: Run) -> tuple[float, float, float]:
        k = np.rint(times / run.Tc).astype(int)
        np.testing.assert_allclose(run.t[k], times, atol=0.51 * run.Tc)
        dt_cross = abs(_first_below(run, threshold) - predicted)
        de = float(np.abs(run.e_x[k] - _ideal(X, run.t[k])).max())
        return dt_cross, de, float(np.abs(run.s_x).max())

    coarse, fine = _closed_loop(X, 1e-4), _closed_loop(X, 5e-5)
    # The conventions: e_x(0) = +X exactly on the surface, and the y axis stays at rest.
    assert coarse.e_x[0] == pytest.approx(X, rel=1e-12)
    assert abs(coarse.s_x[0]) <= 1e-12
    assert np.abs(coarse.e_y).max() <= 1e-6 * X

    d_coarse, d_fine = discrepancies(coarse), discrepancies(fine)
    dt_cross, de, s_max = d_coarse
    assert dt_cross <= 3.0 * coarse.Tc, f"crossing off by {dt_cross / coarse.Tc:.2f} control periods"
    assert de <= OFFSET_RATE * coarse.Tc, f"e_x off the ideal surface dynamics by {de:.3g} m"
    assert s_max <= OFFSET_RATE * coarse.Tc, f"|s_x| reached {s_max:.3g} m"
    ratios = np.array(d_coarse) / np.array(d_fine)
    np.testing.assert_allclose(ratios, 2.0, rtol=0.15, err_msg="discrepancies must be first order in T_c")
