"""Effort metrics: the high-frequency share against an FFT, the IAE and the peak against closed forms."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator

import numpy as np
import pytest

from uvms.controllers import GainWarning
from uvms.errors import SimulationDiverged
from uvms.fields import Invalid
from uvms.metrics import integral_absolute_error, peak_norm
from uvms.scenario import paper
from uvms.simulation import Result
from uvms.simulation.closed_loop import simulate
from uvms.simulation.effort import HF_CUTOFF, hf_share, power_gain

TC = 1e-3  # the paper's control period [s]
T = 20.0  # a whole number of periods of every tone below
t = np.arange(round(T / TC)) * TC


@pytest.fixture(autouse=True)
def _paper_gamma() -> Iterator[None]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        yield


def spectral_share(u: np.ndarray, period: float, cutoff: float) -> float:
    """The outside oracle: ``Σ_{|f| > f_c} |U(f)|² / Σ_f |U(f)|²`` of the discrete Fourier transform."""
    spectrum = np.abs(np.fft.fft(u, axis=0)) ** 2
    f = np.abs(np.fft.fftfreq(u.shape[0], period))
    return float(spectrum[f > cutoff].sum() / spectrum.sum())


def tone(f: float, a: float = 1.0) -> np.ndarray:
    return a * np.sin(2 * np.pi * f * t)


def test_a_tone_well_below_the_cutoff_has_no_high_frequency_share() -> None:
    u = tone(0.5)[:, None]
    assert spectral_share(u, TC, HF_CUTOFF) == pytest.approx(0.0, abs=1e-12)
    share = hf_share(u, TC, HF_CUTOFF)
    assert share == pytest.approx(0.0, abs=2e-4)  # the roll-off lets (f/f_c)⁴ = 1e-4 through
    assert share == pytest.approx(power_gain(0.5, HF_CUTOFF, TC), rel=0.15)  # + the start's transient


def test_a_tone_well_above_the_cutoff_is_all_high_frequency() -> None:
    u = tone(50.0, 3.0)[:, None]
    assert spectral_share(u, TC, HF_CUTOFF) == pytest.approx(1.0, abs=1e-12)
    assert hf_share(u, TC, HF_CUTOFF) == pytest.approx(1.0, abs=1e-3)


def test_a_mixture_has_its_known_share_on_every_component() -> None:
    """Power 1/2 at 1 Hz, 1/8 at 40 Hz and 0.09 at DC on one component, a 25 Hz tone on the other."""
    a = 0.3 + tone(1.0) + tone(40.0, 0.5)
    b = tone(25.0, 2.0)
    u = np.column_stack([a, b])
    known = (0.125 + 2.0) / (0.09 + 0.5 + 0.125 + 2.0)
    assert spectral_share(u, TC, HF_CUTOFF) == pytest.approx(known, rel=1e-9)
    assert hf_share(u, TC, HF_CUTOFF) == pytest.approx(known, abs=2e-3)
    assert hf_share(a[:, None], TC, HF_CUTOFF) == pytest.approx(0.125 / 0.715, abs=2e-3)


@pytest.mark.parametrize("cutoff", [5.0, 200.0])
def test_a_tone_at_the_cutoff_counts_one_half(cutoff: float) -> None:
    """The prewarping puts the −3 dB point exactly at f_c, even close to the Nyquist frequency."""
    assert power_gain(cutoff, cutoff, TC) == pytest.approx(0.5, rel=1e-12)
    assert hf_share(tone(cutoff)[:, None], TC, cutoff) == pytest.approx(0.5, abs=2e-3)


def test_a_constant_has_no_high_frequency_share_and_zero_has_none_at_all() -> None:
    assert hf_share(np.full((1000, 2), 7.0), TC, HF_CUTOFF) == pytest.approx(0.0, abs=1e-20)
    assert math.isnan(hf_share(np.zeros((1000, 2)), TC, HF_CUTOFF))


def test_iae_of_a_sine_and_peak_of_a_circle() -> None:
    """``∫₀ᵀ |A sin(2πft)| dt = 2AT/π`` over whole periods; ``‖(r cos, r sin, c)‖ = √(r² + c²)``."""
    assert integral_absolute_error(tone(0.5, 0.3), TC) == pytest.approx(2 * 0.3 * (T - TC) / np.pi, rel=1e-4)
    circle = np.column_stack([3.0 * np.cos(t), 3.0 * np.sin(t), np.full_like(t, 4.0)])
    assert peak_norm(circle) == pytest.approx(5.0, rel=1e-12)


@pytest.fixture(scope="module")
def logged_run() -> Result:
    """A short CSMC run (chattering under noise) that logs every control sample, dt = control period."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        scenario = paper(duration=2.0, dt=TC, control_period=TC, log_period=TC, initial_offset=(0.02, -0.01))
        return simulate(scenario, "csmc", seed=3)


def test_the_kernel_computes_the_same_share_peak_and_iae_as_its_log(logged_run: Result) -> None:
    result = logged_run
    m = result.metrics
    tau = result.tau_commanded
    assert 0.0 < m.hf_share < 1.0
    assert m.hf_share == pytest.approx(hf_share(np.ascontiguousarray(tau), TC, HF_CUTOFF), rel=1e-9)
    assert m.peak_tau == pytest.approx(peak_norm(tau), rel=1e-12)  # no lag: the applied τ is the command
    error = result.error
    for axis, iae in enumerate((m.iae_x, m.iae_y)):
        logged = integral_absolute_error(error[:, axis], TC)  # the log stops one sample before T
        assert iae == pytest.approx(logged, abs=TC * np.abs(error[:, axis]).max())
        assert iae > 0.0


def test_the_cutoff_is_the_scenarios(logged_run: Result) -> None:
    base = logged_run.scenario
    result = simulate(base.replace(hf_cutoff=50.0), "csmc", seed=3)
    tau = np.ascontiguousarray(result.tau_commanded)
    assert result.metrics.hf_share == pytest.approx(hf_share(tau, TC, 50.0), rel=1e-9)
    assert result.metrics.hf_share < logged_run.metrics.hf_share
    for name in ("rms_x", "iae_y", "control_energy", "peak_tau", "chattering"):  # nothing else moves
        assert getattr(result.metrics, name) == getattr(logged_run.metrics, name)


@pytest.mark.parametrize(
    ("value", "rule"),
    [(0.0, "greater than 0"), (-5.0, "greater than 0"), (500.0, "Nyquist"), (math.inf, "")],
)
def test_a_bad_cutoff_is_refused_with_field_value_and_rule(value: float, rule: str) -> None:
    with pytest.raises(Invalid) as info:
        paper(hf_cutoff=value)
    text = str(info.value)
    assert "hf_cutoff" in text
    assert repr(value) in text
    assert rule in text


def test_the_default_cutoff_at_a_coarse_control_rate_is_not_measured_and_an_explicit_one_refused() -> None:
    coarse = {"dt": 0.01, "control_period": 0.1, "log_period": 0.1, "duration": 2.0}
    scenario = paper(**coarse)  # 5 Hz is the Nyquist frequency of 0.1 s: the default steps aside
    assert math.isnan(scenario.high_frequency_cutoff())
    assert paper().high_frequency_cutoff() == HF_CUTOFF
    try:
        metrics = simulate(scenario, "csmc").metrics
    except SimulationDiverged as exc:
        metrics = exc.result.metrics
    assert math.isnan(metrics.hf_share)
    assert metrics.control_energy > 0
    with pytest.raises(Invalid, match=r"hf_cutoff = 5\.0: must be below the Nyquist frequency"):
        paper(**coarse, hf_cutoff=5.0)
    assert paper(**coarse, hf_cutoff=4.0).high_frequency_cutoff() == 4.0
