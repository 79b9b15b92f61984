"""Metric definitions against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms import metrics as M
from uvms.metrics import Metrics, l2_norm, rms, total_variation_rate
from uvms.scenario import paper
from uvms.simulation import kernel as SK
from uvms.simulation.general import SpatialMetrics, pack_general, resolve_general, run_result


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


def _read(label: str, **fields: object) -> Metrics:
    """The one reader's metrics (:func:`~uvms.simulation.general.run_result`) of a hand-filled record.

    The run is the paper's on ``paper-planar`` (m = 2 task axes, nv = 5 coordinates); ``fields``
    set the kernel's ``OUT`` accumulators by name (the first entries of a per-axis one).
    """
    run = resolve_general(paper(duration=4.0).to_general(), label)
    C = pack_general(run)[0]
    out = np.zeros(1, SK.OUT)
    for name, value in fields.items():
        if out[0][name].shape:
            out[0][name][: len(value)] = value  # type: ignore[arg-type]
        else:
            out[0][name] = value
    return run_result(run, C, np.zeros(0, SK.LOG), out).metrics


ACCUMULATED: dict[str, object] = {
    "t_end": 4.0,
    "e2": (9.0, 16.0),  # ∫ e² dt
    "e_abs_max": (0.5, 0.25),
    "em2": (36.0, 64.0),
    "em_max": (0.75, 0.125),
    "energy": 7.0,
    "tv": (4.0, 8.0, 12.0, 16.0, 20.0),  # Σ_k |Δτ_i| per coordinate
    "reach": (1.5, -1.0),  # −1: never reached
    "settle": (2.0, 3.0),
    "obs2": (100.0, 4.0),
    "iae": (0.625, 0.375),
    "peak2": 25.0,  # max ‖τ‖²
    "hf2": 1.5,
    "tau2": 6.0,
}


def test_the_one_reader_reads_each_measure_from_its_accumulator() -> None:
    m = _read("csmc+do", **ACCUMULATED)
    assert (m.l2_axes, m.rms_axes) == ((3.0, 4.0), (1.5, 2.0))  # RMS = L2 / √T
    assert m.rms == 2.5  # of the norm: sqrt((9 + 16) / 4)
    assert (m.max_axes, m.max_meas_axes) == ((0.5, 0.25), (0.75, 0.125))
    assert (m.l2_meas_axes, m.rms_meas_axes) == ((6.0, 8.0), (3.0, 4.0))
    assert m.control_energy == 7.0
    assert m.iae_axes == (0.625, 0.375)
    assert m.peak_tau == 5.0
    assert m.hf_share == 0.25
    assert m.chattering_axes == (1.0, 2.0, 3.0, 4.0, 5.0)  # total variation per second [N/s]
    assert m.chattering == 15.0
    assert m.reach_time_axes[0] == 1.5
    assert math.isnan(m.reach_time_axes[1])
    assert m.settle_time_axes == (2.0, 3.0)
    assert m.observer_rms_axes == (5.0, 1.0)
    without = _read("csmc", **ACCUMULATED)
    assert all(math.isnan(x) for x in without.observer_rms_axes)
    assert math.isnan(_read("csmc+do", **{**ACCUMULATED, "tau2": 0.0}).hf_share)  # τ = 0: no share


def test_to_dict_names_each_axis_as_table_1_does() -> None:
    d = _read("csmc+do", **ACCUMULATED).to_dict()
    assert (d["rms_x"], d["rms_y"], d["l2_x"], d["iae_y"], d["observer_rms_x"]) == (1.5, 2.0, 3.0, 0.375, 5.0)
    assert d["chattering_axes"] == [1.0, 2.0, 3.0, 4.0, 5.0]  # one field, a list per coordinate
    assert not any(k.endswith("_axes") and k != "chattering_axes" for k in d)
    assert "rms_z" not in d  # the task's two axes only
    m = _read("csmc+do", **ACCUMULATED)
    assert (m.rms_x, m.l2_y, m.iae_y) == (1.5, 4.0, 0.375)  # Table 1's names, as attributes too
    with pytest.raises(AttributeError, match="rms_z"):
        _ = m.rms_z  # the task's two axes only
    assert SpatialMetrics is Metrics  # the old name stays


def test_iae_is_the_trapezoid_of_the_absolute_error() -> None:
    assert M.integral_absolute_error([1.0, -3.0, 2.0], 0.5) == pytest.approx(0.5 * (0.5 + 3.0 + 1.0))
