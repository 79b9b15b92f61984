"""FALLBACK, to be removed: the planar batch kernel, for the planar runs the general loop cannot hold yet.

Only :func:`uvms.sweeps.spatial_runs._planar_kernel_fallback` calls it: runs whose scenario
:meth:`~uvms.scenario.Scenario.to_spatial` refuses (an initial offset or velocity, actuator limits
or lag, a null-space posture). Every other run of a sweep or a study goes through the general
loop's batch (:mod:`uvms.simulation.batch`). This module goes when those settings map.

Each run is :func:`uvms.simulation.kernel.run` on its records of the input arrays (a record is a
pointer into its array, with no reference count) and on private work arrays; runs share nothing,
so the result of a run does not depend on which thread computes it, nor on how many threads there
are.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from numba import prange

from uvms._jit import jit_parallel
from uvms.simulation.kernel import run
from uvms.simulation.log import LOG
from uvms.simulation.outcome import OUTCOME

Array = npt.NDArray[np.float64]


@jit_parallel
def run_batch(
    P: npt.NDArray[np.void],
    Pn: npt.NDArray[np.void],
    C: npt.NDArray[np.void],
    rng: npt.NDArray[np.uint64],
    traces: Array,
    out: npt.NDArray[np.void],
    stop: npt.NDArray[np.int64],
) -> None:
    """Run ``P.shape[0]`` runs in parallel.

    Record i of ``P``, ``Pn`` (:data:`uvms.model.plant.PARAMS`) and ``C``
    (:data:`uvms.simulation.config.CONFIG`) and row i of ``rng`` are run i's plant, nominal model,
    configuration and generator state; row i of ``traces`` and record i of ``out``
    (:data:`uvms.simulation.outcome.OUTCOME`) receive its error-norm trace and its accumulators. ``stop`` (one
    int64) is every run's stop flag: raised, each running run ends within about ``STOP_POLL``
    integration steps and each run not yet started ends at once, with status 2 (interrupted) in ``out``.
    """
    for i in prange(P.shape[0]):
        # Private arrays: views of the shared ones would share one reference count, which every
        # thread would then update (atomically) on each call inside the loop. Records have none.
        trace = np.empty(traces.shape[1])
        result = np.empty(1, OUTCOME)  # the kernel sets every field
        state = rng[i].copy()
        run(P[i], Pn[i], C[i], state, np.empty(0, LOG), trace, result[0], stop)
        traces[i] = trace
        out[i] = result[0]
        rng[i] = state
