"""Metric definitions against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms import metrics as M
from uvms.metrics import Metrics, l2_norm, rms, total_variation_rate
from uvms.simulation import effort
from uvms.simulation.outcome import OUTCOME, metrics_of


def test_rms_of_a_sine_is_amplitude_over_root_two() -> None:
    t = np.linspace(0.0, 10.0, 100_001)
    e = 0.3 * np.sin(2 * np.pi * 0.5 * t)
    assert rms(e, t[1] - t[0]) == pytest.approx(0.3 / math.sqrt(2), rel=1e-8)


def test_l2_is_rms_times_root_t() -> None:
    t = np.linspace(0.0, 200.0, 20_001)
    e = 1e-3 * np.cos(t)
    assert l2_norm(e, 0.01) / rms(e, 0.01) == pytest.approx(math.sqrt(200.0))


def test_l2_of_a_constant() -> None:
    assert l2_norm(np.full(101, 2.0), 0.01) == pytest.approx(2.0)


def test_total_variation_rate() -> None:
    u = np.array([0.0, 1.0, -1.0, -1.0, 2.0])
    assert total_variation_rate(u, 2.0) == pytest.approx((1 + 2 + 0 + 3) / 2.0)


def test_the_outcome_is_composed_of_the_components_own_records() -> None:
    assert OUTCOME.fields["errors"][0] == M.ACCUMULATORS
    assert OUTCOME.fields["effort"][0] == effort.ACCUMULATORS
    assert set(OUTCOME.names) == {"errors", "effort", "status", "q_end", "dq_end", "rows"}
    for dtype in (M.ACCUMULATORS, effort.ACCUMULATORS):
        assert all(dtype.fields[name][0].base == np.float64 for name in dtype.names)


def test_from_accumulators_reads_each_measure_from_its_field() -> None:
    T = 4.0
    out = np.zeros(1, OUTCOME)[0]
    acc, eff = out["errors"], out["effort"]
    acc["e2"] = (9.0, 16.0)  # ∫ e² dt
    acc["emax"] = (0.5, 0.25)
    acc["em2"] = (36.0, 64.0)
    acc["emmax"] = (0.75, 0.125)
    eff["energy"] = 7.0
    eff["tv"] = (4.0, 8.0, 12.0, 16.0, 20.0)
    acc["reach"] = (1.5, -1.0)  # −1: never reached
    acc["settle"] = (2.0, 3.0)
    acc["obs2"] = (100.0, 4.0)
    acc["iae"] = (0.625, 0.375)
    eff["peak2"] = 25.0  # max ‖τ‖²
    eff["hf2"] = 1.5
    eff["tau2"] = 6.0
    acc["t_end"] = T
    out["status"], out["q_end"], out["dq_end"], out["rows"] = 99, 99.0, 99.0, 99  # not read
    m = metrics_of(out, has_observer=True)
    direct = Metrics.from_accumulators(out["errors"], out["effort"], has_observer=True)
    np.testing.assert_array_equal(list(m.to_dict().values()), list(direct.to_dict().values()))
    assert (m.l2_x, m.l2_y, m.rms_x, m.rms_y) == (3.0, 4.0, 1.5, 2.0)  # RMS = L2 / √T
    assert (m.max_x, m.max_y, m.max_meas_x, m.max_meas_y) == (0.5, 0.25, 0.75, 0.125)
    assert (m.l2_meas_x, m.l2_meas_y, m.rms_meas_x, m.rms_meas_y) == (6.0, 8.0, 3.0, 4.0)
    assert m.control_energy == 7.0
    assert (m.iae_x, m.iae_y) == (0.625, 0.375)
    assert m.peak_tau == 5.0
    assert m.hf_share == 0.25
    tv = (
        m.chattering_tau_x,
        m.chattering_tau_y,
        m.chattering_tau_psi,
        m.chattering_tau_1,
        m.chattering_tau_2,
    )
    assert tv == (1.0, 2.0, 3.0, 4.0, 5.0)  # total variation per second
    assert m.chattering == 15.0
    assert m.reach_time_x == 1.5
    assert math.isnan(m.reach_time_y)
    assert (m.settle_time_x, m.settle_time_y) == (2.0, 3.0)
    assert (m.observer_rms_x, m.observer_rms_y) == (5.0, 1.0)
    assert m.duration == T
    without = metrics_of(out, has_observer=False)
    assert math.isnan(without.observer_rms_x)
    assert math.isnan(without.observer_rms_y)
    eff["tau2"] = 0.0  # τ = 0 throughout: no share
    assert math.isnan(metrics_of(out, has_observer=True).hf_share)


def test_iae_is_the_trapezoid_of_the_absolute_error() -> None:
    assert M.integral_absolute_error([1.0, -3.0, 2.0], 0.5) == pytest.approx(0.5 * (0.5 + 3.0 + 1.0))
