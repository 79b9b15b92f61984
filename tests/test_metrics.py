"""Metric definitions against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms import metrics as M
from uvms.metrics import Metrics, l2_norm, rms, total_variation_rate
from uvms.simulation import layout as K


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


def test_the_simulation_places_its_slots_after_the_metrics_own() -> None:
    offsets = (
        "E2", "EMAX", "EM2", "EMMAX", "ENERGY", "TV", "REACH", "SETTLE", "OBS2",
        "IAE", "PEAK2", "HF2", "TAU2", "T_END",
    )  # fmt: skip
    assert all(getattr(K, name) == getattr(M, name) for name in offsets)
    assert K.STATUS == M.SIZE == M.T_END + 1
    assert min(K.STATUS, K.Q_END, K.DQ_END, K.ROWS) >= M.SIZE
    assert K.OUT_SIZE == K.ROWS + 1


def test_from_accumulators_reads_each_measure_from_its_slot() -> None:
    T = 4.0
    out = np.zeros(K.OUT_SIZE)
    out[M.E2 : M.E2 + 2] = (9.0, 16.0)  # ∫ e² dt
    out[M.EMAX : M.EMAX + 2] = (0.5, 0.25)
    out[M.EM2 : M.EM2 + 2] = (36.0, 64.0)
    out[M.EMMAX : M.EMMAX + 2] = (0.75, 0.125)
    out[M.ENERGY] = 7.0
    out[M.TV : M.TV + 5] = (4.0, 8.0, 12.0, 16.0, 20.0)
    out[M.REACH : M.REACH + 2] = (1.5, -1.0)  # −1: never reached
    out[M.SETTLE : M.SETTLE + 2] = (2.0, 3.0)
    out[M.OBS2 : M.OBS2 + 2] = (100.0, 4.0)
    out[M.IAE : M.IAE + 2] = (0.625, 0.375)
    out[M.PEAK2] = 25.0  # max ‖τ‖²
    out[M.HF2] = 1.5
    out[M.TAU2] = 6.0
    out[M.T_END] = T
    out[M.SIZE :] = 99.0  # the simulation's own slots are not read
    m = Metrics.from_accumulators(out, has_observer=True)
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
    without = Metrics.from_accumulators(out, has_observer=False)
    assert math.isnan(without.observer_rms_x)
    assert math.isnan(without.observer_rms_y)
    out[M.TAU2] = 0.0  # τ = 0 throughout: no share
    assert math.isnan(Metrics.from_accumulators(out, has_observer=True).hf_share)


def test_iae_is_the_trapezoid_of_the_absolute_error() -> None:
    assert M.integral_absolute_error([1.0, -3.0, 2.0], 0.5) == pytest.approx(0.5 * (0.5 + 3.0 + 1.0))
