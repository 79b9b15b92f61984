"""The general closed loop on paper-planar: the planar backend and the general core give one run.

The kernel (:func:`uvms.simulation.kernel.run`) runs the paper's plant with direct
actuation (:func:`benchmarks.backend.paper_planar_loop`: the paper's scenario, ``nftsmc+do``,
zero-mean noise, 20 % uncertainty) twice, once on each backend
(:mod:`uvms.model.multibody.backend`), from the same seed. The backends agree per call to about
1e-15 (``tests/model/test_multibody_backend.py``); over 4 s the whole run, controller, observer and
noise included, must agree to 1e-9.
"""

from __future__ import annotations

import numpy as np
from benchmarks.backend import paper_planar_loop

from uvms.model.multibody import backend as B
from uvms.model.multibody.tables import compile_spec
from uvms.models import preset


def test_the_run_is_the_same_on_either_backend() -> None:
    assert compile_spec(preset("paper-planar")).info[0]["backend"] == B.PLANAR
    runs = {}
    for backend in ("planar", "core"):
        once, steps = paper_planar_loop(backend, duration=4.0)
        status, out, log = once()
        assert status == 0
        assert out["t_end"] == 4.0
        assert len(log) == steps // 10
        runs[backend] = (out, log)
    (a, la), (b, lb) = runs["planar"], runs["core"]
    # the loop tracks its path (so that the comparison is of a working controller)
    assert b["e_max"] < 0.01
    assert np.abs(la["q"] - lb["q"]).max() < 1e-9
    assert np.abs(la["v"] - lb["v"]).max() < 1e-9
    assert np.abs(la["e"] - lb["e"]).max() < 1e-9
    assert np.abs(a["e2"][:2] - b["e2"][:2]).max() <= 1e-9 * np.abs(b["e2"][:2]).max()
    tau = np.abs(lb["tau_cmd"][:, :5]).max()
    assert np.abs(la["tau_cmd"][:, :5] - lb["tau_cmd"][:, :5]).max() <= 1e-9 * tau
    assert np.abs(a["q_end"] - b["q_end"]).max() < 1e-9
