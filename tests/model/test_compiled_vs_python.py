"""The compiled kernels against the same functions run as plain Python (``NUMBA_DISABLE_JIT=1``)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = """
import sys
import numpy as np
from tests.conftest import asymmetric_params, random_states
from uvms import PlanarUVMS
from uvms.simulation import release

out = {}
model = PlanarUVMS(asymmetric_params())
for k, (q, dq) in enumerate(random_states(31, 4)):
    tau = np.linspace(-10.0, 10.0, 5) * (k + 1)
    out[f"M{k}"] = model.mass_matrix(q)
    out[f"C{k}"] = model.coriolis_matrix(q, dq)
    out[f"n{k}"] = model.bias_forces(q, dq, (0.1, 0.2))
    out[f"ddq{k}"] = model.forward_dynamics(q, dq, tau, (0.1, 0.2), tau[::-1])
    ts = model.task_space(q, dq, (0.1, 0.2))
    out[f"Lambda{k}"] = ts.Lambda
    out[f"N_mu{k}"] = ts.N_mu
    out[f"P{k}"] = ts.null_projector
run = release(asymmetric_params(), duration=0.2, dt=1e-3, log_dt=0.01, tau=(5.0, 1.0, 0.5, 0.2, -0.1))
out["run_q"] = run.q
out["run_dq"] = run.dq
np.savez(sys.argv[1], **out)
"""


def _evaluate(path: Path, disable_jit: bool) -> dict[str, np.ndarray]:
    env = dict(os.environ)
    env["NUMBA_DISABLE_JIT"] = "1" if disable_jit else "0"
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    subprocess.run([sys.executable, "-c", SCRIPT, str(path)], env=env, cwd=ROOT, check=True)
    with np.load(path) as data:
        return dict(data)


def test_compiled_and_interpreted_agree(tmp_path: Path) -> None:
    compiled = _evaluate(tmp_path / "compiled.npz", disable_jit=False)
    interpreted = _evaluate(tmp_path / "interpreted.npz", disable_jit=True)
    assert compiled.keys() == interpreted.keys()
    for key, value in compiled.items():
        ref = interpreted[key]
        np.testing.assert_allclose(
            value, ref, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(ref).max()), err_msg=key
        )
