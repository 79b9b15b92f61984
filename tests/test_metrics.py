"""Metric definitions against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms.metrics import l2_norm, rms, total_variation_rate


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
