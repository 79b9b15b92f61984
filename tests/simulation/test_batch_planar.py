"""The planar scenario on the general loop's batch: each run's records and trace, bit for bit its single run.

The batch (:func:`uvms.simulation.batch.simulate_batch` of the mapped runs,
:func:`uvms.simulation.one_loop.general_run_of`: what a planar sweep's chunk runs) must give each run the
floats its single run gives (:func:`uvms.simulation.general.run_general`, the one loop, itself held
against the C yardstick in ``test_yardstick.py``), not close ones: the parameters and uncertainty weights that
a scenario file sets (mapped onto ``from_planar_params``, whose dynamics ``tests/model/
test_multibody_planar.py`` holds against the core), the trace a sweep keeps (a point every
``trace_every`` control samples, NaN after a diverged run's end: the single run's ``‖e‖`` logged at
that period), every status.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pytest

from uvms.controllers import GainWarning
from uvms.model.multibody.backend import PLANAR
from uvms.model.multibody.tables import compile_spec
from uvms.models import ModelSpec
from uvms.models.planar import planar_params
from uvms.scenario import Scenario, planar_paper
from uvms.simulation.batch import BatchResult, simulate_batch
from uvms.simulation.closed_loop import RunSpec, resolve, run_spec
from uvms.simulation.general import run_records, run_result
from uvms.simulation.kernel import STATUS
from uvms.simulation.one_loop import general_run_of

STATUS_OK, STATUS_DIVERGED, STATUS_INTERRUPTED = (
    STATUS["completed"],
    STATUS["diverged"],
    STATUS["interrupted"],
)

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


def test_other_parameters_and_uncertainty_weights_map_onto_the_planar_backend() -> None:
    base = planar_paper(duration=0.3, uncertainty=0.3)
    cases = [_heavier(base), base.replace(uncertainty_weights=WEIGHTS)]
    cases.append(_heavier(base).replace(uncertainty_weights=WEIGHTS, uncertainty_model="normal"))
    for sc in cases:
        general = sc.to_general()  # mapped, not refused
        assert general.uncertainty_weights == sc.uncertainty_weights
        assert planar_params(general.spec()) == sc.params  # the machine is these parameters' plant
        assert compile_spec(general.spec()).info[0]["backend"] == PLANAR  # on the closed forms' backend
        if sc.params != base.params:
            assert isinstance(general.model, ModelSpec)
            assert general.spec().bodies[0].mass == 110.0
    # the weights reach the controller's model: another draw than without them
    a = run_spec(resolve(base, "csmc", seed=3)).metrics
    assert a != run_spec(resolve(cases[1], "csmc", seed=3)).metrics


def test_weights_without_the_planar_draw_are_refused_by_field() -> None:
    general = planar_paper().to_general()
    with pytest.raises(ValueError, match=r"uncertainty_weights = .*needs uncertainty_draw = planar"):
        replace(general, uncertainty_draw="bodies", uncertainty_weights=WEIGHTS)


def _runs() -> list[RunSpec]:
    """Runs of the default, other parameters and weights, a diverging one, an initial offset, noise."""
    sc = planar_paper(duration=0.25)
    wild = sc.replace(divergence_bound=0.05)  # |ψ̇| or a joint rate passes 0.05 within the run
    offset = sc.replace(initial_offset=(0.02, -0.01))
    return [
        resolve(sc, "csmc", seed=1),
        resolve(_heavier(sc).replace(uncertainty_weights=WEIGHTS), "nftsmc+do", seed=2),
        resolve(wild, "ntsmc", seed=3),
        resolve(offset, "csmc", seed=4),
        resolve(sc.replace(noise=replace(sc.noise, std=(0.02, 0.02, 0.007, 0.0, 0.0))), "ctc", seed=5),
    ]


def _logged(run: RunSpec, every: int) -> RunSpec:
    """``run`` logging every ``every`` control periods (what a sweep does for its trace)."""
    sc = run.scenario
    return replace(run, scenario=sc.replace(log_period=every * sc.control_period))


def _batch(runs: list[RunSpec], every: list[int], **options: object) -> BatchResult:
    return simulate_batch(
        [general_run_of(_logged(r, k)) for r, k in zip(runs, every, strict=True)], **options
    )  # type: ignore[arg-type]


def test_the_batch_gives_each_run_its_single_runs_record_and_trace() -> None:
    runs = _runs()
    every = [7, 7, 5, 7, 250]  # 250 = the run's samples: one point
    batch = _batch(runs, every, keep_logs=False, trace=True)
    points = batch.traces.shape[1]
    assert points == 50  # the most of any run: ceil(250 / 5)
    assert list(batch.status) == [STATUS_OK, STATUS_OK, STATUS_DIVERGED, STATUS_OK, STATUS_OK]
    for i, (run, k) in enumerate(zip(runs, every, strict=True)):
        alone = general_run_of(_logged(run, k))  # the single run, logged at the trace's period
        status, C, records, out = run_records(alone)
        single = run_result(alone, C, records, out)
        assert status == batch.status[i]
        got = batch.results[i]
        assert got is not None
        np.testing.assert_equal(
            got.metrics.to_dict(), single.metrics.to_dict(), err_msg=f"run {i}"
        )  # bit for bit
        assert (got.status, got.t_end) == (single.status, single.t_end)
        np.testing.assert_array_equal(got.q_end, single.q_end)
        np.testing.assert_array_equal(got.v_end, single.v_end)
        e = single.error
        norm = np.sqrt(e[:, 0] ** 2 + e[:, 1] ** 2)  # the kernel's sqrt(e_x² + e_y²)
        np.testing.assert_array_equal(batch.traces[i, : norm.size], norm, err_msg=f"run {i}")
        # a diverged run's trace and log keep the point at the start of the period it diverged in
        end = norm.size
        assert np.isfinite(batch.traces[i, :end]).all()
        assert np.isnan(batch.traces[i, end:]).all()  # NaN after the run's last point
    ended = int(np.isfinite(batch.traces[2]).sum())
    assert 0 < ended < 50  # the diverged run's trace stops at its end
    assert np.isfinite(batch.traces[4]).sum() == 1


def test_no_trace_and_a_raised_flag() -> None:
    runs = _runs()[:2] + _runs()[3:4]
    batch = _batch(runs, [7] * 3, keep_logs=False)
    assert batch.traces.shape == (3, 0)
    assert list(batch.status) == [STATUS_OK] * 3
    stopped = _batch(runs, [7] * 3, trace=True, stop=np.ones(1, dtype=np.int64))
    assert list(stopped.status) == [STATUS_INTERRUPTED] * 3
