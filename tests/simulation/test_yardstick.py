"""The one closed loop against an outside oracle: the C yardstick's run of the paper, bit for bit.

``shared/yardstick/uvms_same.c`` is a plain-C transcription of the paper's closed loop (kinematics,
eq. 1 dynamics with the exact drag integral, RK4, the task-space model, NFTSMC, the observer, the
null-space law, the metrics and the noise stream), frozen with its inputs
(``paper-nftsmc-do-seed0-200s.txt``: ``uvms.scenario.paper()``, ``nftsmc+do``, seed 0, zero-mean
noise, 200 s). The package's run of the same case goes through the general kernel on the planar
backend (``uvms.simulation.closed_loop.simulate``). Any change of a term, an order of operations,
the RNG stream or the metric rules moves the end state or an accumulator, and fails here.

The C program's ``run`` prints its 33 accumulators as hex floats: ∫e_x², ∫e_y² (0, 1), max |e| (2,
3), ∫e_meas² (4, 5), max |e_meas| (6, 7), ∫τᵀτ (8), the five ∫|Δτ_i|/Δt (9-13), ..., t_end (20),
q_end (22-26), q̇_end (27-31), the log rows (32).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from uvms.scenario import paper
from uvms.simulation.closed_loop import simulate

ROOT = Path(__file__).resolve().parents[2]
FLAGS = ("-O1", "-ffp-contract=off", "-fno-math-errno", "-fno-tree-slp-vectorize")
"""IEEE semantics as Numba's (no fused multiply-add, no vectorised pairs): the yardstick's README."""


def yardstick() -> Path | None:
    """``shared/yardstick``: ``$UVMS_SHARED``, or ``shared/`` beside the clone."""
    candidates = [Path(os.environ["UVMS_SHARED"])] if "UVMS_SHARED" in os.environ else []
    candidates += [ROOT.parent / "shared", ROOT.parent.parent / "shared"]
    for folder in candidates:
        if (folder / "yardstick" / "uvms_same.c").is_file():
            return folder / "yardstick"
    return None


@pytest.fixture(scope="module")
def c_run(tmp_path_factory: pytest.TempPathFactory) -> list[float]:
    folder = yardstick()
    compiler = shutil.which("gcc") or shutil.which("cc")
    if folder is None or compiler is None:
        pytest.skip("no shared/yardstick beside the clone, or no C compiler")
    exe = tmp_path_factory.mktemp("yardstick") / "uvms_same"
    subprocess.run([compiler, *FLAGS, "-o", str(exe), str(folder / "uvms_same.c"), "-lm"], check=True)
    done = subprocess.run(
        [str(exe), "run", str(folder / "paper-nftsmc-do-seed0-200s.txt")],
        check=True,
        capture_output=True,
        text=True,
    )
    doc = json.loads(done.stdout)
    assert doc["status"] == 0
    return [float.fromhex(v) for v in doc["out"]]


def test_the_one_loop_is_the_c_yardstick_bit_for_bit(c_run: list[float]) -> None:
    sc = paper()
    T = sc.duration
    assert T == c_run[20] == 200.0
    with pytest.warns(
        UserWarning, match="gamma"
    ):  # the paper's γ = 1.4 ≤ p/q: allowed, not fast (docs/controllers.md)
        r = simulate(sc, "nftsmc+do", seed=0)
    assert r.completed
    assert r.t_end == T
    np.testing.assert_array_equal(r.q_end, c_run[22:27])
    np.testing.assert_array_equal(r.dq_end, c_run[27:32])
    m = r.metrics
    assert (*m.max_axes, *m.max_meas_axes) == tuple(c_run[2:4] + c_run[6:8])
    assert m.control_energy == c_run[8]
    assert m.rms_axes == (np.sqrt(c_run[0] / T), np.sqrt(c_run[1] / T))
    np.testing.assert_allclose(
        m.chattering_axes, np.array(c_run[9:14]) / T, rtol=1e-15, atol=0.0
    )  # ∫/T, order of ops
    assert m.chattering == sum(m.chattering_axes)  # per second [N/s], as Table 1's tooling
