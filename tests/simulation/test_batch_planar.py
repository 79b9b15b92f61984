"""The planar scenario on the general loop's batch: the planar kernel's records and traces, bit for bit.

The oracle is the planar kernel (:mod:`uvms.simulation.kernel`), alone (``run_spec(...,
kernel="planar")``) and in its batch (the fallback of :mod:`uvms.sweeps.spatial_runs`). The
general loop must give the same floats, not close ones: the parameters and uncertainty weights
that a scenario file sets, the trace a sweep keeps (a point every ``trace_every`` control
samples, NaN after a diverged run's end), every status.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pytest

from uvms.controllers import GainWarning
from uvms.models import ModelSpec
from uvms.scenario import Scenario, paper
from uvms.simulation.closed_loop import RunSpec, resolve, run_spec
from uvms.simulation.outcome import OUTCOME, STATUS_DIVERGED, STATUS_INTERRUPTED, STATUS_OK
from uvms.sweeps.spatial_runs import _planar_kernel_fallback, run_planar_runs

WEIGHTS = (0.0, 2.0, 0.5, 1.5)


@pytest.fixture(autouse=True)
def _quiet_gains() -> Iterator[None]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        yield


def _heavier(sc: Scenario) -> Scenario:
    """Other parameters: a heavier vehicle and a lighter second link."""
    p = sc.params
    links = (p.arm.links[0], replace(p.arm.links[1], mass=6.5))
    return sc.replace(
        params=replace(p, vehicle=replace(p.vehicle, mass=110.0), arm=replace(p.arm, links=links))
    )


def test_other_parameters_and_uncertainty_weights_run_the_planar_kernels_run() -> None:
    base = paper(duration=0.3, uncertainty=0.3)
    cases = [_heavier(base), base.replace(uncertainty_weights=WEIGHTS)]
    cases.append(_heavier(base).replace(uncertainty_weights=WEIGHTS, uncertainty_model="normal"))
    for sc in cases:
        general = sc.to_spatial()  # mapped, not refused (run_spec would fall back silently)
        assert general.uncertainty_weights == sc.uncertainty_weights
        if sc.params != base.params:
            assert isinstance(general.model, ModelSpec)
            assert general.spec().bodies[0].mass == 110.0
        for label, seed in (("csmc", 3), ("nftsmc+do", 4)):
            run = resolve(sc, label, seed=seed)
            one, planar = run_spec(run), run_spec(run, kernel="planar")
            assert one.metrics == planar.metrics
            np.testing.assert_array_equal(one.log, planar.log)
    # the weights reach the controller's model: another draw than without them
    a = run_spec(resolve(base, "csmc", seed=3)).metrics
    assert a != run_spec(resolve(cases[1], "csmc", seed=3)).metrics


def test_weights_without_the_planar_draw_are_refused_by_field() -> None:
    general = paper().to_spatial()
    with pytest.raises(ValueError, match=r"uncertainty_weights = .*needs uncertainty_draw = planar"):
        replace(general, uncertainty_draw="bodies", uncertainty_weights=WEIGHTS)


def _runs() -> list[RunSpec]:
    """Runs of the default, other parameters and weights, a diverging one, and one the mapper refuses."""
    sc = paper(duration=0.25)
    wild = sc.replace(divergence_bound=0.05)  # |ψ̇| or a joint rate passes 0.05 within the run
    offset = sc.replace(initial_offset=(0.02, -0.01))  # no general counterpart yet: the fallback
    return [
        resolve(sc, "csmc", seed=1),
        resolve(_heavier(sc).replace(uncertainty_weights=WEIGHTS), "nftsmc+do", seed=2),
        resolve(wild, "ntsmc", seed=3),
        resolve(offset, "csmc", seed=4),
        resolve(sc.replace(noise=replace(sc.noise, std=(0.02, 0.02, 0.007, 0.0, 0.0))), "ctc", seed=5),
    ]


def test_the_batch_gives_each_run_the_planar_batch_kernels_record_and_trace() -> None:
    runs = _runs()
    every = [7, 7, 5, 7, 250]  # 250 = the run's samples: one point
    batch = run_planar_runs(runs, every)
    points = batch.traces.shape[1]
    assert points == 50  # the most of any run: ceil(250 / 5)
    out, traces = _planar_kernel_fallback(runs, every, points, 0, np.zeros(1, dtype=np.int64))
    assert list(batch.status) == [STATUS_OK, STATUS_OK, STATUS_DIVERGED, STATUS_OK, STATUS_OK]
    for name in OUTCOME.names:
        if name != "rows":  # the planar batch keeps no log
            np.testing.assert_array_equal(batch.out[name], out[name], err_msg=name)
    np.testing.assert_array_equal(batch.traces, traces)  # NaN where the planar kernel has NaN
    ended = int(np.isfinite(batch.traces[2]).sum())
    assert 0 < ended < 50  # the diverged run's trace stops at its end
    assert np.isfinite(batch.traces[4]).sum() == 1


def test_no_trace_and_a_raised_flag() -> None:
    runs = _runs()[:2] + _runs()[3:4]
    batch = run_planar_runs(runs)
    assert batch.traces.shape == (3, 0)
    assert list(batch.status) == [STATUS_OK] * 3
    stopped = run_planar_runs(runs, [7] * 3, stop=np.ones(1, dtype=np.int64))
    assert list(stopped.status) == [STATUS_INTERRUPTED] * 3  # the general runs and the fallback's
