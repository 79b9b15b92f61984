"""Thrust allocation inside the spatial closed loop: exact when unsaturated, closer than clipping when not.

The one-wrench properties are in ``tests/model/test_allocation.py``; here they are checked on what
the loop logged, ``τ_commanded`` and ``τ_achieved`` (``B T`` of the allocated, limited thrusts).
The thruster lag is off (``time_constant = 0``), so that the gap between the two is the
allocation's alone. The oracle for clipping is the weighted pseudo-inverse clipped to the limits,
applied in NumPy to the very wrenches the bounded run commanded.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import uvms
from uvms.controllers import GainWarning
from uvms.model.thrusters import Allocation
from uvms.models.spec import THRUSTER_DOFS
from uvms.scenario import spatial
from uvms.scenario.general import ThrusterSettings
from uvms.simulation.general import SpatialResult, simulate_general

FRACTION = 0.15
"""Thrust limits at 15 % of the T200's: the station keeping saturates most of the time, and the
loop still completes. (At 5-8 % it saturates all the time: the bounded allocation still misses
each commanded wrench by less, but the two loops then part ways and command different wrenches.)"""


@pytest.fixture(autouse=True)
def _no_gain_warning() -> None:
    warnings.simplefilter("ignore", GainWarning)


def _run(method: str, fraction: float) -> SpatialResult:
    th = ThrusterSettings(allocation=method, thrust_fraction=fraction, time_constant=0.0)
    try:
        return simulate_general(spatial(duration=2.0, log_period=0.01, thrusters=th), "csmc", seed=0)
    except uvms.errors.SimulationDiverged as exc:  # a saturated run may drift away; its log holds
        return exc.result


def _rows(r: SpatialResult) -> list[int]:
    """The controlled vehicle DOFs as columns of the logged generalized forces."""
    return [THRUSTER_DOFS["free"].index(d) for d in Allocation.of(r.spec).dofs]


def _gap(r: SpatialResult) -> np.ndarray:
    """‖τ_achieved − τ_commanded‖ on the controlled vehicle DOFs, per logged sample [N, N m]."""
    rows = _rows(r)
    return np.asarray(np.linalg.norm(r.tau_achieved[:, rows] - r.tau_commanded[:, rows], axis=1))


@pytest.mark.parametrize("method", ["pseudo-inverse", "bounded"])
def test_without_saturation_the_loop_achieves_the_commanded_force(method: str) -> None:
    r = _run(method, 1.0)
    assert r.completed
    assert r.metrics.saturation_share == 0.0
    assert np.abs(r.tau_commanded[:, _rows(r)]).max() > 1.0  # the thrusters did work
    np.testing.assert_allclose(r.tau_achieved, r.tau_commanded, rtol=0.0, atol=1e-9)
    assert r.metrics.force_gap < 1e-9


def test_bounded_allocation_gets_closer_to_the_commanded_wrench_than_clipping_in_the_loop() -> None:
    clip = _run("pseudo-inverse", FRACTION)
    bounded = _run("bounded", FRACTION)
    for r in (clip, bounded):
        assert r.completed
        assert r.metrics.saturation_share > 0.5, r.metrics  # the comparison is about saturation
    gap_clip, gap_bounded = _gap(clip), _gap(bounded)

    # 1. Sample by sample on the bounded run: clipping the same commanded wrench would miss it by
    #    at least as much (the bounded problem minimises the miss; ε's trade is below 1e-6 N).
    alloc = Allocation.of(bounded.spec)
    lo, hi = FRACTION * alloc.lower, FRACTION * alloc.upper
    tau = bounded.tau_commanded[:, _rows(bounded)]
    T_clip = np.clip(tau @ alloc.pinv.T, lo, hi)
    oracle = np.linalg.norm(T_clip @ alloc.B.T - tau, axis=1)
    assert np.all(gap_bounded <= oracle + 1e-6)
    missed = oracle > 1e-3  # samples where clipping would miss
    assert missed.mean() > 0.3
    assert np.mean(gap_bounded[missed] < 0.5 * oracle[missed]) > 0.5  # by half or more, mostly

    # 2. Over the two runs, each with its own trajectory: the bounded one misses by less.
    assert gap_bounded.mean() < 0.5 * gap_clip.mean(), (gap_bounded.mean(), gap_clip.mean())
    assert bounded.metrics.force_gap < clip.metrics.force_gap


def test_a_wrench_within_reach_is_met_by_the_bounded_allocation_where_clipping_misses_it() -> None:
    """At 20 % of the limits a thruster saturates at times, and the others can still make up for it."""
    clip = _run("pseudo-inverse", 0.2)
    bounded = _run("bounded", 0.2)
    for r in (clip, bounded):
        assert r.completed
        assert r.metrics.saturation_share > 0.05, r.metrics
    assert clip.metrics.force_gap > 0.1
    assert bounded.metrics.force_gap < 1e-6
