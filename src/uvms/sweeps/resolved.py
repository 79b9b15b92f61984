"""A batch of fully resolved runs on every core: the entry point for studies that pick their own gains.

A sweep's runs come from a grid (:mod:`uvms.sweeps.execute`); a tuning study's come from its
optimizer, each with gains of its own. :func:`run_resolved` takes such runs as
:class:`~uvms.simulation.closed_loop.RunSpec` records (from :func:`~uvms.simulation.closed_loop.resolve`),
packs them as :func:`~uvms.simulation.closed_loop.simulate` does, runs them in one call of the batch
kernel (:func:`uvms.sweeps.batch.run_batch`, ``prange`` over the cores) and returns their measures.
A run's result does not depend on the other runs of its batch nor on the number of threads, so it
is the one :func:`~uvms.simulation.closed_loop.simulate` gives for the same run.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from uvms.metrics import Metrics
from uvms.model.plant import PARAMS, pack
from uvms.simulation.closed_loop import RunSpec, noise_state, nominal_params, pack_config
from uvms.simulation.config import CONFIG
from uvms.simulation.interrupt import call_interruptibly, stop_flag
from uvms.simulation.outcome import OUTCOME, STATUS_INTERRUPTED, STATUS_OK, metrics_of
from uvms.sweeps.batch import run_batch

__all__ = ["Outcome", "run_resolved"]


@dataclass(frozen=True)
class Outcome:
    """What one run of a batch gave: its measures and whether it completed."""

    metrics: Metrics
    completed: bool
    """False if the run diverged (its measures then cover the part it ran, up to ``t_end``)."""
    t_end: float
    """Time the run reached [s]."""


def run_resolved(runs: Sequence[RunSpec]) -> list[Outcome]:
    """Run ``runs`` in one batch on every core and return their outcomes, in order.

    Ctrl-C stops the batch within about a second and raises ``KeyboardInterrupt``; nothing of an
    interrupted batch is returned.
    """
    n = len(runs)
    P = np.empty(n, PARAMS)
    Pn = np.empty(n, PARAMS)
    C = np.empty(n, CONFIG)
    rng = np.empty((n, 4), dtype=np.uint64)
    for i, spec in enumerate(runs):
        C[i] = pack_config(spec)
        # one trace point per run: a study reads the accumulators, not the trace
        C[i]["measures"]["trace_every"] = max(1, spec.scenario.control_samples())
        P[i] = pack(spec.scenario.params)
        Pn[i] = pack(nominal_params(spec.scenario, spec.seed))
        rng[i] = noise_state(spec.seed)
    traces = np.empty((n, 1))
    out = np.zeros(n, OUTCOME)
    flag = stop_flag()
    _, interrupted = call_interruptibly(run_batch, flag, P, Pn, C, rng, traces, out)
    status = out["status"]
    if interrupted or (status == STATUS_INTERRUPTED).any():
        raise KeyboardInterrupt
    return [
        Outcome(
            metrics=metrics_of(out[i], spec.observer_gains is not None),
            completed=bool(status[i] == STATUS_OK),
            t_end=float(out[i]["errors"]["t_end"]),
        )
        for i, spec in enumerate(runs)
    ]
