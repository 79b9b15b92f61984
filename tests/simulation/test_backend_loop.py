"""The general closed loop on paper-planar: the planar backend and the general core give one run.

The kernel (:func:`uvms.simulation.spatial_kernel.run`) runs the paper's plant with direct
actuation (:func:`benchmarks.backend.paper_planar_loop`: the paper's scenario, ``nftsmc+do``,
zero-mean noise, 20 % uncertainty) twice, once on each backend
(:mod:`uvms.model.multibody.backend`), from the same seed. The backends agree per call to about
1e-15 (``tests/model/test_multibody_backend.py``); over 4 s the whole run, controller, observer and
noise included, must agree to 1e-9.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from benchmarks.backend import general_loop, paper_planar_loop, paper_scenario

from uvms.model.multibody import backend as B
from uvms.model.multibody.tables import compile_spec
from uvms.models import preset
from uvms.simulation.closed_loop import resolve, run_spec
from uvms.simulation.log import LOG_COLUMNS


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


@pytest.mark.parametrize("label", ["csmc", "nftsmc+do"])
def test_the_general_loop_runs_the_planar_kernels_run_bit_for_bit(label: str) -> None:
    """The same resolved run through both kernels: every logged number equal, not close.

    The planar backend evaluates the same closed forms, and the general kernel sums the control
    law, the observer's ``Λ̂⁻¹ w`` and the RK4 update of vector coordinates in the planar kernel's
    order (docs/one-loop.md); without that the terminal sliding modes drift apart by up to 3 % in
    RMS over 200 s. With the paper's zero-mean noise: the general sensors draw no velocity noise
    when it has no spread, as the planar ones.
    """
    sc = paper_scenario(3.0, "zero-mean")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        planar = run_spec(resolve(sc, label, seed=3), kernel="planar")
        run = resolve(sc, label, seed=3)
    status, out, log = general_loop(run, "planar")[0]()
    assert status == 0
    assert len(log) == len(planar.log) == 300
    col = {name: k for k, name in enumerate(LOG_COLUMNS)}
    same = {"q": "q_x", "v": "nu_x", "tau_cmd": "tau_cmd_x", "e": "e_x", "e_meas": "e_meas_x", "s": "s_x"}
    same["tau_hat"] = "tau_dis_hat_x"
    for general, first in same.items():
        n = 5 if first in ("q_x", "nu_x", "tau_cmd_x") else 2
        k = col[first]
        np.testing.assert_array_equal(log[general][:, :n], planar.log[:, k : k + n], err_msg=general)
    np.testing.assert_array_equal(out["q_end"][:5], planar.q_end)
